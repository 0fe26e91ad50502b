#include "motor/eyelids.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace gazecast {
namespace {

// A blink closes in its first 30 % and opens in the rest: lids close faster than they open.
constexpr double kClosingShare = 0.3;
// Intervals between spontaneous blinks: log-normal, standard deviation 60 % of the mean
// (inter-blink intervals are highly irregular), under 10 s at the default rate of 17 (the
// cap scales with the rate), never shorter than a blink and a tenth of a second.
constexpr double kIntervalSdShare = 0.6;
constexpr double kLongestIntervalAtRate17S = 9.5;
constexpr double kRestBetweenBlinksS = 0.1;

}  // namespace

EyeLids::EyeLids(std::uint64_t world_seed, std::string_view character_id)
    : rng_(world_seed, std::string(character_id) + "/lids") {}  // ids hold no '/'

void EyeLids::scheduleNext(double from_t_s, const Profile& p) {
  scheduled_ = p.blink_rate_per_min > 0.0;
  if (!scheduled_) return;
  const double mean_s = 60.0 / p.blink_rate_per_min;
  const double longest_s = kLongestIntervalAtRate17S * 17.0 / p.blink_rate_per_min;
  const double shortest_s = p.blink_duration_s + kRestBetweenBlinksS;
  next_blink_t_ = from_t_s + rng_.interval(mean_s, kIntervalSdShare, shortest_s,
                                           std::max(shortest_s, longest_s));
}

void EyeLids::startBlink(double t_s, const Profile& p) {
  blinking_ = true;
  blink_start_t_ = t_s;
  scheduleNext(t_s, p);  // the next spontaneous blink counts from this one
}

void EyeLids::onGazeShift(double amplitude_deg, double t_s, const Profile& p) {
  if (p.p_gaze_evoked_blink <= 0.0 || amplitude_deg <= p.gaze_evoked_blink_deg) return;
  const bool evoked = rng_.bernoulli(p.p_gaze_evoked_blink);
  if (evoked && !(blinking_ && t_s - blink_start_t_ < p.blink_duration_s)) startBlink(t_s, p);
}

void EyeLids::advance(double t_s, const Profile& p) {
  if (blinking_ && t_s - blink_start_t_ >= p.blink_duration_s) blinking_ = false;
  if (!scheduled_ || p.blink_rate_per_min <= 0.0) {
    scheduleNext(t_s, p);  // first tick, or the rate changed to or from 0
    return;
  }
  if (t_s >= next_blink_t_ && !blinking_) startBlink(t_s, p);
}

double EyeLids::blinkClosure(double t_s, const Profile& p) const {
  if (!blinking_) return 0.0;
  const double into = (t_s - blink_start_t_) / p.blink_duration_s;
  if (into < 0.0 || into >= 1.0) return 0.0;
  const double half_pi = 0.5 * std::numbers::pi;
  if (into < kClosingShare) return std::pow(std::sin(half_pi * into / kClosingShare), 2);
  return std::pow(std::cos(half_pi * (into - kClosingShare) / (1.0 - kClosingShare)), 2);
}

double EyeLids::closure(double t_s, double eye_pitch_deg, const Profile& p) const {
  // Looking down, the upper lid follows the eye (never shown wide open at the floor); a
  // blink closes the rest of the way.
  const double follow = std::clamp(p.lid_pitch_follow * std::max(0.0, -eye_pitch_deg), 0.0, 1.0);
  return follow + (1.0 - follow) * blinkClosure(t_s, p);
}

}  // namespace gazecast
