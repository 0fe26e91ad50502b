#include "motor/gaze_motor.hpp"

#include <algorithm>
#include <cmath>

namespace gazecast {
namespace {

// Time for a joint to reach full speed from rest: keeps head and shoulder motion smooth
// (bounded acceleration) while still short next to a look's length.
constexpr double kRampTimeS = 0.12;
// A target that gets this far ahead of a pursuing eye is caught up with a saccade.
constexpr double kCatchUpSaccadeDeg = 2.0;
// "On target" tolerances for ARRIVED.
constexpr double kEyeOnTargetDeg = 0.25;
constexpr double kHeadOnTargetDeg = 0.5;
// R23 Coordinated large shifts: ARRIVED needs the gaze this near its target (unless a limit stops
// it short).
constexpr double kGazeOnTargetDeg = 1.0;
// R23 Coordinated large shifts: head and shoulder peak speed per degree of gaze shift (Zangemeister
// et al. 1981: peak head velocity grows about linearly with amplitude); head_speed_deg_s and
// shoulder_speed_deg_s stay the floor, so small shifts move at the profile's pace.
constexpr double kShiftSpeedPerDegS = 2.5;
// R23 Coordinated large shifts: the eyes and the head never set off in opposite directions by more
// than this.
constexpr double kOppositeDeg = 5.0;
// R22 Eye-head split: the head's share of a shift beyond its window approaches s_inf(alignment)
// with this scale (deg) per unit of (1 - alignment); see eyeShare.
constexpr double kShareScaleDeg = 28.0;
constexpr double kShareExponent = 4.5;

double sign(double x) { return x < 0.0 ? -1.0 : 1.0; }
// `share` of the way from `from` to `to` (a saccade's profile).
double between(double from, double to, double share) { return from + (to - from) * share; }

// R22 Eye-head split: how much of a head-turning shift of `amplitude` (deg, from the head's
// position) the eyes keep. The head's share s of the shift rises smoothly from 0 at the head
// window:
//   s = s_inf * (1 - exp(-(|amplitude| - window) / tau)),
//   s_inf = 1 - (1 - alignment)^4.5, tau = 28 deg * (1 - alignment),
// so alignment 1 points the head at the target (R12 Eyes, head and shoulders) and the default 0.4
// gives a share of about 0.23 at 20 deg, 0.40 at 25, 0.53 at 30, 0.84 at 60, 0.89 at 90 (Freedman &
// Sparks 1997; Stahl 1999), the eyes ending 10-14 deg off centre. Whatever the alignment, the eyes
// keep at most `eye_limit` (their range less eye_margin_deg): alignment 0 turns the head only that
// far.
double eyeShare(double amplitude, double window, double eye_limit, double alignment) {
  if (alignment >= 1.0) return 0.0;
  const double size = std::abs(amplitude);
  const double beyond = std::max(0.0, size - window);
  const double s_inf = 1.0 - std::pow(1.0 - alignment, kShareExponent);
  const double head =
      std::max(size * s_inf * (1.0 - std::exp(-beyond / (kShareScaleDeg * (1.0 - alignment)))),
               size - std::max(0.0, eye_limit));
  return sign(amplitude) * (size - std::clamp(head, 0.0, size));
}

}  // namespace

void SmoothAxis::moveToward(double goal_deg, double max_speed_deg_s, double dt_s) {
  const double error = goal_deg - angle_deg;
  if (std::abs(error) < 1e-9 && std::abs(velocity_deg_s) < 1e-9) {
    angle_deg = goal_deg;
    velocity_deg_s = 0.0;
    return;
  }
  const double accel = max_speed_deg_s / kRampTimeS;
  // Brake so as to stop at the goal: v^2 = 2 a d.
  const double wanted =
      sign(error) * std::min(max_speed_deg_s, std::sqrt(2.0 * accel * std::abs(error)));
  velocity_deg_s += std::clamp(wanted - velocity_deg_s, -accel * dt_s, accel * dt_s);
  velocity_deg_s = std::clamp(velocity_deg_s, -max_speed_deg_s, max_speed_deg_s);
  const double step = velocity_deg_s * dt_s;
  if ((error > 0.0 && step >= error) || (error < 0.0 && step <= error)) {
    angle_deg = goal_deg;
    velocity_deg_s = 0.0;
  } else {
    angle_deg += step;
  }
}

Vec3 GazeMotor::headDirection(const BodyPose& body) const {
  return geom::directionOf(body.heading_deg + shoulder_yaw_.angle_deg + neck_yaw_.angle_deg,
                           neck_pitch_.angle_deg);
}

const geom::Frame3& GazeMotor::headFrame(const BodyPose& body) const {
  const double yaw = body.heading_deg + shoulder_yaw_.angle_deg + neck_yaw_.angle_deg;
  const double pitch = neck_pitch_.angle_deg;
  if (!(yaw == head_frame_yaw_deg_ && pitch == head_frame_pitch_deg_ &&
        head_roll_deg_ == head_frame_roll_deg_)) {
    head_frame_ = geom::Frame3::fromYawPitch(yaw, pitch).rolled(head_roll_deg_);
    head_frame_yaw_deg_ = yaw;
    head_frame_pitch_deg_ = pitch;
    head_frame_roll_deg_ = head_roll_deg_;
  }
  return head_frame_;
}

void GazeMotor::setTrackedHead(double yaw_deg, double pitch_deg, double roll_deg) {
  head_tracked_ = true;
  mode_ = HeadMode::kHold;
  shoulder_yaw_ = {};
  neck_yaw_ = {geom::wrapDeg(yaw_deg), 0.0};
  neck_pitch_ = {pitch_deg, 0.0};
  head_roll_deg_ = roll_deg;
  neck_at_goal_ = true;
}

void GazeMotor::placeEyes(const EyeAngles& left, const EyeAngles& right) {
  left_eye_yaw_deg_ = left.yaw_deg;
  right_eye_yaw_deg_ = right.yaw_deg;
  eye_pitch_deg_ = 0.5 * (left.pitch_deg + right.pitch_deg);
  in_saccade_ = false;
  lag_yaw_deg_ = 0.0;
  lag_pitch_deg_ = 0.0;
}

Vec3 GazeMotor::gazeDirection(const BodyPose& body, double yaw_offset_deg,
                              double pitch_offset_deg) const {
  const geom::Frame3& head = headFrame(body);
  const double cyclopean_yaw = 0.5 * (left_eye_yaw_deg_ + right_eye_yaw_deg_);
  return head.toWorld(
      geom::directionOf(cyclopean_yaw + yaw_offset_deg, eye_pitch_deg_ + pitch_offset_deg));
}

geom::YawPitch GazeMotor::targetRelativeToBody(const BodyPose& body, const Vec3& target) {
  const auto frame = geom::Frame3::fromYawPitch(body.heading_deg, 0.0);
  return geom::yawPitchOf(frame.toLocal(target - eyeCentre(body)));
}

geom::YawPitch GazeMotor::targetRelativeToHead(const BodyPose& body, const Vec3& target) const {
  const geom::Frame3& head = headFrame(body);
  return geom::yawPitchOf(head.toLocal(target - eyeCentre(body)));
}

// The eyes' reach now: the ocular motor range, or (R23 Coordinated large shifts) while the head
// still turns toward its goal, the range less eye_margin_deg, so the eyes never wait pinned at
// their limit.
GazeMotor::EyeLimits GazeMotor::eyeLimits(const Profile& profile) const {
  // R37 Head-only headset eyes: the head will not come to help, so the eyes keep their margin.
  if (head_tracked_ ||
      (profile.coordinated_shifts != 0.0 && mode_ == HeadMode::kTrack && !neck_at_goal_)) {
    return {std::max(1.0, profile.eye_range_yaw_deg - profile.eye_margin_deg),
            std::max(1.0, profile.eye_range_pitch_deg - profile.eye_margin_deg)};
  }
  return {profile.eye_range_yaw_deg, profile.eye_range_pitch_deg};
}

// R12 Eyes, head and shoulders: each eye points at the fixation point from its own position
// (vergence), limited to the ocular motor range and to max_vergence_deg; the eyes never diverge or
// cross.
GazeMotor::EyeGoal GazeMotor::desiredEyes(const BodyPose& body, const Vec3& target,
                                          const Profile& profile, EyeLimits limits) const {
  const geom::Frame3& head = headFrame(body);
  const Vec3 centre = eyeCentre(body);
  const Vec3 half_ipd = head.left * (0.5 * body.ipd_m);
  const Vec3 to_centre = head.toLocal(target - centre);
  if (glm::length(to_centre) < 1e-6) {
    return {left_eye_yaw_deg_, right_eye_yaw_deg_, eye_pitch_deg_};
  }
  const double left_yaw = geom::yawOf(head.toLocal(target - (centre + half_ipd)));
  const double right_yaw = geom::yawOf(head.toLocal(target - (centre - half_ipd)));
  const double pitch = geom::pitchOf(to_centre);

  // The left eye sits at +X: converging on a near target turns it right (negative yaw).
  const double vergence = std::clamp(right_yaw - left_yaw, 0.0, profile.max_vergence_deg);
  const double half_vergence = 0.5 * vergence;
  const double range = limits.yaw_deg;
  double wanted = 0.5 * (left_yaw + right_yaw);
  if (profile.coordinated_shifts != 0.0 && mode_ != HeadMode::kHold &&
      std::abs(wanted) > range - half_vergence) {
    // R23 Coordinated large shifts: a target out of the eyes' reach (behind, say) is sought on the
    // side the head is turning to, so eyes and head never set off in opposite directions.
    const double head_to_go =
        geom::wrapDeg(head_goal_yaw_deg_ - shoulder_yaw_.angle_deg - neck_yaw_.angle_deg);
    if (std::abs(head_to_go) > kOppositeDeg && sign(head_to_go) != sign(wanted)) {
      wanted = sign(head_to_go) * range;
    }
  }
  const double cyclopean = std::clamp(wanted, -range + half_vergence, range - half_vergence);
  const double eye_pitch = std::clamp(pitch, -limits.pitch_deg, limits.pitch_deg);
  return {cyclopean - half_vergence, cyclopean + half_vergence, eye_pitch,
          cyclopean != wanted || eye_pitch != pitch};
}

GazeMotor::EyeGoal GazeMotor::saccadeEyes(const EyeGoal& goal, double share) const {
  return {between(saccade_start_.left_yaw_deg, goal.left_yaw_deg, share),
          between(saccade_start_.right_yaw_deg, goal.right_yaw_deg, share),
          between(saccade_start_.pitch_deg, goal.pitch_deg, share), goal.limited};
}

void GazeMotor::startSaccade(const EyeGoal& goal) {
  const double d_yaw = 0.5 * (goal.left_yaw_deg + goal.right_yaw_deg) -
                       0.5 * (left_eye_yaw_deg_ + right_eye_yaw_deg_);
  const double d_pitch = goal.pitch_deg - eye_pitch_deg_;
  const double amplitude = std::sqrt(d_yaw * d_yaw + d_pitch * d_pitch);
  in_saccade_ = true;
  saccade_elapsed_s_ = 0.0;
  saccade_duration_s_ = mainSequenceS(amplitude);  // R13 main sequence
  saccade_start_ = {left_eye_yaw_deg_, right_eye_yaw_deg_, eye_pitch_deg_};
}

// R12 Eyes, head and shoulders: which head goal a target calls for. Inside the window around the
// centre the head returns to the centre; inside the window around the current head it stays;
// otherwise it turns to the target. A target the eyes could not reach from the goal makes the head
// turn.
void GazeMotor::updateHeadGoal(double target_yaw, double target_pitch, const Profile& profile) {
  const auto inWindow = [&](double yaw, double pitch) {
    return std::abs(geom::wrapDeg(target_yaw - yaw)) <= profile.head_window_yaw_deg &&
           std::abs(target_pitch - pitch) <= profile.head_window_pitch_deg;
  };
  const auto eyesReach = [&](double yaw, double pitch) {
    return std::abs(geom::wrapDeg(target_yaw - yaw)) <= profile.eye_range_yaw_deg &&
           std::abs(target_pitch - pitch) <= profile.eye_range_pitch_deg;
  };
  switch (mode_) {
    case HeadMode::kHold:
      return;
    case HeadMode::kCentre:
    case HeadMode::kStay:
      // R14 Target tracking: the head follows once the target leaves its window.
      if (inWindow(head_goal_yaw_deg_, head_goal_pitch_deg_) &&
          eyesReach(head_goal_yaw_deg_, head_goal_pitch_deg_)) {
        return;
      }
      mode_ = HeadMode::kTrack;
      // R22 Eye-head split: the head takes its share of the shift from where it stands; the eyes
      // keep the rest, and the head tracks the target keeping that split (R14 Target tracking).
      eye_share_yaw_deg_ =
          eyeShare(geom::wrapDeg(target_yaw - head_goal_yaw_deg_), profile.head_window_yaw_deg,
                   profile.eye_range_yaw_deg - profile.eye_margin_deg, profile.head_alignment);
      eye_share_pitch_deg_ =
          eyeShare(target_pitch - head_goal_pitch_deg_, profile.head_window_pitch_deg,
                   profile.eye_range_pitch_deg - profile.eye_margin_deg, profile.head_alignment);
      [[fallthrough]];
    case HeadMode::kTrack:
      head_goal_yaw_deg_ = target_yaw - eye_share_yaw_deg_;
      head_goal_pitch_deg_ = target_pitch - eye_share_pitch_deg_;
      return;
  }
}

void GazeMotor::beginLook(const BodyPose& body, const Vec3& target, bool keep_head_still,
                          const Profile& profile) {
  const auto t = targetRelativeToBody(body, target);
  const double head_yaw = shoulder_yaw_.angle_deg + neck_yaw_.angle_deg;
  const double head_pitch = neck_pitch_.angle_deg;
  eye_share_yaw_deg_ = 0.0;
  eye_share_pitch_deg_ = 0.0;
  if (profile.coordinated_shifts != 0.0) {
    // R23 Coordinated large shifts: the larger the shift, the faster head and shoulders carry it.
    const Vec3 to_target = target - eyeCentre(body);
    const double amplitude =
        glm::length(to_target) > 1e-9 ? geom::angleBetweenDeg(gazeDirection(body), to_target) : 0.0;
    shift_head_speed_deg_s_ = std::max(profile.head_speed_deg_s, kShiftSpeedPerDegS * amplitude);
    shift_shoulder_speed_deg_s_ =
        std::max(profile.shoulder_speed_deg_s, kShiftSpeedPerDegS * amplitude);
  } else {
    shift_head_speed_deg_s_ = 0.0;
    shift_shoulder_speed_deg_s_ = 0.0;
  }
  last_target_yaw_deg_ = t.yaw_deg;
  last_target_pitch_deg_ = t.pitch_deg;
  lag_yaw_deg_ = 0.0;
  lag_pitch_deg_ = 0.0;
  if (keep_head_still || head_tracked_) {  // R37: the model never moves a tracked head
    mode_ = HeadMode::kHold;
  } else if (std::abs(t.yaw_deg) <= profile.head_window_yaw_deg &&
             std::abs(t.pitch_deg) <= profile.head_window_pitch_deg) {
    mode_ = HeadMode::kCentre;
    head_goal_yaw_deg_ = 0.0;
    head_goal_pitch_deg_ = 0.0;
  } else {
    mode_ = HeadMode::kStay;
    head_goal_yaw_deg_ = head_yaw;
    head_goal_pitch_deg_ = head_pitch;
  }
  updateHeadGoal(t.yaw_deg, t.pitch_deg, profile);
  neck_at_goal_ = head_tracked_;  // R37: a tracked head is where it is
  settled_ = false;
  startSaccade(desiredEyes(body, target, profile, eyeLimits(profile)));
}

void GazeMotor::advance(const BodyPose& body, const Vec3& target, const Profile& profile,
                        double dt_s, double max_head_yaw_deg) {
  const auto t = targetRelativeToBody(body, target);
  updateHeadGoal(t.yaw_deg, t.pitch_deg, profile);

  bool shoulders_at_goal = true;
  if (mode_ != HeadMode::kHold) {
    // R12 Eyes, head and shoulders: the half shoulder turn beyond the threshold, else back to the
    // body's forward (half the head's goal: with R22's split the head does not point at the
    // target).
    shoulder_goal_deg_ = std::abs(t.yaw_deg) > profile.shoulder_threshold_yaw_deg
                             ? 0.5 * (t.yaw_deg - eye_share_yaw_deg_)
                             : 0.0;
    shoulder_yaw_.moveToward(shoulder_goal_deg_, shoulderSpeed(profile), dt_s);
    shoulders_at_goal = std::abs(shoulder_goal_deg_ - shoulder_yaw_.angle_deg) < kHeadOnTargetDeg;
    // Neck goal relative to the shoulders, within the neck limits.
    const double head_goal_yaw =
        std::clamp(head_goal_yaw_deg_, -max_head_yaw_deg, max_head_yaw_deg);
    const double neck_yaw_goal =
        std::clamp(geom::wrapDeg(head_goal_yaw - shoulder_yaw_.angle_deg),
                   -profile.head_range_yaw_deg, profile.head_range_yaw_deg);
    const double neck_pitch_goal = std::clamp(head_goal_pitch_deg_, -profile.head_range_pitch_deg,
                                              profile.head_range_pitch_deg);
    neck_yaw_.moveToward(neck_yaw_goal, headSpeed(profile), dt_s);
    neck_pitch_.moveToward(neck_pitch_goal, headSpeed(profile), dt_s);
    neck_at_goal_ = std::abs(neck_yaw_goal - neck_yaw_.angle_deg) < kHeadOnTargetDeg &&
                    std::abs(neck_pitch_goal - neck_pitch_.angle_deg) < kHeadOnTargetDeg;
  } else {
    neck_at_goal_ = true;
  }

  // Eyes: desired angles relative to the head as it now stands.
  const EyeGoal goal = desiredEyes(body, target, profile, eyeLimits(profile));
  if (profile.coordinated_shifts != 0.0) {
    advanceCoordinatedEyes(goal, t, profile, dt_s);
  } else {
    advancePaperEyes(goal, profile, dt_s);
  }
  const bool eyes_on_goal = !in_saccade_ &&
                            std::abs(goal.left_yaw_deg - left_eye_yaw_deg_) < kEyeOnTargetDeg &&
                            std::abs(goal.right_yaw_deg - right_eye_yaw_deg_) < kEyeOnTargetDeg &&
                            std::abs(goal.pitch_deg - eye_pitch_deg_) < kEyeOnTargetDeg;
  settled_ = eyes_on_goal && neck_at_goal_;
  if (head_tracked_ && settled_) {
    // R37 Head-only headset eyes: ARRIVED only with the gaze within a degree of the target (a
    // target beyond the eyes' reach waits for the person to turn).
    const Vec3 to_target = target - eyeCentre(body);
    settled_ =
        !goal.limited && (glm::length(to_target) < 1e-9 ||
                          geom::angleBetweenDeg(gazeDirection(body), to_target) < kGazeOnTargetDeg);
  } else if (profile.coordinated_shifts != 0.0 && settled_) {
    // R23 Coordinated large shifts: on target means the gaze within a degree of it, every joint at
    // rest; short of it only when a limit stops the eyes and every joint has stopped there.
    const Vec3 to_target = target - eyeCentre(body);
    const bool on_target = glm::length(to_target) < 1e-9 ||
                           geom::angleBetweenDeg(gazeDirection(body), to_target) < kGazeOnTargetDeg;
    settled_ = shoulders_at_goal && (on_target || goal.limited);
  }
}

// R13 Motion dynamics, R14 as the paper has them: saccades snap to the goal at their end; between
// them the eyes follow it at the head's and shoulders' speeds plus pursuit_max_deg_s (100 in the
// paper preset).
void GazeMotor::advancePaperEyes(const EyeGoal& goal, const Profile& profile, double dt_s) {
  if (in_saccade_) {
    saccade_elapsed_s_ += dt_s;
    if (saccade_elapsed_s_ >= saccade_duration_s_) {
      in_saccade_ = false;
      left_eye_yaw_deg_ = goal.left_yaw_deg;
      right_eye_yaw_deg_ = goal.right_yaw_deg;
      eye_pitch_deg_ = goal.pitch_deg;
    } else {
      const EyeGoal now =
          saccadeEyes(goal, saccadeProgress(saccade_elapsed_s_, saccade_duration_s_));
      left_eye_yaw_deg_ = now.left_yaw_deg;
      right_eye_yaw_deg_ = now.right_yaw_deg;
      eye_pitch_deg_ = now.pitch_deg;
    }
    return;
  }
  // Pursuit and counter-rotation: move along the straight line to the goal (all three
  // angles by the same fraction, so vergence stays within its limits), speed-limited.
  const double d_left = goal.left_yaw_deg - left_eye_yaw_deg_;
  const double d_right = goal.right_yaw_deg - right_eye_yaw_deg_;
  const double d_pitch = goal.pitch_deg - eye_pitch_deg_;
  const double largest = std::max({std::abs(d_left), std::abs(d_right), std::abs(d_pitch)});
  const double limit =
      (profile.head_speed_deg_s + profile.shoulder_speed_deg_s + profile.pursuit_max_deg_s) * dt_s;
  if (largest > limit + kCatchUpSaccadeDeg) {
    startSaccade(goal);
  } else {
    const double fraction = largest > limit ? limit / largest : 1.0;
    left_eye_yaw_deg_ += d_left * fraction;
    right_eye_yaw_deg_ += d_right * fraction;
    eye_pitch_deg_ += d_pitch * fraction;
  }
}

// R23 Coordinated large shifts, R25: the eyes hold the target while head and shoulders turn (their
// counter-rotation is free), follow the target's own motion at most at pursuit_max_deg_s and catch
// up with a saccade once they lag more than kCatchUpSaccadeDeg; no frame moves an eye faster than
// kEyeSpeedLimitDegS, and a goal that jumps (a ball through the head) is caught up with a
// saccade, never in one tick.
void GazeMotor::advanceCoordinatedEyes(const EyeGoal& goal, const geom::YawPitch& target,
                                       const Profile& profile, double dt_s) {
  const double moved_yaw = geom::wrapDeg(target.yaw_deg - last_target_yaw_deg_);
  const double moved_pitch = target.pitch_deg - last_target_pitch_deg_;
  last_target_yaw_deg_ = target.yaw_deg;
  last_target_pitch_deg_ = target.pitch_deg;

  EyeGoal wanted = goal;
  if (in_saccade_) {
    lag_yaw_deg_ = 0.0;  // a saccade aims at where the target is now
    lag_pitch_deg_ = 0.0;
    saccade_elapsed_s_ += dt_s;
    if (saccade_elapsed_s_ < saccade_duration_s_) {
      wanted = saccadeEyes(goal, saccadeProgress(saccade_elapsed_s_, saccade_duration_s_));
    } else {
      in_saccade_ = false;
    }
  } else {
    // R25 Smooth pursuit: pursuit lags the target's motion by what exceeds pursuit_max_deg_s.
    lag_yaw_deg_ += moved_yaw;
    lag_pitch_deg_ += moved_pitch;
    const double lag = std::hypot(lag_yaw_deg_, lag_pitch_deg_);
    const double caught_up = profile.pursuit_max_deg_s * dt_s;
    const double keep = lag > caught_up ? (lag - caught_up) / lag : 0.0;
    lag_yaw_deg_ *= keep;
    lag_pitch_deg_ *= keep;
    if (lag * keep > kCatchUpSaccadeDeg) {
      lag_yaw_deg_ = 0.0;
      lag_pitch_deg_ = 0.0;
      startSaccade(goal);
      return;
    }
    wanted.left_yaw_deg -= lag_yaw_deg_;
    wanted.right_yaw_deg -= lag_yaw_deg_;
    wanted.pitch_deg -= lag_pitch_deg_;
  }
  // R25 Smooth pursuit: at most kEyeSpeedLimitDegS in any frame, both eyes slowed by the same
  // fraction.
  const double d_left = wanted.left_yaw_deg - left_eye_yaw_deg_;
  const double d_right = wanted.right_yaw_deg - right_eye_yaw_deg_;
  const double d_pitch = wanted.pitch_deg - eye_pitch_deg_;
  const double fastest = std::max(std::hypot(d_left, d_pitch), std::hypot(d_right, d_pitch));
  const double cap = kEyeSpeedLimitDegS * dt_s;
  const double fraction = fastest > cap ? cap / fastest : 1.0;
  left_eye_yaw_deg_ += d_left * fraction;
  right_eye_yaw_deg_ += d_right * fraction;
  eye_pitch_deg_ += d_pitch * fraction;
  if (!in_saccade_ && fastest * (1.0 - fraction) > kCatchUpSaccadeDeg) startSaccade(goal);
}

}  // namespace gazecast
