#pragma once
// GazeMotor: turns a fixation point into eye, head and shoulder angles over time.
// R12 (head windows, half shoulder turn, per-eye vergence, ocular motor and neck limits),
// R13 (saccade main sequence, speed-limited smooth head and shoulder motion), R14 (tracking);
// beyond the paper (docs/model.md): R22 the eye-head split by head_alignment, and with
// coordinated_shifts R23 (one movement, head speed growing with the shift, ARRIVED on
// target) and R25 (pursuit at most pursuit_max_deg_s, no eye faster than 700 deg/s). With
// the paper preset (head_alignment 1, coordinated_shifts 0) every angle is the paper's.

#include "common/geometry.hpp"
#include "gazecast/profile.hpp"
#include "gazecast/types.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace gazecast {

class StateReader;
class StateWriter;

/// R13's main sequence: a saccade of `amplitude_deg` lasts 21 ms + 2.2 ms per degree.
inline double mainSequenceS(double amplitude_deg) { return 0.021 + 0.0022 * amplitude_deg; }
/// How far through its amplitude a saccade is after `elapsed_s` of `duration_s` (0 to 1):
/// a half-cosine velocity profile, peak speed pi/2 * amplitude / duration, which the main
/// sequence keeps under about 700 deg/s.
inline double saccadeProgress(double elapsed_s, double duration_s) {
  return 0.5 * (1.0 - std::cos(std::numbers::pi * elapsed_s / duration_s));
}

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
  /// R25 Smooth pursuit: no frame shows an eye turning faster than 700 deg/s (the fastest human
  /// saccades); the motor keeps a hair under it, so speeds measured from printed angles never
  /// exceed it.
  static constexpr double kEyeSpeedLimitDegS = 700.0 * 0.995;

  /// R12 Eyes, head and shoulders: plans how head and shoulders take part in a new look and starts
  /// the saccade. R33 Action templates: the head and shoulders stop where they are for the rest of
  /// the look; the eyes carry on alone.
  void holdHead() { mode_ = HeadMode::kHold; }
  void beginLook(const BodyPose& body, const Vec3& target, bool keep_head_still,
                 const Profile& profile);
  /// R13 Motion dynamics, R14: advances every joint by dt toward the (possibly moving) target. The
  /// head's goal stays within `max_head_yaw_deg` of the body's heading (shoulders and neck
  /// together; R24 for undirected looks), the eyes taking the rest.
  void advance(const BodyPose& body, const Vec3& target, const Profile& profile, double dt_s,
               double max_head_yaw_deg = std::numeric_limits<double>::infinity());
  /// R36 Tracked characters: the head is where the client's tracker says (angles relative to the
  /// body's heading, the shoulders at 0). From now on the motor drives the eyes alone (R37): it
  /// never turns the head or the shoulders again.
  void setTrackedHead(double yaw_deg, double pitch_deg, double roll_deg);
  bool headTracked() const { return head_tracked_; }
  double headRollDeg() const { return head_roll_deg_; }
  /// R38 Eye-tracking handover: the model takes the eyes where they are shown (the samples').
  void placeEyes(const EyeAngles& left, const EyeAngles& right);
  /// Eyes and head are on target (or as near as their limits allow) and at rest.
  bool settled() const { return settled_; }
  /// A saccade is under way (R13 Motion dynamics); its duration, main sequence, when it started.
  bool inSaccade() const { return in_saccade_; }
  double saccadeDurationS() const { return saccade_duration_s_; }

  EyeAngles leftEye() const { return {left_eye_yaw_deg_, eye_pitch_deg_}; }
  EyeAngles rightEye() const { return {right_eye_yaw_deg_, eye_pitch_deg_}; }
  double headYawDeg() const { return neck_yaw_.angle_deg; }
  double headPitchDeg() const { return neck_pitch_.angle_deg; }
  double shoulderYawDeg() const { return shoulder_yaw_.angle_deg; }

  /// World position midway between the eyes.
  static Vec3 eyeCentre(const BodyPose& body) {
    return eyeCentre(body.position_m, body.eye_height_m);
  }
  static Vec3 eyeCentre(const Vec3& root, double eye_height_m) {
    return root + Vec3(0.0, eye_height_m, 0.0);
  }
  /// World direction of the cyclopean gaze (the mean of both eyes), the eyes turned further
  /// by the given offsets (R21's fixational movements are drawn on top of the motor's eyes).
  Vec3 gazeDirection(const BodyPose& body, double yaw_offset_deg = 0.0,
                     double pitch_offset_deg = 0.0) const;
  /// The head's frame in the world (the body's heading, the shoulders' and the neck's turn, a
  /// tracked head's roll),
  /// remembered for the angles it was made from: a tick asks for it up to four times with
  /// the joints unchanged (aiming the eyes, settling, perception, the frame).
  const geom::Frame3& headFrame(const BodyPose& body) const;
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
    bool limited = false;  // the ocular motor range (or the shift's limit) cut it short
  };
  struct EyeLimits {
    double yaw_deg, pitch_deg;
  };

  EyeGoal desiredEyes(const BodyPose& body, const Vec3& target, const Profile& profile,
                      EyeLimits limits) const;
  EyeLimits eyeLimits(const Profile& profile) const;
  void startSaccade(const EyeGoal& goal);
  /// The eyes `share` of the way from where the saccade started to `goal`.
  EyeGoal saccadeEyes(const EyeGoal& goal, double share) const;
  void updateHeadGoal(double target_yaw_deg, double target_pitch_deg, const Profile& profile);
  void advancePaperEyes(const EyeGoal& goal, const Profile& profile, double dt_s);
  void advanceCoordinatedEyes(const EyeGoal& goal, const geom::YawPitch& target,
                              const Profile& profile, double dt_s);
  double headSpeed(const Profile& p) const {
    return shift_head_speed_deg_s_ > 0.0 ? shift_head_speed_deg_s_ : p.head_speed_deg_s;
  }
  double shoulderSpeed(const Profile& p) const {
    return shift_shoulder_speed_deg_s_ > 0.0 ? shift_shoulder_speed_deg_s_ : p.shoulder_speed_deg_s;
  }
  template <typename Archive>
  void transfer(Archive& a);
  template <typename Self, typename Visit>
  static void visitNumbers(Self& motor, Visit visit);

  SmoothAxis shoulder_yaw_, neck_yaw_, neck_pitch_;
  bool head_tracked_ = false;   // R36: the joints above come from a tracker
  double head_roll_deg_ = 0.0;  // R36: a tracked head's roll (0 for the model's heads)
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

  // R22 Eye-head split: the part of a head-turning shift left to the eyes (0 with head_alignment
  // 1).
  double eye_share_yaw_deg_ = 0.0, eye_share_pitch_deg_ = 0.0;
  // R23 Coordinated large shifts: this look's head and shoulder peak speeds (0: the profile's).
  double shift_head_speed_deg_s_ = 0.0, shift_shoulder_speed_deg_s_ = 0.0;
  // R25 Smooth pursuit: the target's direction last tick (body frame) and how far pursuit lags
  // behind it.
  double last_target_yaw_deg_ = 0.0, last_target_pitch_deg_ = 0.0;
  double lag_yaw_deg_ = 0.0, lag_pitch_deg_ = 0.0;

  // headFrame's: not state, derived from the joints.
  mutable double head_frame_yaw_deg_ = std::numeric_limits<double>::quiet_NaN();
  mutable double head_frame_pitch_deg_ = std::numeric_limits<double>::quiet_NaN();
  mutable double head_frame_roll_deg_ = 0.0;
  mutable geom::Frame3 head_frame_{};
};

}  // namespace gazecast
