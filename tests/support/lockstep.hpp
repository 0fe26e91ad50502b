#pragma once
// Two runs of the same thing compared tick by tick (Jolt's lockstep test): each side
// computes its next tick and describes it as text; the first tick whose descriptions differ
// fails, showing both. Used for grid vs brute-force worlds and simulator vs service.

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace gazecast::testing {

/// The next tick's description; empty when the run is over.
using NextTick = std::function<std::optional<std::string>()>;

inline ::testing::AssertionResult inLockstep(const NextTick& a, const NextTick& b,
                                             std::int64_t* ticks_compared = nullptr) {
  for (std::int64_t n = 0;; ++n) {
    if (ticks_compared != nullptr) *ticks_compared = n;
    const std::optional<std::string> x = a(), y = b();
    if (!x && !y) return ::testing::AssertionSuccess();
    if (!x || !y) {
      return ::testing::AssertionFailure()
             << "run " << (x ? "b" : "a") << " ended at tick " << n << ", the other did not";
    }
    if (*x != *y) {
      return ::testing::AssertionFailure()
             << "tick " << n << " differs:\n  a: " << *x << "\n  b: " << *y;
    }
  }
}

}  // namespace gazecast::testing
