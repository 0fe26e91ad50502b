// R35, the frame player: docs/frame_player.md, step for step (the Python and JavaScript
// players follow the same steps and the same test vectors).
#include "gazecast/client/frame_player.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gazecast::client {

namespace {

constexpr double kDefaultDelayTicks = 2.0;
constexpr double kDelayBeforeTicksS = 0.1;  // until two ticks give the interval
constexpr double kOffsetSmoothing = 0.05;   // the offset estimate's moving average
constexpr int kOutliersForNewLatency = 30;
constexpr double kDeadBandOfDelay = 0.1;      // the offset in use moves past a tenth of the delay
constexpr double kMaxClockSlew = 0.1;         // the render clock runs at 0.9-1.1 of local time
constexpr double kClockSnapS = 1.0;           // further behind than this, it jumps forward
constexpr double kKeepS = 1.0;                // ticks kept behind the render time
constexpr std::size_t kTicksRemembered = 64;  // distinct t_s kept to tell a tick seen before
constexpr double kMaxEyeSpeedDegS = 700.0 * 0.999;
constexpr double kSameTimeS = 1e-9;  // a render time this close to a tick's is that tick

using Values = FramePlayer::Values;

constexpr std::array<bool, FramePlayer::kFieldCount> kIsYaw = [] {
  std::array<bool, FramePlayer::kFieldCount> yaw{};
  for (const int f : {FramePlayer::kLeftEyeYaw, FramePlayer::kRightEyeYaw, FramePlayer::kHeadYaw,
                      FramePlayer::kShoulderYaw}) {
    yaw[f] = true;
  }
  return yaw;
}();
bool isYaw(int field) { return kIsYaw[field]; }

// A difference of two values of a field; yaws the short way round, into [-180, 180).
double difference(int field, double to, double from) {
  const double d = to - from;
  return isYaw(field) ? d - 360.0 * std::floor((d + 180.0) / 360.0) : d;
}

Values valuesOf(const v1::CharacterFrame& f) {
  Values v{};
  v[FramePlayer::kLeftEyeYaw] = f.left_eye().yaw_deg();
  v[FramePlayer::kLeftEyePitch] = f.left_eye().pitch_deg();
  v[FramePlayer::kRightEyeYaw] = f.right_eye().yaw_deg();
  v[FramePlayer::kRightEyePitch] = f.right_eye().pitch_deg();
  v[FramePlayer::kHeadYaw] = f.head().yaw_deg();
  v[FramePlayer::kHeadPitch] = f.head().pitch_deg();
  v[FramePlayer::kHeadRoll] = f.head().roll_deg();
  v[FramePlayer::kShoulderYaw] = f.shoulder_yaw_deg();
  v[FramePlayer::kLeftLid] = f.left_lid_closure();
  v[FramePlayer::kRightLid] = f.right_lid_closure();
  v[FramePlayer::kGazeX] = f.gaze_dir().x();
  v[FramePlayer::kGazeY] = f.gaze_dir().y();
  v[FramePlayer::kGazeZ] = f.gaze_dir().z();
  v[FramePlayer::kFixationX] = f.fixation_m().x();
  v[FramePlayer::kFixationY] = f.fixation_m().y();
  v[FramePlayer::kFixationZ] = f.fixation_m().z();
  return v;
}

// Lids stay closures, the gaze a unit direction (yaws are not wrapped: only differences).
void normalise(Values& v) {
  v[FramePlayer::kLeftLid] = std::clamp(v[FramePlayer::kLeftLid], 0.0, 1.0);
  v[FramePlayer::kRightLid] = std::clamp(v[FramePlayer::kRightLid], 0.0, 1.0);
  const double length = std::sqrt(v[FramePlayer::kGazeX] * v[FramePlayer::kGazeX] +
                                  v[FramePlayer::kGazeY] * v[FramePlayer::kGazeY] +
                                  v[FramePlayer::kGazeZ] * v[FramePlayer::kGazeZ]);
  if (length > 0.0) {
    for (int f : {FramePlayer::kGazeX, FramePlayer::kGazeY, FramePlayer::kGazeZ}) v[f] /= length;
  }
}

// `from` moved by `scale` times the change from `a` to `b`.
Values advanced(const Values& from, const Values& a, const Values& b, double scale) {
  Values v{};
  for (int f = 0; f < FramePlayer::kFieldCount; ++f)
    v[f] = from[f] + scale * difference(f, b[f], a[f]);
  return v;
}

void writeValues(const Values& v, v1::CharacterFrame& f) {
  f.mutable_left_eye()->set_yaw_deg(v[FramePlayer::kLeftEyeYaw]);
  f.mutable_left_eye()->set_pitch_deg(v[FramePlayer::kLeftEyePitch]);
  f.mutable_right_eye()->set_yaw_deg(v[FramePlayer::kRightEyeYaw]);
  f.mutable_right_eye()->set_pitch_deg(v[FramePlayer::kRightEyePitch]);
  f.mutable_head()->set_yaw_deg(v[FramePlayer::kHeadYaw]);
  f.mutable_head()->set_pitch_deg(v[FramePlayer::kHeadPitch]);
  if (f.head().has_roll_deg()) f.mutable_head()->set_roll_deg(v[FramePlayer::kHeadRoll]);
  f.set_shoulder_yaw_deg(v[FramePlayer::kShoulderYaw]);
  f.set_left_lid_closure(v[FramePlayer::kLeftLid]);
  f.set_right_lid_closure(v[FramePlayer::kRightLid]);
  auto* gaze = f.mutable_gaze_dir();
  gaze->set_x(v[FramePlayer::kGazeX]);
  gaze->set_y(v[FramePlayer::kGazeY]);
  gaze->set_z(v[FramePlayer::kGazeZ]);
  auto* fixation = f.mutable_fixation_m();
  fixation->set_x(v[FramePlayer::kFixationX]);
  fixation->set_y(v[FramePlayer::kFixationY]);
  fixation->set_z(v[FramePlayer::kFixationZ]);
}

// Step 4: an eye's change from the last output scaled down to what 700 deg/s allows.
void limitEyeSpeed(Values& v, const Values& last, double dt_s) {
  const double max_step = kMaxEyeSpeedDegS * dt_s;
  for (const auto& [yaw, pitch] :
       {std::pair{FramePlayer::kLeftEyeYaw, FramePlayer::kLeftEyePitch},
        std::pair{FramePlayer::kRightEyeYaw, FramePlayer::kRightEyePitch}}) {
    const double d_yaw = difference(yaw, v[yaw], last[yaw]), d_pitch = v[pitch] - last[pitch];
    const double step = std::sqrt(d_yaw * d_yaw + d_pitch * d_pitch);
    if (step > max_step) {
      const double scale = max_step / step;
      v[yaw] = last[yaw] + d_yaw * scale;
      v[pitch] = last[pitch] + d_pitch * scale;
    }
  }
}

}  // namespace

