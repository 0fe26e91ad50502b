// The lifelike motor (docs/model.md): R22 the eye-head split, R23 large shifts as one
// movement with ARRIVED on target, R25 pursuit at most pursuit_max_deg_s and no eye faster
// than 700 deg/s. Default profile throughout; the paper's motor is gaze_motor_test.cpp's.

#include "gazecast/profile.hpp"
#include "measures.hpp"
#include "motor/gaze_motor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace gazecast {
namespace {

using fidelity::eyeHeadSplit;
using fidelity::largeShift;
using fidelity::LargeShift;
using fidelity::pursue;
using fidelity::Pursuit;

Vec3 targetAt(double yaw_deg, double pitch_deg, double distance_m = 5.0) {
  return GazeMotor::eyeCentre(BodyPose{}) + geom::directionOf(yaw_deg, pitch_deg) * distance_m;
}
// The largest angle either eye turned through between two states, in degrees.
double eyeStepDeg(const EyeAngles& l0, const EyeAngles& r0, const GazeMotor& m) {
  return std::max(
      std::hypot(m.leftEye().yaw_deg - l0.yaw_deg, m.leftEye().pitch_deg - l0.pitch_deg),
      std::hypot(m.rightEye().yaw_deg - r0.yaw_deg, m.rightEye().pitch_deg - r0.pitch_deg));
}

// R22 with the default head_alignment: no head up to 15 deg, a share rising smoothly
// beyond it (0.2-0.6 at 25 deg, 0.5-0.9 at 60 deg, at most 0.25 between probes 5 deg
// apart), the eyes ending 3-15 deg off centre for 30-90 deg shifts (Freedman & Sparks 1997).
TEST(LifelikeMotorTest, TheEyeHeadSplitIsHuman) {
  const Profile p;
  double previous_share = 0.0;
  for (double yaw = 10; yaw <= 90; yaw += 5) {
    const auto r = eyeHeadSplit(yaw, p);
    SCOPED_TRACE(testing::Message()
                 << yaw << " deg: head share " << r.head_share << ", eyes " << r.eyes_off_deg);
    if (yaw <= 15) {
      EXPECT_LE(std::abs(r.head_share * yaw), 1.0);
    }
    if (yaw == 25) {
      EXPECT_TRUE(r.head_share >= 0.2 && r.head_share <= 0.6);
    }
    if (yaw == 60) {
      EXPECT_TRUE(r.head_share >= 0.5 && r.head_share <= 0.9);
    }
    if (yaw >= 30) {
      EXPECT_TRUE(r.eyes_off_deg >= 3 && r.eyes_off_deg <= 15);
    }
    EXPECT_LE(std::abs(r.head_share - previous_share), 0.25);
    previous_share = r.head_share;
  }
}

// R22's ends: alignment 1 points the head at the target (R12 Eyes, head and shoulders); 0 turns it
// only as far as keeps the eyes eye_margin_deg inside their range.
TEST(LifelikeMotorTest, HeadAlignmentSpansMinimalToFullHeadTurns) {
  Profile p;
  p.head_alignment = 1;
  EXPECT_NEAR(eyeHeadSplit(60, p).head_share, 1.0, 0.01);
  p.head_alignment = 0;
  const double eye_limit = p.eye_range_yaw_deg - p.eye_margin_deg;
  EXPECT_NEAR(eyeHeadSplit(60, p).eyes_off_deg, eye_limit, 0.3);
  EXPECT_NEAR(eyeHeadSplit(25, p).head_share, 0.0, 0.01);  // within the eyes' reach: no head
}

// R23 Coordinated large shifts: eyes, head and shoulders shift as one movement: the eyes wait at
// their limit for at most 150 ms, the gaze is on target by 3 ms x amplitude + 100 ms (Guitton &
// Volle 1987), the head's peak speed grows with the shift, ARRIVED comes only under 1 deg of error.
TEST(LifelikeMotorTest, LargeShiftsAreOneMovementAndArriveOnTarget) {
  const Profile p;
  double previous_peak = 0.0;
  for (const double yaw : {60.0, 120.0, 160.0, -160.0}) {
    const LargeShift s = largeShift(yaw, p);
    SCOPED_TRACE(testing::Message() << yaw << " deg");
    EXPECT_LE(s.eyes_at_limit_s, 0.150);
    ASSERT_GT(s.on_target_s, 0.0);
    EXPECT_LE(s.on_target_s, 0.003 * std::abs(yaw) + 0.100);
    ASSERT_GT(s.arrived_s, 0.0);
    EXPECT_LT(s.arrived_error_deg, 1.0);
    EXPECT_FALSE(s.opposite);
    EXPECT_LE(s.fastest_eye_deg_s, 700.0 + 1e-6);
    if (yaw > 0) {
      EXPECT_GT(s.head_peak_deg_s, previous_peak);
      previous_peak = s.head_peak_deg_s;
    }
  }
}

// R13 stays: the main sequence, 21 ms + 2.2 ms per degree, for eye-only shifts.
TEST(LifelikeMotorTest, TheMainSequenceIsThePapers) {
  const Profile p;
  constexpr double kDt = 0.0005;
  for (const double amplitude : {5.0, 10.0}) {
    GazeMotor motor;
    const Vec3 target = targetAt(amplitude, 0, 50);
    motor.beginLook(BodyPose{}, target, false, p);
    int ticks = 0;
    while (!motor.settled() && ticks < 100000) {
      motor.advance(BodyPose{}, target, p, kDt);
      ++ticks;
    }
    EXPECT_NEAR(ticks * kDt, 0.021 + 0.0022 * amplitude, 0.0015) << amplitude;
  }
}

// R25 Smooth pursuit: smooth pursuit up to pursuit_max_deg_s (Meyer, Lasker & Robinson 1985); a
// faster target is followed at that speed and caught up with saccades.
TEST(LifelikeMotorTest, PursuitIsCappedAndCatchesUpWithSaccades) {
  const Profile p;
  constexpr double kDt = 1.0 / 250.0;
  const Pursuit slow = pursue(40.0, kDt, p);
  EXPECT_EQ(slow.catch_up_saccades, 0);
  EXPECT_LE(slow.fastest_smooth_deg_s, p.pursuit_max_deg_s + 1.0);
  const Pursuit fast = pursue(250.0, kDt, p);
  EXPECT_GT(fast.catch_up_saccades, 0);
  EXPECT_LE(fast.fastest_smooth_deg_s, p.pursuit_max_deg_s + 1.0);
  EXPECT_LE(fast.fastest_eye_deg_s, 700.0 + 1e-6);
}

// R25 Smooth pursuit: an object flying through the head never makes an eye jump: at most 700 deg/s
// in every frame at 60, 250 and 1000 Hz.
TEST(LifelikeMotorTest, AnObjectThroughTheHeadMakesNoPop) {
  const Profile p;
  for (const double hz : {60.0, 250.0, 1000.0}) {
    const double dt = 1.0 / hz;
    GazeMotor motor;
    const Vec3 eye = GazeMotor::eyeCentre(BodyPose{});
    // 12 m/s from 3 m ahead and a little to the left, through the eyes and on behind.
    const Vec3 start = eye + Vec3(0.05, 0.02, 3.0), velocity(0.0, 0.0, -12.0);
    motor.beginLook(BodyPose{}, start, false, p);
    double fastest = 0.0;
    for (int i = 1; i <= static_cast<int>(0.6 * hz); ++i) {
      const EyeAngles l0 = motor.leftEye(), r0 = motor.rightEye();
      motor.advance(BodyPose{}, start + velocity * (i * dt), p, dt);
      fastest = std::max(fastest, eyeStepDeg(l0, r0, motor) / dt);
    }
    EXPECT_LE(fastest, 700.0 + 1e-6) << hz << " Hz";
  }
}

}  // namespace
}  // namespace gazecast
