#include "gaze_motor.hpp"

#include <algorithm>
#include <cmath>

namespace gazecast {
namespace {

// Time for a joint to reach full speed from rest: keeps head and shoulder motion smooth
// (bounded acceleration) while still short next to a look's length.
constexpr double kRampTimeS = 0.12;
// R13 main sequence: saccade duration = 21 ms + 2.2 ms per degree of amplitude.
constexpr double kSaccadeBaseS = 0.021;
constexpr double kSaccadePerDegS = 0.0022;
// Smooth pursuit speed on top of the counter-rotation the head and shoulders need.
constexpr double kPursuitDegS = 100.0;
// A target that gets this far ahead of a pursuing eye is caught up with a saccade.
constexpr double kCatchUpSaccadeDeg = 2.0;
// "On target" tolerances for ARRIVED.
constexpr double kEyeOnTargetDeg = 0.25;
constexpr double kHeadOnTargetDeg = 0.5;

double sign(double x) { return x < 0.0 ? -1.0 : 1.0; }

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

Vec3 GazeMotor::eyeCentre(const BodyPose& body) {
  return body.position_m + Vec3(0.0, body.eye_height_m, 0.0);
}

Vec3 GazeMotor::headDirection(const BodyPose& body) const {
  return geom::directionOf(body.heading_deg + shoulder_yaw_.angle_deg + neck_yaw_.angle_deg,
                           neck_pitch_.angle_deg);
}

Vec3 GazeMotor::gazeDirection(const BodyPose& body) const {
  const auto head = geom::Frame3::fromYawPitch(
      body.heading_deg + shoulder_yaw_.angle_deg + neck_yaw_.angle_deg, neck_pitch_.angle_deg);
  const double cyclopean_yaw = 0.5 * (left_eye_yaw_deg_ + right_eye_yaw_deg_);
  return head.toWorld(geom::directionOf(cyclopean_yaw, eye_pitch_deg_));
}

geom::YawPitch GazeMotor::targetRelativeToBody(const BodyPose& body, const Vec3& target) {
  const auto frame = geom::Frame3::fromYawPitch(body.heading_deg, 0.0);
  return geom::yawPitchOf(frame.toLocal(target - eyeCentre(body)));
}

geom::YawPitch GazeMotor::targetRelativeToHead(const BodyPose& body, const Vec3& target) const {
  const auto head = geom::Frame3::fromYawPitch(
      body.heading_deg + shoulder_yaw_.angle_deg + neck_yaw_.angle_deg, neck_pitch_.angle_deg);
  return geom::yawPitchOf(head.toLocal(target - eyeCentre(body)));
}

// R12: each eye points at the fixation point from its own position (vergence), limited to
// the ocular motor range and to max_vergence_deg; the eyes never diverge or cross.
GazeMotor::EyeGoal GazeMotor::desiredEyes(const BodyPose& body, const Vec3& target,
                                          const Profile& profile) const {
  const auto head = geom::Frame3::fromYawPitch(
      body.heading_deg + shoulder_yaw_.angle_deg + neck_yaw_.angle_deg, neck_pitch_.angle_deg);
  const Vec3 centre = eyeCentre(body);
  const Vec3 half_ipd = head.left * (0.5 * body.ipd_m);
  const Vec3 to_centre = head.toLocal(target - centre);
  if (glm::length(to_centre) < 1e-6) {
    return {left_eye_yaw_deg_, right_eye_yaw_deg_, eye_pitch_deg_};
  }
  const double left_yaw = geom::yawPitchOf(head.toLocal(target - (centre + half_ipd))).yaw_deg;
  const double right_yaw = geom::yawPitchOf(head.toLocal(target - (centre - half_ipd))).yaw_deg;
  const double pitch = geom::yawPitchOf(to_centre).pitch_deg;

  // The left eye sits at +X: converging on a near target turns it right (negative yaw).
  const double vergence = std::clamp(right_yaw - left_yaw, 0.0, profile.max_vergence_deg);
  const double half_vergence = 0.5 * vergence;
  const double range = profile.eye_range_yaw_deg;
  const double cyclopean =
      std::clamp(0.5 * (left_yaw + right_yaw), -range + half_vergence, range - half_vergence);
  return {cyclopean - half_vergence, cyclopean + half_vergence,
          std::clamp(pitch, -profile.eye_range_pitch_deg, profile.eye_range_pitch_deg)};
}

void GazeMotor::startSaccade(const EyeGoal& goal) {
  const double d_yaw = 0.5 * (goal.left_yaw_deg + goal.right_yaw_deg) -
                       0.5 * (left_eye_yaw_deg_ + right_eye_yaw_deg_);
  const double d_pitch = goal.pitch_deg - eye_pitch_deg_;
  const double amplitude = std::sqrt(d_yaw * d_yaw + d_pitch * d_pitch);
  in_saccade_ = true;
  saccade_elapsed_s_ = 0.0;
  saccade_duration_s_ = kSaccadeBaseS + kSaccadePerDegS * amplitude;  // R13 main sequence
  saccade_start_ = {left_eye_yaw_deg_, right_eye_yaw_deg_, eye_pitch_deg_};
}

// R12: which head goal a target calls for. Inside the window around the centre the head
// returns to the centre; inside the window around the current head it stays; otherwise it
// turns to the target. A target the eyes could not reach from the goal makes the head turn.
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
      // R14: the head follows once the target leaves its window.
      if (inWindow(head_goal_yaw_deg_, head_goal_pitch_deg_) &&
          eyesReach(head_goal_yaw_deg_, head_goal_pitch_deg_)) {
        return;
      }
      mode_ = HeadMode::kTrack;
      [[fallthrough]];
    case HeadMode::kTrack:
      head_goal_yaw_deg_ = target_yaw;
      head_goal_pitch_deg_ = target_pitch;
      return;
  }
}