FramePlayer::FramePlayer(Options options) : options_(options) {
  if (options_.delay_s && !(std::isfinite(*options_.delay_s) && *options_.delay_s > 0.0)) {
    throw std::invalid_argument("FramePlayer: delay_s must be positive and finite");
  }
  if (!(std::isfinite(options_.max_extrapolation_s) && options_.max_extrapolation_s >= 0.0)) {
    throw std::invalid_argument("FramePlayer: max_extrapolation_s must be >= 0 and finite");
  }
}

double FramePlayer::delayS() const {
  if (options_.delay_s) return *options_.delay_s;
  return tick_interval_s_ > 0.0 ? kDefaultDelayTicks * tick_interval_s_ : kDelayBeforeTicksS;
}

// The clock learns from each tick once: the other characters' frames of a tick already seen
// change nothing (or a crowd would count one stall's burst many times over).
void FramePlayer::observeArrival(double t_s, double arrival_s) {
  auto& seen = ticks_seen_;
  const auto at = std::lower_bound(seen.begin(), seen.end(), t_s);
  if (at != seen.end() && *at == t_s) return;
  if (at == seen.begin() && seen.size() == kTicksRemembered) return;  // older than all
  // The tick interval: the shortest gap between remembered ticks.
  const auto shorterInterval = [&](double interval) {
    if (tick_interval_s_ == 0.0 || interval < tick_interval_s_) tick_interval_s_ = interval;
  };
  if (at != seen.begin()) shorterInterval(t_s - *(at - 1));
  if (at != seen.end()) shorterInterval(*at - t_s);
  const bool first = seen.empty();
  seen.insert(at, t_s);
  if (seen.size() > kTicksRemembered) seen.pop_front();

  const double offset = arrival_s - t_s;
  if (first) {
    offset_estimate_s_ = offset_used_s_ = offset;
    return;
  }
  if (offset > offset_estimate_s_ + delayS()) {
    // A stall's burst, unless it goes on: then the latency really changed.
    if (++outliers_in_a_row_ >= kOutliersForNewLatency) {
      offset_estimate_s_ = offset;
      outliers_in_a_row_ = 0;
    }
  } else {
    outliers_in_a_row_ = 0;
    offset_estimate_s_ += kOffsetSmoothing * (offset - offset_estimate_s_);
  }
  if (std::abs(offset_estimate_s_ - offset_used_s_) > kDeadBandOfDelay * delayS()) {
    offset_used_s_ = offset_estimate_s_;
  }
}

bool FramePlayer::push(const v1::CharacterFrame& frame, double t_s, double arrival_s) {
  if (!std::isfinite(t_s) || !std::isfinite(arrival_s)) return false;
  observeArrival(t_s, arrival_s);
  Track& track = tracks_[frame.character_id()];
  auto& ticks = track.ticks;
  auto at = std::lower_bound(ticks.begin(), ticks.end(), t_s,
                             [](const Tick& tick, double t) { return tick.t_s < t; });
  if (at != ticks.end() && at->t_s == t_s) {
    at->values = valuesOf(frame);
    at->frame = frame;
    return true;
  }
  // A tick too old to keep lends its frame's storage to the new one: a steady stream
  // allocates nothing (a frame's copy would otherwise allocate each of its messages).
  Tick tick;
  if (at == ticks.end() && droppable(track)) {
    tick = std::move(track.ticks.front());
    ticks.pop_front();
    at = ticks.end();
  }
  tick.t_s = t_s;
  tick.values = valuesOf(frame);
  tick.frame = frame;
  ticks.insert(at, std::move(tick));
  dropOld(track);
  return true;
}

