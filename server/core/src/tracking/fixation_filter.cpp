#include "tracking/fixation_filter.hpp"

#include "common/geometry.hpp"

#include <cmath>

namespace gazecast {
namespace {

Vec3 unitOr(const Vec3& v, const Vec3& fallback) {
  const double length = glm::length(v);
  return length > 1e-12 ? v / length : fallback;
}

}  // namespace

FixationFilter::Step FixationFilter::add(double t_s, const Vec3* left, const Vec3* right) {
  // The cyclopean direction: both eyes' mean, or the one given.
  const Vec3 dir = left != nullptr && right != nullptr ? unitOr(*left + *right, *left)
                                                       : (left != nullptr ? *left : *right);
  const bool first = count_ == 0;
  if (!first && !(t_s > last_t_s_)) return Step::kNone;
  if (count_ == kSmoothing) {
    for (int i = 1; i < kSmoothing; ++i) window_[i - 1] = window_[i];
    window_[kSmoothing - 1] = dir;
  } else {
    window_[count_++] = dir;
  }
  Vec3 sum(0.0);
  for (int i = 0; i < count_; ++i) sum += window_[i];
  const Vec3 smoothed = unitOr(sum, dir);
  const double dt = t_s - last_t_s_;
  const double speed = first ? 0.0 : geom::angleBetweenDeg(smoothed, smoothed_) / dt;
  smoothed_ = smoothed;
  last_t_s_ = t_s;

  if (speed > kSaccadeDegS) {
    fixating_ = false;
    return Step::kSaccade;
  }
  const bool onset = !fixating_;
  if (onset) {
    fixating_ = true;
    sum_ = sum_left_ = sum_right_ = Vec3(0.0);
    samples_ = both_eyes_ = 0;
  }
  sum_ += dir;
  ++samples_;
  if (left != nullptr && right != nullptr) {
    sum_left_ += *left;
    sum_right_ += *right;
    ++both_eyes_;
  }
  return onset ? Step::kOnset : Step::kFixating;
}

Vec3 FixationFilter::direction() const { return unitOr(sum_, smoothed_); }

bool FixationFilter::eyes(Vec3& left, Vec3& right) const {
  if (samples_ == 0 || both_eyes_ != samples_) return false;
  left = unitOr(sum_left_, direction());
  right = unitOr(sum_right_, direction());
  return true;
}

bool FixationFilter::restoredWellFormed() const {
  const auto finite = [](const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  for (const Vec3& v : window_) {
    if (!finite(v)) return false;
  }
  return count_ >= 0 && count_ <= kSmoothing && samples_ >= 0 && both_eyes_ >= 0 &&
         both_eyes_ <= samples_ && std::isfinite(last_t_s_) && finite(smoothed_) && finite(sum_) &&
         finite(sum_left_) && finite(sum_right_);
}

}  // namespace gazecast
