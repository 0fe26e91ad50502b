#pragma once
// A hash map from serials (the numbers WorldView::serialOf gives objects and characters) to
// small values, in one array with open addressing and linear probing. Perception probes a
// character's sets for every candidate every tick (R18's captured objects, R19's awareness
// index); a node-based map costs a cache miss per probe and an allocation per entry.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace gazecast {

class SerialMap {
 public:
  /// Not a serial: object serials count up from 0 and characters' carry kPersonBit, so
  /// neither reaches it.
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool contains(std::uint32_t serial) const { return find(serial) != nullptr; }

  std::uint32_t* find(std::uint32_t serial) {
    return const_cast<std::uint32_t*>(std::as_const(*this).find(serial));
  }
  const std::uint32_t* find(std::uint32_t serial) const {
    if (slots_.empty() || serial == kEmpty) return nullptr;
    for (std::size_t i = home(serial);; i = (i + 1) & mask()) {
      if (slots_[i].key == serial) return &slots_[i].value;
      if (slots_[i].key == kEmpty) return nullptr;
    }
  }

  /// Adds serial -> value unless the serial is there; either way, its value's slot and
  /// whether it was added. kEmpty is never added.
  std::pair<std::uint32_t*, bool> tryEmplace(std::uint32_t serial, std::uint32_t value) {
    if (serial == kEmpty) return {nullptr, false};
    if ((size_ + 1) * 4 > slots_.size() * 3) grow();  // at most three quarters full
    std::size_t i = home(serial);
    for (; slots_[i].key != kEmpty; i = (i + 1) & mask()) {
      if (slots_[i].key == serial) return {&slots_[i].value, false};
    }
    slots_[i] = {serial, value};
    ++size_;
    return {&slots_[i].value, true};
  }
  bool insert(std::uint32_t serial) { return tryEmplace(serial, 0).second; }

  bool erase(std::uint32_t serial) {
    if (slots_.empty() || serial == kEmpty) return false;
    std::size_t hole = home(serial);
    while (slots_[hole].key != serial) {
      if (slots_[hole].key == kEmpty) return false;
      hole = (hole + 1) & mask();
    }
    // Backward shift: later entries of the probe run move into the hole when their home
    // does not lie cyclically in (hole, j], so every entry stays reachable from its home.
    for (std::size_t j = (hole + 1) & mask(); slots_[j].key != kEmpty; j = (j + 1) & mask()) {
      const std::size_t h = home(slots_[j].key);
      const bool stays = hole <= j ? (hole < h && h <= j) : (hole < h || h <= j);
      if (stays) continue;
      slots_[hole] = slots_[j];
      hole = j;
    }
    slots_[hole].key = kEmpty;
    --size_;
    return true;
  }

  /// Empties the map, keeping its memory.
  void clear() {
    std::fill(slots_.begin(), slots_.end(), Slot{});
    size_ = 0;
  }

  /// The serials held, ascending (for saving: equal maps give equal bytes); only those
  /// whose value `keep` accepts, when given.
  std::vector<std::uint32_t> sortedSerials() const {
    return sortedSerials([](std::uint32_t) { return true; });
  }
  template <typename Keep>
  std::vector<std::uint32_t> sortedSerials(Keep keep) const {
    std::vector<std::uint32_t> serials;
    for (const Slot& s : slots_) {
      if (s.key != kEmpty && keep(s.value)) serials.push_back(s.key);
    }
    std::sort(serials.begin(), serials.end());
    return serials;
  }

 private:
  struct Slot {
    std::uint32_t key = kEmpty;
    std::uint32_t value = 0;
  };

  std::size_t mask() const { return slots_.size() - 1; }
  // Fibonacci hashing: serials are consecutive numbers, spread over the table.
  std::size_t home(std::uint32_t serial) const {
    return static_cast<std::size_t>((serial * 0x9E3779B97F4A7C15ULL) >> shift_);
  }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    const std::size_t capacity = old.empty() ? 16 : old.size() * 2;
    slots_.assign(capacity, Slot{});
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c >>= 1) --shift_;
    size_ = 0;
    for (const Slot& s : old) {
      if (s.key != kEmpty) tryEmplace(s.key, s.value);
    }
  }

  std::vector<Slot> slots_;  // a power of two long
  int shift_ = 64;
  std::size_t size_ = 0;
};

}  // namespace gazecast
