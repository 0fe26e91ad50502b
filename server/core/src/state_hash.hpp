#pragma once
// StateHasher: FNV-1a (64 bit) over the raw bits of the simulation state, for
// World::stateHash(). Doubles are hashed by their bit patterns, strings with their lengths,
// so two states hash equal only when they are equal bit for bit.

#include "gazecast/types.hpp"

#include <bit>
#include <cstdint>
#include <optional>
#include <string_view>

namespace gazecast {

class StateHasher {
 public:
  void bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= p[i];
      hash_ *= 0x100000001B3ULL;
    }
  }
  void u64(std::uint64_t v) { bytes(&v, sizeof v); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void number(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void flag(bool v) { u64(v ? 1 : 0); }
  void text(std::string_view s) {
    u64(s.size());
    bytes(s.data(), s.size());
  }
  void vec(const Vec3& v) {
    number(v.x);
    number(v.y);
    number(v.z);
  }
  template <typename T, typename F>
  void optional(const std::optional<T>& value, F&& each) {
    flag(value.has_value());
    if (value) each(*value);
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xCBF29CE484222325ULL;
};

}  // namespace gazecast
