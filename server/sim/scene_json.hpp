#pragma once
// The scene parser's JSON layer: a strict reader (duplicate keys refused, errors at a
// LINE:COLUMN) and Node, a value with its JSON pointer whose checked accessors throw a
// Failure naming that pointer. Used by scene.cpp only.

#include "gazecast/types.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace gazecast::scene_json {

using Json = nlohmann::json;

// Thrown inside the parser only, so that deep helpers can give up at once; parseScene
// turns it into the error value.
struct Failure {
  std::string pointer;
  std::string problem;
};

inline std::string escapeToken(std::string_view token) {
  std::string out;
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

inline std::string inQuotes(std::string_view s) { return "\"" + std::string(s) + "\""; }

template <typename Names>
inline std::string joined(const Names& names) {
  std::string out;
  for (std::string_view n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

/// Parses `text` strictly: the document, or "SOURCE: /pointer: problem" for a duplicate key,
/// "SOURCE:LINE:COLUMN: invalid JSON: ..." for text that is not JSON.
std::variant<Json, std::string> parseStrict(std::string_view text, const std::string& source);

// A value of the document and its JSON pointer, with checked accessors.
class Node {
 public:
  Node(const Json& value, std::string pointer) : value_(&value), pointer_(std::move(pointer)) {}

  const Json& json() const { return *value_; }
  const std::string& pointer() const { return pointer_; }

  [[noreturn]] void fail(std::string problem) const { throw Failure{pointer_, std::move(problem)}; }
  [[noreturn]] void failType(std::string_view expected) const {
    fail("expected " + std::string(expected) + ", got " + describe());
  }

  /// An object whose keys are all in `allowed`.
  void requireObject(std::initializer_list<std::string_view> allowed) const {
    if (!value_->is_object()) failType("an object");
    for (const auto& [name, value] : value_->items()) {
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        child(name).fail("unknown key (allowed: " + joined(allowed) + ")");
      }
    }
  }
  std::optional<Node> find(std::string_view name) const {
    const auto it = value_->find(name);
    if (it == value_->end()) return std::nullopt;
    return child(name);
  }
  Node get(std::string_view name) const {
    std::optional<Node> node = find(name);
    if (!node) fail("missing key " + inQuotes(name));
    return *node;
  }
  /// The elements of an array.
  std::vector<Node> elements() const {
    if (!value_->is_array()) failType("an array");
    std::vector<Node> out;
    out.reserve(value_->size());
    for (std::size_t i = 0; i < value_->size(); ++i) {
      out.emplace_back((*value_)[i], pointer_ + "/" + std::to_string(i));
    }
    return out;
  }
  /// The one key of `choices` that this object has (it must have exactly one).
  std::string_view oneOf(std::initializer_list<std::string_view> choices) const {
    std::optional<std::string_view> found;
    for (std::string_view c : choices) {
      if (!value_->contains(c)) continue;
      if (found)
        fail("has both " + inQuotes(*found) + " and " + inQuotes(c) + "; give one of " +
             joined(choices));
      found = c;
    }
    if (!found) fail("needs one of " + joined(choices));
    return *found;
  }

  double number() const {
    if (!value_->is_number()) failType("a number");
    const double v = value_->get<double>();
    if (!std::isfinite(v)) fail("not a finite number");
    return v;
  }
  double numberAtLeast(double min_value) const {
    const double v = number();
    if (v < min_value) fail("must be >= " + shortNumber(min_value));
    return v;
  }
  double numberAbove(double min_value) const {
    const double v = number();
    if (!(v > min_value)) fail("must be > " + shortNumber(min_value));
    return v;
  }
  double numberIn(double min_value, double max_value) const {
    const double v = number();
    if (v < min_value || v > max_value) {
      fail("must be in [" + shortNumber(min_value) + ", " + shortNumber(max_value) + "]");
    }
    return v;
  }
  std::uint64_t unsignedInteger() const {
    if (value_->is_number_unsigned()) return value_->get<std::uint64_t>();
    if (value_->is_number_integer()) fail("must be >= 0");
    failType("a non-negative integer");
  }
  int intAtLeast(int min_value) const {
    if (!value_->is_number_integer()) failType("an integer");
    if (value_->is_number_unsigned()) {
      const auto v = value_->get<std::uint64_t>();
      if (v > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) fail("too large");
      if (static_cast<std::int64_t>(v) < min_value) fail("must be >= " + std::to_string(min_value));
      return static_cast<int>(v);
    }
    const auto v = value_->get<std::int64_t>();
    if (v < min_value) fail("must be >= " + std::to_string(min_value));
    if (v > std::numeric_limits<int>::max()) fail("too large");
    return static_cast<int>(v);
  }
  int intIn(int min_value, int max_value) const {
    const int v = intAtLeast(min_value);
    if (v > max_value)
      fail("must be in [" + std::to_string(min_value) + ", " + std::to_string(max_value) + "]");
    return v;
  }
  bool boolean() const {
    if (!value_->is_boolean()) failType("true or false");
    return value_->get<bool>();
  }
  std::string string() const {
    if (!value_->is_string()) failType("a string");
    return value_->get<std::string>();
  }
  std::string nonEmptyString() const {
    std::string s = string();
    if (s.empty()) fail("must not be empty");
    return s;
  }
  Vec3 vec3() const {
    if (!value_->is_array() || value_->size() != 3) failType("an array of 3 numbers");
    const std::vector<Node> e = elements();
    return {e[0].number(), e[1].number(), e[2].number()};
  }

 private:
  Node child(std::string_view name) const {
    return Node(value_->at(std::string(name)), pointer_ + "/" + escapeToken(name));
  }
  std::string describe() const {
    if (value_->is_array() && value_->size() == 0) return "an empty array";
    if (value_->is_string()) return "string " + value_->dump();
    if (value_->is_number() || value_->is_boolean() || value_->is_null()) return value_->dump();
    return std::string(value_->is_object() ? "an object" : "an array");
  }
  static std::string shortNumber(double v) { return Json(v).dump(); }

  const Json* value_;
  std::string pointer_;
};

inline double optionalNumber(const Node& parent, std::string_view name, double fallback) {
  std::optional<Node> n = parent.find(name);
  return n ? n->number() : fallback;
}
inline Vec3 optionalVec3(const Node& parent, std::string_view name, Vec3 fallback) {
  std::optional<Node> n = parent.find(name);
  return n ? n->vec3() : fallback;
}
inline bool optionalBool(const Node& parent, std::string_view name, bool fallback) {
  std::optional<Node> n = parent.find(name);
  return n ? n->boolean() : fallback;
}

}  // namespace gazecast::scene_json
