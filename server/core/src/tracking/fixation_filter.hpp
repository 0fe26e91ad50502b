#pragma once
// FixationFilter: R39 Gaze privacy (docs/model.md). A person's eye-tracking samples reduced to
// fixations: the samples' directions are smoothed (the mean of the last few, which takes out
// the tracker's noise), a velocity threshold separates fixations from saccades (I-VT), and a
// fixation is summarised by the mean of its samples. What leaves the filter is an onset and
// a direction, never a sample: the model then makes the look (attention/tracked.cpp).

#include "gazecast/types.hpp"

#include <array>
#include <cstdint>

namespace gazecast {

class FixationFilter {
 public:
  /// R39: faster than this (smoothed) is a saccade.
  static constexpr double kSaccadeDegS = 30.0;
  /// Samples averaged before the velocity: 0.1 deg of noise a sample becomes about 3 deg/s.
  static constexpr int kSmoothing = 3;

  enum class Step : std::uint8_t {
    kNone,   ///< a sample at the same time as the last: nothing learnt
    kOnset,  ///< a fixation begins with this sample (the first after a reset, or a saccade's end)
    kFixating,  ///< the fixation goes on; its direction now includes this sample
    kSaccade,   ///< the eyes are moving: no fixation
  };

  /// Feeds one sample taken at `t_s` (the client's clock): each eye's world unit direction,
  /// either absent (not both). Returns what the sample means.
  Step add(double t_s, const Vec3* left, const Vec3* right);
  /// Forgets everything: the next sample begins a fixation (samples returned after a dropout).
  void reset() { *this = FixationFilter(); }

  bool fixating() const { return fixating_; }
  /// The fixation's direction from the eyes' midpoint: the mean of its samples, unit.
  Vec3 direction() const;
  /// The fixation's mean direction of each eye (both eyes given in every sample of it), or
  /// false.
  bool eyes(Vec3& left, Vec3& right) const;

  template <typename Archive>
  void transfer(Archive& a);  // state_io.cpp
  bool restoredWellFormed() const;

 private:
  std::array<Vec3, kSmoothing> window_{};  // the last samples' directions, oldest first
  int count_ = 0;                          // samples in the window
  Vec3 smoothed_{0.0};                     // the window's mean direction at the last sample
  double last_t_s_ = 0.0;
  bool fixating_ = false;
  Vec3 sum_{0.0}, sum_left_{0.0}, sum_right_{0.0};  // the fixation's samples
  int samples_ = 0, both_eyes_ = 0;
};

}  // namespace gazecast
