#include "measures.hpp"

#include "commands.hpp"
#include "common/geometry.hpp"
#include "motor/gaze_motor.hpp"
#include "runner.hpp"
#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace gazecast::fidelity {
namespace {

Vec3 targetAt(double yaw_deg, double pitch_deg, double distance_m = 5.0) {
  return GazeMotor::eyeCentre(BodyPose{}) + geom::directionOf(yaw_deg, pitch_deg) * distance_m;
}
double cyclopeanYawDeg(const GazeMotor& m) {
  return 0.5 * (m.leftEye().yaw_deg + m.rightEye().yaw_deg);
}
double headInBodyYawDeg(const GazeMotor& m) { return m.shoulderYawDeg() + m.headYawDeg(); }
double gazeErrorDeg(const GazeMotor& m, const Vec3& target) {
  return geom::angleBetweenDeg(m.gazeDirection(BodyPose{}),
                               target - GazeMotor::eyeCentre(BodyPose{}));
}
// The largest angle either eye turned through between two states (deg).
double eyeStepDeg(const EyeAngles& l0, const EyeAngles& r0, const EyeAngles& l1,
                  const EyeAngles& r1) {
  return std::max(std::hypot(l1.yaw_deg - l0.yaw_deg, l1.pitch_deg - l0.pitch_deg),
                  std::hypot(r1.yaw_deg - r0.yaw_deg, r1.pitch_deg - r0.pitch_deg));
}

}  // namespace

EyeHeadSplit eyeHeadSplit(double yaw_deg, const Profile& p) {
  GazeMotor motor;
  const Vec3 target = targetAt(yaw_deg, 0);
  motor.beginLook(BodyPose{}, target, false, p);
  for (int i = 0; i < 600; ++i) motor.advance(BodyPose{}, target, p, 1.0 / 60.0);
  return {headInBodyYawDeg(motor) / yaw_deg, cyclopeanYawDeg(motor)};
}

LargeShift largeShift(double yaw_deg, const Profile& p) {
  constexpr double kDt = 0.001;
  GazeMotor motor;
  const Vec3 target = targetAt(yaw_deg, 0);
  motor.beginLook(BodyPose{}, target, false, p);
  const double way = yaw_deg < 0 ? -1.0 : 1.0;
  LargeShift s;
  double head_before = 0.0;
  for (int i = 1; i <= 3000; ++i) {
    const EyeAngles l0 = motor.leftEye(), r0 = motor.rightEye();
    motor.advance(BodyPose{}, target, p, kDt);
    const double t = i * kDt;
    if (std::abs(motor.leftEye().yaw_deg) >= 38 || std::abs(motor.rightEye().yaw_deg) >= 38) {
      s.eyes_at_limit_s += kDt;
    }
    const double error = gazeErrorDeg(motor, target);
    if (error >= 1.0) {
      s.on_target_s = -1.0;
    } else if (s.on_target_s < 0) {
      s.on_target_s = t;
    }
    if (motor.settled() && s.arrived_s < 0) {
      s.arrived_s = t;
      s.arrived_error_deg = error;
    }
    const double head = headInBodyYawDeg(motor);
    s.head_peak_deg_s = std::max(s.head_peak_deg_s, std::abs(head - head_before) / kDt);
    head_before = head;
    const double eyes = cyclopeanYawDeg(motor) * way, head_way = head * way;
    s.opposite = s.opposite || (eyes < -5 && head_way > 5) || (eyes > 5 && head_way < -5);
    s.fastest_eye_deg_s =
        std::max(s.fastest_eye_deg_s, eyeStepDeg(l0, r0, motor.leftEye(), motor.rightEye()) / kDt);
  }
  return s;
}