bool FramePlayer::droppable(const Track& track) const {
  return std::isfinite(render_s_) && track.ticks.size() > 2 &&
         track.ticks.front().t_s < render_s_ - kKeepS;
}

void FramePlayer::dropOld(Track& track) const {
  while (droppable(track)) track.ticks.pop_front();
}

void FramePlayer::advanceClock(double now_s) {
  const double target = now_s - offset_used_s_ - delayS();
  if (!std::isfinite(render_s_)) {
    render_s_ = target;
    last_now_s_ = now_s;
    return;
  }
  const double elapsed = now_s - last_now_s_;
  if (elapsed <= 0.0) return;  // the same display frame, or time given out of order
  last_now_s_ = now_s;
  const double free = render_s_ + elapsed;
  const double error = target - free;
  const double next = error > kClockSnapS ? target
                                          : free + std::clamp(error, -kMaxClockSlew * elapsed,
                                                              kMaxClockSlew * elapsed);
  render_s_ = std::max(render_s_, next);
}

FramePlayer::Tick& FramePlayer::truthAt(Track& track, Values& truth, bool& extrapolating) const {
  auto& ticks = track.ticks;
  const double r = render_s_;
  // The tick at or before the render time (rounding error never picks the one before it),
  // looked for from the newest: the render time is a delay behind it, a few ticks.
  auto after = ticks.end();
  while (after != ticks.begin() && (after - 1)->t_s > r + kSameTimeS) --after;
  extrapolating = false;
  if (after == ticks.begin()) {
    truth = ticks.front().values;
    return ticks.front();
  }
  Tick& a = *(after - 1);
  if (after == ticks.end()) {
    // Ticks stopped (or the next is late): go on at the last velocity, then hold.
    extrapolating = r > a.t_s + kSameTimeS;
    truth = a.values;
    if (ticks.size() >= 2) {
      const Tick& before = ticks[ticks.size() - 2];
      const double lead = std::clamp(r - a.t_s, 0.0, options_.max_extrapolation_s);
      truth = advanced(a.values, before.values, a.values, lead / (a.t_s - before.t_s));
      normalise(truth);
    }
    return a;
  }
  const Tick& b = *after;
  truth = advanced(a.values, a.values, b.values, std::max(0.0, r - a.t_s) / (b.t_s - a.t_s));
  normalise(truth);
  return a;
}

const v1::CharacterFrame* FramePlayer::sampleView(const std::string& character_id, double now_s) {
  const auto found = tracks_.find(character_id);
  if (found == tracks_.end() || found->second.ticks.empty() || !std::isfinite(now_s)) {
    return nullptr;
  }
  Track& track = found->second;
  // (Old ticks go at the next push, which reuses their storage: docs/frame_player.md.)
  advanceClock(now_s);

  Values output{};
  bool extrapolating = false;
  Tick& source = truthAt(track, output, extrapolating);
  const double delay = delayS();
  // Step 3: ticks resumed after a gap; blend the difference from what was shown away.
  if (track.has_output && track.extrapolating && !extrapolating) {
    for (int f = 0; f < kFieldCount; ++f) {
      track.rejoin_error[f] = difference(f, track.output[f], output[f]);
    }
    track.rejoin_start_s = now_s;
    track.rejoining = true;
  }
  if (track.rejoining) {
    const double weight = (track.rejoin_start_s + delay - now_s) / delay;
    if (weight <= 0.0) {
      track.rejoining = false;
    } else {
      output = advanced(output, Values{}, track.rejoin_error, std::min(weight, 1.0));
      normalise(output);
    }
  }
  // Step 4: no eye faster than 700 deg/s, whatever the clock or the rejoin did.
  // (A second sample at the same `now` keeps the eyes where the first put them.)
  if (track.has_output) {
    limitEyeSpeed(output, track.output, std::max(0.0, now_s - track.output_now_s));
  }
  track.output = output;
  track.output_now_s = now_s;
  track.has_output = true;
  track.extrapolating = extrapolating;

  // Step 5: the tick's own frame carries the discrete fields; its continuous ones are the
  // output's (the tick's own values are kept apart, in `values`), so nothing is copied.
  writeValues(output, source.frame);
  return &source.frame;
}

bool FramePlayer::sampleInto(const std::string& character_id, double now_s,
                             v1::CharacterFrame& out) {
  const v1::CharacterFrame* shown = sampleView(character_id, now_s);
  if (shown) out.CopyFrom(*shown);
  return shown != nullptr;
}

std::optional<v1::CharacterFrame> FramePlayer::sample(const std::string& character_id,
                                                      double now_s) {
  const v1::CharacterFrame* shown = sampleView(character_id, now_s);
  if (!shown) return std::nullopt;
  return *shown;
}

}  // namespace gazecast::client
