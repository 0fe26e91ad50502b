#pragma once
// Reusing heap buffers across ticks, so that a steady-state tick allocates nothing (issue 14).
// A std::string keeps its buffer when cleared or copy-assigned into (while the value fits),
// and a moved-to string takes the moved-from one's buffer; it frees when destroyed, and may
// when moved onto (libc++ frees the old buffer, libstdc++ swaps it). So the values a tick
// makes and drops (events, looks, requests) are not destroyed but kept, the next ones are
// copied into them, and moves go only into fresh or emptied values.

#include "gazecast/types.hpp"

#include <algorithm>
#include <cstddef>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace gazecast {

/// Elements retired from vectors, kept with their strings' buffers and handed out again:
/// events of one tick are written into the slots of the tick before.
template <typename T>
class SlotPool {
 public:
  /// Moves every element of `used` into the pool and leaves `used` empty (capacity kept).
  void reclaim(std::vector<T>& used) {
    for (T& element : used) spare_.push_back(std::move(element));
    used.clear();
  }
  /// Once a tick, for a pool that serves one vector: reclaims `used`, and keeps as many slots
  /// as `used` held at most (a high-water mark) until that is a burst, more than eight times
  /// the most of the last kWindow ticks (as when a world starts and every character sees
  /// everything at once); then the mark falls to twice that, and the pool and `used` give
  /// their room back.
  void recycle(std::vector<T>& used) {
    constexpr std::size_t kWindow = 256, kSlack = 64;
    const std::size_t n = used.size();
    reclaim(used);
    peak_ = std::max(peak_, n);
    window_peak_ = std::max(window_peak_, n);
    if (++ticks_ == kWindow) {
      if (peak_ > 8 * window_peak_ + kSlack) {
        peak_ = 2 * window_peak_ + kSlack;
        trim(peak_);
        spare_.shrink_to_fit();
        used.shrink_to_fit();
      }
      ticks_ = 0;
      window_peak_ = 0;
    }
    trim(peak_);
  }
  /// Keeps at most `max` slots.
  void trim(std::size_t max) {
    if (spare_.size() > max)
      spare_.erase(spare_.begin(),
                   spare_.begin() + static_cast<std::ptrdiff_t>(spare_.size() - max));
  }
  /// Adds slots made by `make` until there are `n`.
  template <typename Make>
  void fill(std::size_t n, Make make) {
    while (spare_.size() < n) spare_.push_back(make());
  }
  /// Appends a slot to `out` and returns it: a pooled one when there is one, its fields
  /// those of its last use, for the caller to overwrite all of them.
  T& append(std::vector<T>& out) {
    if (spare_.empty()) return out.emplace_back();
    out.push_back(std::move(spare_.back()));
    spare_.pop_back();
    return out.back();
  }
  std::size_t size() const { return spare_.size(); }

 private:
  std::vector<T> spare_;
  std::size_t peak_ = 0, window_peak_ = 0, ticks_ = 0;  // recycle()'s high-water marks
};

/// Bytes reserved, when a character is added, in each string its ticks write ids into: ids
/// and controllers' request ids ("moving:circling-object-107:monitor:12345") of up to 47
/// characters then never make a steady tick grow a buffer.
inline constexpr std::size_t kIdBufferBytes = 48;

/// A string emptied, its buffer kept.
inline void resetKeepingBuffers(std::string& s) { s.clear(); }

/// `value` set to T{}, except that the members named (pointers to members: strings, or
/// values that have a resetKeepingBuffers of their own) keep their buffers, emptied.
/// Every member that owns a buffer must be named.
template <typename T, typename... Members>
void resetKeepingMembers(T& value, Members... members) {
  auto kept = std::make_tuple(std::move(value.*members)...);
  value = T{};
  std::apply([&](auto&... k) { ((value.*members = std::move(k)), ...); }, kept);
  (resetKeepingBuffers(value.*members), ...);
}

inline void resetKeepingBuffers(Target& target) {
  resetKeepingMembers(target, &Target::object_id, &Target::character_id);
}

inline void resetKeepingBuffers(Request& request) {
  resetKeepingMembers(request, &Request::id, &Request::requester, &Request::target);
}

/// A few retired values of T kept for reuse (a bounded free list): take() gives a default
/// T that may own buffers from an earlier one.
template <typename T, std::size_t kMaxKept>
class SpareValues {
 public:
  /// Fills the list with kMaxKept values made by `make` (buffers reserved ahead).
  template <typename Make>
  void prime(Make make) {
    kept_.reserve(kMaxKept);
    while (kept_.size() < kMaxKept) kept_.push_back(make());
  }
  T take() {
    if (kept_.empty()) return T{};
    T value = std::move(kept_.back());
    kept_.pop_back();
    resetKeepingBuffers(value);
    return value;
  }
  void keep(T&& value) {
    if (kept_.size() == kMaxKept) return;
    if (kept_.capacity() == 0) kept_.reserve(kMaxKept);  // one allocation, not log2(kMaxKept)
    kept_.push_back(std::move(value));
  }

 private:
  std::vector<T> kept_;
};

/// Like std::optional<T>, except that reset() keeps the value and its strings' buffers:
/// emplace() hands it back as a default T (resetKeepingBuffers), and last() still reads it
/// after reset().
template <typename T>
class Retained {
 public:
  explicit operator bool() const { return engaged_; }
  bool has_value() const { return engaged_; }
  T& operator*() { return value_; }
  const T& operator*() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }
  void reset() { engaged_ = false; }
  T& emplace() {
    resetKeepingBuffers(value_);
    engaged_ = true;
    return value_;
  }
  /// The value, engaged or not: what reset() ended.
  const T& last() const { return value_; }

 private:
  T value_{};
  bool engaged_ = false;
};

}  // namespace gazecast
