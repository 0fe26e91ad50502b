// R12-R14: eyes, head and shoulders, as the paper has them (the `paper` preset: the head
// points at the target, joints at fixed speeds). The lifelike motor (R22, R23, R25) is
// tested in lifelike_motor_test.cpp.

#include "motor/gaze_motor.hpp"
#include "gazecast/profile.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace gazecast {
namespace {

constexpr double kDt = 1.0 / 60.0;

Profile paperProfile() { return presetProfile("paper").value(); }

// A target at the given yaw/pitch (degrees, body frame) and distance from the eyes of a
// character at the origin facing +Z.
Vec3 targetAt(double yaw_deg, double pitch_deg, double distance_m = 5.0) {
  const BodyPose body;
  return GazeMotor::eyeCentre(body) + geom::directionOf(yaw_deg, pitch_deg) * distance_m;
}

// Runs the motor until it settles (at most max_ticks), returning the ticks it took.
int settle(GazeMotor& motor, const Vec3& target, const Profile& profile, double dt = kDt,
           int max_ticks = 600) {
  const BodyPose body;
  for (int i = 1; i <= max_ticks; ++i) {
    motor.advance(body, target, profile, dt);
    if (motor.settled()) return i;
  }
  return -1;
}

double gazeYawDeg(const GazeMotor& m) {
  return geom::yawPitchOf(m.gazeDirection(BodyPose{})).yaw_deg;
}

// R12 Eyes, head and shoulders: inside the centre window the eyes alone move; the head stays
// centred.
TEST(GazeMotorTest, SmallShiftMovesEyesOnly) {
  GazeMotor motor;
  const Profile p = paperProfile();
  const Vec3 target = targetAt(10, -5);
  motor.beginLook(BodyPose{}, target, false, p);
  ASSERT_GT(settle(motor, target, p), 0);
  EXPECT_DOUBLE_EQ(motor.headYawDeg(), 0.0);
  EXPECT_DOUBLE_EQ(motor.headPitchDeg(), 0.0);
  EXPECT_NEAR(gazeYawDeg(motor), 10.0, 0.3);
}

// R12 Eyes, head and shoulders: outside both windows the head turns to the target; shoulders beyond
// the threshold take half the head's yaw to the target; the head returns to centre afterwards.
TEST(GazeMotorTest, HeadAndShouldersTurnAndReturn) {
  GazeMotor motor;
  const Profile p = paperProfile();
  Vec3 target = targetAt(30, 0);
  motor.beginLook(BodyPose{}, target, false, p);
  ASSERT_GT(settle(motor, target, p), 0);
  EXPECT_NEAR(motor.headYawDeg(), 30.0, 0.5);
  EXPECT_DOUBLE_EQ(motor.shoulderYawDeg(), 0.0);  // under the 60 degree threshold

  // Within the window around the current head (30 +- 15): the head stays.
  target = targetAt(40, 0);
  motor.beginLook(BodyPose{}, target, false, p);
  ASSERT_GT(settle(motor, target, p), 0);
  EXPECT_NEAR(motor.headYawDeg(), 30.0, 0.5);

  target = targetAt(100, 0);
  motor.beginLook(BodyPose{}, target, false, p);
  ASSERT_GT(settle(motor, target, p, kDt, 1200), 0);
  for (int i = 0; i < 120; ++i) motor.advance(BodyPose{}, target, p, kDt);  // shoulders finish
  EXPECT_NEAR(motor.shoulderYawDeg(), 50.0, 0.5);
  EXPECT_NEAR(motor.shoulderYawDeg() + motor.headYawDeg(), 100.0, 0.6);

  target = targetAt(5, 0);  // inside the centre window: head and shoulders go home
  motor.beginLook(BodyPose{}, target, false, p);
  for (int i = 0; i < 240; ++i) motor.advance(BodyPose{}, target, p, kDt);
  EXPECT_NEAR(motor.headYawDeg() + motor.shoulderYawDeg(), 0.0, 0.5);
  EXPECT_NEAR(gazeYawDeg(motor), 5.0, 0.3);
}

// R12 Eyes, head and shoulders: the eyes converge on a near target, each from its own position,
// within limits; they never diverge or cross, and stay within the ocular motor range.
TEST(GazeMotorTest, VergenceAndOcularMotorLimits) {
  const Profile p = paperProfile();
  GazeMotor motor;
  const Vec3 near = targetAt(0, 0, 0.4);
  motor.beginLook(BodyPose{}, near, false, p);
  settle(motor, near, p);
  const double vergence = motor.rightEye().yaw_deg - motor.leftEye().yaw_deg;
  EXPECT_NEAR(vergence, 2 * geom::toDeg(std::atan(0.032 / 0.4)), 0.3);
  EXPECT_LT(motor.leftEye().yaw_deg, 0.0);  // the left eye turns right, inward
  EXPECT_GT(motor.rightEye().yaw_deg, 0.0);

  const Vec3 very_near = targetAt(0, 0, 0.05);  // would need ~65 degrees of convergence
  motor.beginLook(BodyPose{}, very_near, false, p);
  settle(motor, very_near, p);
  EXPECT_LE(motor.rightEye().yaw_deg - motor.leftEye().yaw_deg, p.max_vergence_deg + 1e-9);

  // keep_head_still far to the side: eyes stop at the range and the head does not move.
  const Vec3 side = targetAt(70, 0);
  motor.beginLook(BodyPose{}, side, true, p);
  settle(motor, side, p);
  EXPECT_DOUBLE_EQ(motor.headYawDeg(), 0.0);
  EXPECT_LE(motor.leftEye().yaw_deg, p.eye_range_yaw_deg + 1e-9);
  EXPECT_NEAR(motor.rightEye().yaw_deg, p.eye_range_yaw_deg, 1e-6);
}

// R13 Motion dynamics: saccade duration follows the main sequence, 21 ms + 2.2 ms per degree.
TEST(GazeMotorTest, SaccadeDurationFollowsMainSequence) {
  const Profile p = paperProfile();
  const double dt = 0.0005;                     // fine ticks to time the saccade
  for (const double amplitude : {5.0, 10.0}) {  // inside the centre window: eyes only
    GazeMotor motor;
    const Vec3 target = targetAt(amplitude, 0, 50);
    motor.beginLook(BodyPose{}, target, false, p);
    const int ticks = settle(motor, target, p, dt, 100000);
    const double expected = 0.021 + 0.0022 * amplitude;
    EXPECT_NEAR(ticks * dt, expected, 0.0015) << amplitude;
  }
}

// R13 Motion dynamics: peak eye speed stays under about 700 deg/s, head and shoulders never exceed
// their speeds, so no angle jumps between frames except within a saccade.
TEST(GazeMotorTest, SpeedsAreBounded) {
  const Profile p = paperProfile();
  GazeMotor motor;
  const double dt = 0.001;
  const Vec3 target = targetAt(-120, 20);
  motor.beginLook(BodyPose{}, target, false, p);
  double prev_eye = motor.leftEye().yaw_deg, prev_head = motor.headYawDeg(),
         prev_pitch = motor.headPitchDeg(), prev_shoulder = motor.shoulderYawDeg();
  for (int i = 0; i < 3000; ++i) {
    motor.advance(BodyPose{}, target, p, dt);
    EXPECT_LE(std::abs(motor.leftEye().yaw_deg - prev_eye), 720.0 * dt + 1e-9);
    EXPECT_LE(std::abs(motor.headYawDeg() - prev_head), p.head_speed_deg_s * dt + 1e-9);
    EXPECT_LE(std::abs(motor.headPitchDeg() - prev_pitch), p.head_speed_deg_s * dt + 1e-9);
    EXPECT_LE(std::abs(motor.shoulderYawDeg() - prev_shoulder), p.shoulder_speed_deg_s * dt + 1e-9);
    prev_eye = motor.leftEye().yaw_deg;
    prev_head = motor.headYawDeg();
    prev_pitch = motor.headPitchDeg();
    prev_shoulder = motor.shoulderYawDeg();
  }
  EXPECT_TRUE(motor.settled());
  EXPECT_LE(std::abs(motor.headYawDeg()), p.head_range_yaw_deg + 1e-9);  // neck limit
}

TEST(SmoothAxisTest, ReachesGoalWithoutOvershootAndWithBoundedSpeed) {
  SmoothAxis axis;
  double prev = 0.0;
  for (int i = 0; i < 200; ++i) {
    axis.moveToward(45.0, 60.0, kDt);
    EXPECT_LE(axis.angle_deg - prev, 60.0 * kDt + 1e-12);
    EXPECT_LE(axis.angle_deg, 45.0);
    prev = axis.angle_deg;
  }
  EXPECT_DOUBLE_EQ(axis.angle_deg, 45.0);
}

}  // namespace
}  // namespace gazecast
