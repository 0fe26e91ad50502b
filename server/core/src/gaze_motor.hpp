#pragma once
// GazeMotor: turns a fixation point into eye, head and shoulder angles over time.
// R12 (head windows, half shoulder turn, per-eye vergence, ocular motor and neck limits),
// R13 (saccade main sequence, speed-limited smooth head and shoulder motion), R14 (tracking).

#include "gazecast/profile.hpp"
#include "gazecast/types.hpp"
#include "geometry.hpp"

namespace gazecast {

class StateReader;
class StateWriter;

/// One rotational degree of freedom driven with bounded speed and bounded acceleration.
struct SmoothAxis {
  double angle_deg = 0.0;
  double velocity_deg_s = 0.0;
  /// Moves toward goal without exceeding max_speed (so one tick moves at most
  /// max_speed * dt), accelerating and braking smoothly.
  void moveToward(double goal_deg, double max_speed_deg_s, double dt_s);
};

class GazeMotor {
 public:
  /// R12: plans how head and shoulders take part in a new look and starts the saccade.
  void beginLook(const BodyPose& body, const Vec3& target, bool keep_head_still,
                 const Profile& profile);
  /// R13, R14: advances every joint by dt toward the (possibly moving) target.
  void advance(const BodyPose& body, const Vec3& target, const Profile& profile, double dt_s);
  /// Eyes and head are on target (or as near as their limits allow) and at rest.
  bool settled() const { return settled_; }

  EyeAngles leftEye() const { return {left_eye_yaw_deg_, eye_pitch_deg_}; }
  EyeAngles rightEye() const { return {right_eye_yaw_deg_, eye_pitch_deg_}; }
  double headYawDeg() const { return neck_yaw_.angle_deg; }
  double headPitchDeg() const { return neck_pitch_.angle_deg; }
  double shoulderYawDeg() const { return shoulder_yaw_.angle_deg; }

  /// World position midway between the eyes.
  static Vec3 eyeCentre(const BodyPose& body);
  /// World direction of the cyclopean gaze (the mean of both eyes).
  Vec3 gazeDirection(const BodyPose& body) const;
  /// Head forward direction in the world.
  Vec3 headDirection(const BodyPose& body) const;
  /// Target direction relative to the current head, degrees (for R9's keep-head-still test).
  geom::YawPitch targetRelativeToHead(const BodyPose& body, const Vec3& target) const;
  /// Target direction relative to the body's heading and the horizontal, degrees.
  static geom::YawPitch targetRelativeToBody(const BodyPose& body, const Vec3& target);

  // Every joint and the saccade in progress (state_io.cpp).
  void save(StateWriter& out) const;
  void load(StateReader& in);
  /// Every angle, speed and time finite, the saccade's times not negative.
  bool restoredWellFormed() const;

 private:
  enum class HeadMode { kHold, kCentre, kStay, kTrack };
  friend constexpr HeadMode enumLast(HeadMode) { return HeadMode::kTrack; }  // state_io.hpp
  struct EyeGoal {
    double left_yaw_deg, right_yaw_deg, pitch_deg;
  };

  EyeGoal desiredEyes(const BodyPose& body, const Vec3& target, const Profile& profile) const;
  void startSaccade(const EyeGoal& goal);
  void updateHeadGoal(double target_yaw_deg, double target_pitch_deg, const Profile& profile);
  template <typename Archive>
  void transfer(Archive& a);

  SmoothAxis shoulder_yaw_, neck_yaw_, neck_pitch_;
  double left_eye_yaw_deg_ = 0.0, right_eye_yaw_deg_ = 0.0, eye_pitch_deg_ = 0.0;

  HeadMode mode_ = HeadMode::kCentre;
  double head_goal_yaw_deg_ = 0.0;    // relative to the body's heading
  double head_goal_pitch_deg_ = 0.0;  // relative to the horizontal
  double shoulder_goal_deg_ = 0.0;
  bool neck_at_goal_ = false;

  bool in_saccade_ = false;
  double saccade_elapsed_s_ = 0.0, saccade_duration_s_ = 0.0;
  EyeGoal saccade_start_{0.0, 0.0, 0.0};
  bool settled_ = false;
};

}  // namespace gazecast