void GazeMotor::beginLook(const BodyPose& body, const Vec3& target, bool keep_head_still,
                          const Profile& profile) {
  const auto t = targetRelativeToBody(body, target);
  const double head_yaw = shoulder_yaw_.angle_deg + neck_yaw_.angle_deg;
  const double head_pitch = neck_pitch_.angle_deg;
  if (keep_head_still) {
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
  neck_at_goal_ = false;
  settled_ = false;
  startSaccade(desiredEyes(body, target, profile));
}

void GazeMotor::advance(const BodyPose& body, const Vec3& target, const Profile& profile,
                        double dt_s) {
  const auto t = targetRelativeToBody(body, target);
  updateHeadGoal(t.yaw_deg, t.pitch_deg, profile);

  if (mode_ != HeadMode::kHold) {
    // R12: the half shoulder turn beyond the threshold, else back to the body's forward.
    shoulder_goal_deg_ =
        std::abs(t.yaw_deg) > profile.shoulder_threshold_yaw_deg ? 0.5 * t.yaw_deg : 0.0;
    shoulder_yaw_.moveToward(shoulder_goal_deg_, profile.shoulder_speed_deg_s, dt_s);
    // Neck goal relative to the shoulders, within the neck limits.
    const double neck_yaw_goal =
        std::clamp(geom::wrapDeg(head_goal_yaw_deg_ - shoulder_yaw_.angle_deg),
                   -profile.head_range_yaw_deg, profile.head_range_yaw_deg);
    const double neck_pitch_goal = std::clamp(head_goal_pitch_deg_, -profile.head_range_pitch_deg,
                                              profile.head_range_pitch_deg);
    neck_yaw_.moveToward(neck_yaw_goal, profile.head_speed_deg_s, dt_s);
    neck_pitch_.moveToward(neck_pitch_goal, profile.head_speed_deg_s, dt_s);
    neck_at_goal_ = std::abs(neck_yaw_goal - neck_yaw_.angle_deg) < kHeadOnTargetDeg &&
                    std::abs(neck_pitch_goal - neck_pitch_.angle_deg) < kHeadOnTargetDeg;
  } else {
    neck_at_goal_ = true;
  }

  // Eyes: desired angles relative to the head as it now stands.
  const EyeGoal goal = desiredEyes(body, target, profile);
  if (in_saccade_) {
    saccade_elapsed_s_ += dt_s;
    if (saccade_elapsed_s_ >= saccade_duration_s_) {
      in_saccade_ = false;
      left_eye_yaw_deg_ = goal.left_yaw_deg;
      right_eye_yaw_deg_ = goal.right_yaw_deg;
      eye_pitch_deg_ = goal.pitch_deg;
    } else {
      // Half-cosine velocity profile: peak speed pi/2 * amplitude / duration, which the
      // main sequence keeps under about 700 deg/s.
      const double s =
          0.5 * (1.0 - std::cos(std::numbers::pi * saccade_elapsed_s_ / saccade_duration_s_));
      left_eye_yaw_deg_ =
          saccade_start_.left_yaw_deg + (goal.left_yaw_deg - saccade_start_.left_yaw_deg) * s;
      right_eye_yaw_deg_ =
          saccade_start_.right_yaw_deg + (goal.right_yaw_deg - saccade_start_.right_yaw_deg) * s;
      eye_pitch_deg_ = saccade_start_.pitch_deg + (goal.pitch_deg - saccade_start_.pitch_deg) * s;
    }
  } else {
    // Pursuit and counter-rotation: move along the straight line to the goal (all three
    // angles by the same fraction, so vergence stays within its limits), speed-limited.
    const double d_left = goal.left_yaw_deg - left_eye_yaw_deg_;
    const double d_right = goal.right_yaw_deg - right_eye_yaw_deg_;
    const double d_pitch = goal.pitch_deg - eye_pitch_deg_;
    const double largest = std::max({std::abs(d_left), std::abs(d_right), std::abs(d_pitch)});
    const double limit =
        (profile.head_speed_deg_s + profile.shoulder_speed_deg_s + kPursuitDegS) * dt_s;
    if (largest > limit + kCatchUpSaccadeDeg) {
      startSaccade(goal);
    } else {
      const double fraction = largest > limit ? limit / largest : 1.0;
      left_eye_yaw_deg_ += d_left * fraction;
      right_eye_yaw_deg_ += d_right * fraction;
      eye_pitch_deg_ += d_pitch * fraction;
    }
  }
  const bool eyes_on_goal = !in_saccade_ &&
                            std::abs(goal.left_yaw_deg - left_eye_yaw_deg_) < kEyeOnTargetDeg &&
                            std::abs(goal.right_yaw_deg - right_eye_yaw_deg_) < kEyeOnTargetDeg &&
                            std::abs(goal.pitch_deg - eye_pitch_deg_) < kEyeOnTargetDeg;
  settled_ = eyes_on_goal && neck_at_goal_;
}

}  // namespace gazecast
