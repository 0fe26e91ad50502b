#pragma once
// The wire value of every core enum value and back, derived from the core's one table of
// names (gazecast/enum_names.hpp) through the proto enum's descriptor: the core's "eyes" is
// CHARACTER_PART_EYES, its prefix that of the proto enum's UNSPECIFIED value, and a core
// value named "" (Reason::kNone) is UNSPECIFIED. Built once per enum pair; a conversion
// after that is a lookup by index, so the hot paths (a frame per character per tick) stay
// cheap. convert_test checks that every wire value has a core one and every core value a
// wire one (WireEnum::unmatched).

#include "gazecast/enum_names.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/generated_enum_reflection.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace gazecast::convert {

/// P: a generated proto enum; E: a core enum with names (kEnumNames).
template <typename P, typename E>
class WireEnum {
 public:
  static const WireEnum& get() {
    static const WireEnum table;
    return table;
  }

  P toWire(E value) const {
    const auto index = static_cast<std::size_t>(value);
    return index < to_wire_.size() ? to_wire_[index] : P{};
  }
  /// The core value of wire number `number`; empty for a number the wire enum does not
  /// have (from the network, anything), or whose value has no core counterpart.
  std::optional<E> toCore(int number) const {
    if (number < 0 || static_cast<std::size_t>(number) >= to_core_.size()) return std::nullopt;
    return to_core_[static_cast<std::size_t>(number)];
  }
  /// The names without a counterpart: core values the wire enum lacks and wire values
  /// (besides UNSPECIFIED) the core lacks. Empty when the two enums match.
  const std::vector<std::string>& unmatched() const { return unmatched_; }

 private:
  static constexpr std::size_t kCount = kEnumNames<E>.size();

  WireEnum() {
    const google::protobuf::EnumDescriptor* wire = google::protobuf::GetEnumDescriptor<P>();
    const std::string unspecified = wire->FindValueByNumber(0)->name();
    const std::string prefix = unspecified.substr(0, unspecified.rfind("UNSPECIFIED"));
    int largest = 0;
    for (int i = 0; i < wire->value_count(); ++i)
      largest = std::max(largest, wire->value(i)->number());
    to_core_.resize(static_cast<std::size_t>(largest) + 1);
    for (std::size_t index = 0; index < kCount; ++index) {
      const std::string_view name = kEnumNames<E>[index];
      const std::string wire_name = name.empty() ? unspecified : prefix + upper(name);
      const auto* found = wire->FindValueByName(wire_name);
      if (found == nullptr || found->number() < 0) {
        unmatched_.push_back(wire_name);
        continue;
      }
      to_wire_[index] = static_cast<P>(found->number());
      to_core_[static_cast<std::size_t>(found->number())] = static_cast<E>(index);
    }
    for (int i = 0; i < wire->value_count(); ++i) {
      const int number = wire->value(i)->number();
      if (number > 0 && !to_core_[static_cast<std::size_t>(number)])
        unmatched_.push_back(wire->value(i)->name());
    }
  }

  static std::string upper(std::string_view name) {
    std::string out(name);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
    return out;
  }

  std::array<P, kCount> to_wire_{};
  std::vector<std::optional<E>> to_core_;
  std::vector<std::string> unmatched_;
};

/// The wire value of a core value.
template <typename P, typename E>
P toWire(E value) {
  return WireEnum<P, E>::get().toWire(value);
}

/// The core value of a wire number, `unspecified` for 0 when the core names none, empty
/// for a number that is not one of the wire enum's.
template <typename P, typename E>
std::optional<E> fromWire(int number, std::optional<E> unspecified = std::nullopt) {
  if (auto value = WireEnum<P, E>::get().toCore(number)) return value;
  return number == 0 ? unspecified : std::nullopt;
}

}  // namespace gazecast::convert
