#pragma once
// Splits a character's frames into looks (runs of one look_seq), for statistics.

#include "gazecast/types.hpp"

#include <cmath>
#include <vector>

namespace gazecast::testing {

struct LookRecord {
  Frame first;             ///< the frame the look began in
  int fixating_ticks = 0;  ///< frames after arrival: the look's length in ticks (R10 Look length)
  int total_ticks = 0;
  bool complete = false;  ///< a later look followed it (the last look may be cut by the run's end)
};

inline std::vector<LookRecord> collectLooks(const std::vector<Frame>& frames) {
  std::vector<LookRecord> looks;
  for (const Frame& f : frames) {
    if (looks.empty() || looks.back().first.look_seq != f.look_seq) {
      if (!looks.empty()) looks.back().complete = true;
      looks.push_back({f, 0, 0, false});
    }
    ++looks.back().total_ticks;
    if (f.phase == Phase::kFixating) ++looks.back().fixating_ticks;
  }
  return looks;
}

inline double fraction(std::size_t part, std::size_t whole) {
  return static_cast<double>(part) / static_cast<double>(whole);
}

/// Binomial tolerance: z standard errors of a proportion p over n trials.
inline double proportionTolerance(double p, std::size_t n, double z = 4.0) {
  return z * std::sqrt(p * (1.0 - p) / static_cast<double>(n));
}

}  // namespace gazecast::testing
