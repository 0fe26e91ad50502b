#include "motor/fixation.hpp"

#include "motor/gaze_motor.hpp"  // mainSequenceS, saccadeProgress

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace gazecast {
namespace {

// Microsaccade amplitudes (Martinez-Conde et al. 2009).
constexpr double kMicrosaccadeMinDeg = 0.1;
constexpr double kMicrosaccadeMaxDeg = 1.0;
// Refixations come on top of microsaccades at this rate, so fixations between any two
// saccades last about 0.3 s on extended targets (human fixations: 0.2-0.4 s).
constexpr double kRefixationRateHz = 1.5;
// Intervals: log-normal, standard deviation half the mean, cut at 1.8 times the mean (at the
// default rates well under the 1.5 s the frozen stare starts at) and at a tenth of the mean.
constexpr double kIntervalSdShare = 0.5;
constexpr double kLongestIntervalShare = 1.8;
constexpr double kShortestIntervalShare = 0.1;

double rateHz(double spread_deg, const Profile& p) {
  return p.microsaccade_rate_hz + (spread_deg > 0.0 ? kRefixationRateHz : 0.0);
}

}  // namespace

FixationalMovements::FixationalMovements(std::uint64_t world_seed, std::string_view character_id)
    : rng_(world_seed, std::string(character_id) + "/fixation") {}  // ids hold no '/'

void FixationalMovements::onLookStart(double duration_s) {
  scheduled_ = false;
  if (yaw_deg_ != 0.0 || pitch_deg_ != 0.0 || moving_) moveTo(0.0, 0.0, duration_s);
}

void FixationalMovements::moveTo(double yaw_deg, double pitch_deg, double duration_s) {
  moving_ = true;
  from_yaw_deg_ = yaw_deg_;
  from_pitch_deg_ = pitch_deg_;
  to_yaw_deg_ = yaw_deg;
  to_pitch_deg_ = pitch_deg;
  elapsed_s_ = 0.0;
  duration_s_ = duration_s;
}

void FixationalMovements::scheduleNext(double from_t_s, double spread_deg, const Profile& p) {
  const double rate = rateHz(spread_deg, p);
  scheduled_ = rate > 0.0;
  if (!scheduled_) return;
  const double mean_s = 1.0 / rate;
  next_t_ = from_t_s + rng_.interval(mean_s, kIntervalSdShare, kShortestIntervalShare * mean_s,
                                     kLongestIntervalShare * mean_s);
}

void FixationalMovements::advance(double t_s, double dt_s, bool fixating, double spread_deg,
                                  double allowance_deg, const Profile& p) {
  double s = 1.0;
  if (moving_) {
    elapsed_s_ += dt_s;
    if (elapsed_s_ < duration_s_) {
      s = saccadeProgress(elapsed_s_, duration_s_);
    }
    moving_ = s < 1.0;
  }
  // Along the saccade's profile, no further this tick than the allowance.
  const double want_yaw = from_yaw_deg_ + (to_yaw_deg_ - from_yaw_deg_) * s;
  const double want_pitch = from_pitch_deg_ + (to_pitch_deg_ - from_pitch_deg_) * s;
  const double step = std::hypot(want_yaw - yaw_deg_, want_pitch - pitch_deg_);
  const double allowed = std::max(0.0, allowance_deg);
  const double share = step > allowed ? allowed / step : 1.0;
  yaw_deg_ += (want_yaw - yaw_deg_) * share;
  pitch_deg_ += (want_pitch - pitch_deg_) * share;
  const bool caught_up = share == 1.0;
  if (!fixating || !live(p)) {
    scheduled_ = false;
    return;
  }
  const double spread = std::min(spread_deg, p.refixation_range_deg);
  if (!scheduled_) {
    scheduleNext(t_s, spread, p);
    return;
  }
  if (moving_ || !caught_up || t_s < next_t_) return;
  const double refix_share = spread > 0.0 ? kRefixationRateHz / rateHz(spread, p) : 0.0;
  double yaw = 0.0, pitch = 0.0;
  if (rng_.bernoulli(refix_share)) {
    // A refixation: anywhere on the target's disc of `spread` degrees, uniformly.
    const double r = spread * std::sqrt(rng_.uniform());
    const double a = rng_.uniform(0.0, 2.0 * std::numbers::pi);
    yaw = r * std::cos(a);
    pitch = r * std::sin(a);
  } else {
    // A microsaccade in any direction, turned back toward the target when it would leave it.
    const double size = rng_.uniform(kMicrosaccadeMinDeg, kMicrosaccadeMaxDeg);
    const double a = rng_.uniform(0.0, 2.0 * std::numbers::pi);
    yaw = yaw_deg_ + size * std::cos(a);
    pitch = pitch_deg_ + size * std::sin(a);
    const double off = std::hypot(yaw_deg_, pitch_deg_);
    if (std::hypot(yaw, pitch) > std::max(spread, kMicrosaccadeMaxDeg) && off > 0.0) {
      yaw = yaw_deg_ - size * yaw_deg_ / off;
      pitch = pitch_deg_ - size * pitch_deg_ / off;
    }
  }
  const double amplitude = std::hypot(yaw - yaw_deg_, pitch - pitch_deg_);
  moveTo(yaw, pitch, mainSequenceS(amplitude));  // R13's main sequence
  scheduleNext(t_s, spread, p);
}

}  // namespace gazecast