Pursuit pursue(double speed_deg_s, double dt_s, const Profile& p) {
  constexpr double kStartYawDeg = -80.0;
  GazeMotor motor;
  Vec3 target = targetAt(kStartYawDeg, 0);
  motor.beginLook(BodyPose{}, target, false, p);
  Pursuit r;
  double gaze_before = geom::yawPitchOf(motor.gazeDirection(BodyPose{})).yaw_deg;
  bool was_in_saccade = true;
  bool on_target = false;  // the first shift, head and all, is over
  const int ticks = static_cast<int>(160.0 / speed_deg_s / dt_s);
  for (int i = 1; i <= ticks; ++i) {
    target = targetAt(kStartYawDeg + speed_deg_s * i * dt_s, 0);
    const EyeAngles l0 = motor.leftEye(), r0 = motor.rightEye();
    motor.advance(BodyPose{}, target, p, dt_s);
    const double gaze = geom::yawPitchOf(motor.gazeDirection(BodyPose{})).yaw_deg;
    if (motor.inSaccade() && !was_in_saccade && on_target) ++r.catch_up_saccades;
    if (!motor.inSaccade() && !was_in_saccade && on_target) {
      r.fastest_smooth_deg_s =
          std::max(r.fastest_smooth_deg_s, std::abs(gaze - gaze_before) / dt_s);
    }
    r.fastest_eye_deg_s =
        std::max(r.fastest_eye_deg_s, eyeStepDeg(l0, r0, motor.leftEye(), motor.rightEye()) / dt_s);
    was_in_saccade = motor.inSaccade();
    gaze_before = gaze;
    // Measured from the tick after the gaze first reached the target.
    on_target = on_target || gazeErrorDeg(motor, target) < 1.0;
  }
  return r;
}

MainSequence mainSequence(const Profile& p) {
  constexpr double kDt = 0.0005;
  std::vector<std::pair<double, double>> points;  // amplitude (deg), duration (ms)
  for (const double amplitude : {2.0, 5.0, 10.0, 20.0, 30.0}) {
    GazeMotor motor;
    const Vec3 target = targetAt(amplitude, 0, 50);
    motor.beginLook(BodyPose{}, target, true, p);  // eyes only
    int ticks = 0;
    while (motor.inSaccade() && ticks < 100000) {
      motor.advance(BodyPose{}, target, p, kDt);
      ++ticks;
    }
    points.emplace_back(amplitude, ticks * kDt * 1000.0);
  }
  double mx = 0, my = 0;
  for (const auto& [x, y] : points) {
    mx += x;
    my += y;
  }
  const auto n = static_cast<double>(points.size());
  mx /= n;
  my /= n;
  double sxy = 0, sxx = 0;
  for (const auto& [x, y] : points) {
    sxy += (x - mx) * (y - my);
    sxx += (x - mx) * (x - mx);
  }
  const double slope = sxy / sxx;
  return {my - slope * mx, slope};
}

double longestStillS(const std::vector<Frame>& frames, double dt_s, double tolerance_deg) {
  const auto joints = [](const Frame& f) {
    return std::array<double, 7>{f.left_eye.yaw_deg,    f.left_eye.pitch_deg, f.right_eye.yaw_deg,
                                 f.right_eye.pitch_deg, f.head_yaw_deg,       f.head_pitch_deg,
                                 f.shoulder_yaw_deg};
  };
  std::size_t longest = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto start = joints(frames[i]);
    std::size_t j = i + 1;
    for (; j < frames.size(); ++j) {
      const auto now = joints(frames[j]);
      bool within = true;
      for (std::size_t k = 0; k < now.size(); ++k)
        within = within && std::abs(now[k] - start[k]) <= tolerance_deg;
      if (!within) break;
    }
    longest = std::max(longest, j - 1 - i);
  }
  return static_cast<double>(longest) * dt_s;
}

std::vector<double> fixationsS(const std::vector<Frame>& frames, double dt_s,
                               double saccade_deg_s) {
  std::vector<double> fixations;
  bool seen_saccade = false;
  std::size_t still = 0;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const double speed = eyeStepDeg(frames[i - 1].left_eye, frames[i - 1].right_eye,
                                    frames[i].left_eye, frames[i].right_eye) /
                         dt_s;
    if (speed > saccade_deg_s) {
      if (seen_saccade && still > 0) fixations.push_back(static_cast<double>(still) * dt_s);
      seen_saccade = true;
      still = 0;
    } else {
      ++still;
    }
  }
  return fixations;
}

double fastestEyeDegS(const std::vector<Frame>& frames, double dt_s) {
  double fastest = 0.0;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    fastest = std::max(fastest, eyeStepDeg(frames[i - 1].left_eye, frames[i - 1].right_eye,
                                           frames[i].left_eye, frames[i].right_eye) /
                                    dt_s);
  }
  return fastest;
}

}  // namespace gazecast::fidelity
