#include "scene_json.hpp"

#include <algorithm>

namespace gazecast::scene_json {
namespace {

// Builds the document like nlohmann's own DOM parser, but refuses duplicate keys, which
// nlohmann would resolve silently to the last value.
class StrictDomBuilder {
 public:
  bool null() { return put(Json(nullptr)); }
  bool boolean(bool value) { return put(Json(value)); }
  bool number_integer(Json::number_integer_t value) { return put(Json(value)); }
  bool number_unsigned(Json::number_unsigned_t value) { return put(Json(value)); }
  bool number_float(Json::number_float_t value, const Json::string_t& /*text*/) {
    return put(Json(value));
  }
  bool string(Json::string_t& value) { return put(Json(std::move(value))); }
  bool binary(Json::binary_t& /*value*/) { return false; }  // text JSON has no binary values
  bool start_object(std::size_t /*size*/) { return open(Json::object()); }
  bool end_object() { return close(); }
  bool start_array(std::size_t /*size*/) { return open(Json::array()); }
  bool end_array() { return close(); }
  bool key(Json::string_t& name) {
    const Level& top = stack_.back();
    if (top.value->contains(name)) {
      duplicate_ = Failure{top.pointer + "/" + escapeToken(name), "duplicate key"};
      return false;
    }
    key_ = name;
    return true;
  }
  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const Json::exception& error) {
    syntax_position_ = position;
    syntax_message_ = error.what();
    return false;
  }

  Json& root() { return root_; }
  const std::optional<Failure>& duplicate() const { return duplicate_; }
  std::size_t syntaxPosition() const { return syntax_position_; }
  const std::string& syntaxMessage() const { return syntax_message_; }

 private:
  struct Level {
    Json* value;
    std::string pointer;
  };

  // Stores a value where the parser is; returns the stored value and its pointer.
  Level store(Json value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      return {&root_, ""};
    }
    const Level& top = stack_.back();
    if (top.value->is_array()) {
      top.value->push_back(std::move(value));
      return {&top.value->back(), top.pointer + "/" + std::to_string(top.value->size() - 1)};
    }
    Json& slot = (*top.value)[key_];
    slot = std::move(value);
    return {&slot, top.pointer + "/" + escapeToken(key_)};
  }
  bool put(Json value) {
    store(std::move(value));
    return true;
  }
  bool open(Json container) {
    // Only the top container ever grows, so pointers to the open ones stay valid.
    stack_.push_back(store(std::move(container)));
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  Json root_;
  std::vector<Level> stack_;
  std::string key_;
  std::optional<Failure> duplicate_;
  std::size_t syntax_position_ = 0;
  std::string syntax_message_;
};

// "LINE:COLUMN" (both from 1) of the character nlohmann read last before failing.
std::string lineColumn(std::string_view text, std::size_t chars_read) {
  const std::size_t index = std::min(chars_read == 0 ? 0 : chars_read - 1, text.size());
  std::size_t line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < index; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return std::to_string(line) + ":" + std::to_string(index - line_start + 1);
}

// nlohmann's message without its "[json.exception...] parse error at line L, column C: "
// prefix, since the caller prints its own position.
std::string syntaxDetail(const std::string& what) {
  const std::size_t column = what.find("column ");
  if (column != std::string::npos) {
    const std::size_t colon = what.find(": ", column);
    if (colon != std::string::npos) return what.substr(colon + 2);
  }
  const std::size_t bracket = what.find("] ");
  return bracket == std::string::npos ? what : what.substr(bracket + 2);
}

}  // namespace

std::variant<Json, std::string> parseStrict(std::string_view text, const std::string& source) {
  StrictDomBuilder builder;
  if (!Json::sax_parse(text.begin(), text.end(), &builder)) {
    if (const std::optional<Failure>& dup = builder.duplicate()) {
      return source + ": " + dup->pointer + ": " + dup->problem;
    }
    return source + ":" + lineColumn(text, builder.syntaxPosition()) +
           ": invalid JSON: " + syntaxDetail(builder.syntaxMessage());
  }
  return builder.root();
}

}  // namespace gazecast::scene_json
