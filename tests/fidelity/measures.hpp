#pragma once
// Fidelity measures: how gazecast's eyes compare with people's (docs/model.md R20-R25).
// Shared by the tests (which check each against its acceptance band) and by the fidelity
// report (gazecast-fidelity, scripts/fidelity.sh), which prints them beside their human
// references. Every measure runs the core as it is, from fixed seeds.

#include "gazecast/profile.hpp"
#include "gazecast/types.hpp"

#include "scene.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gazecast::fidelity {

// --- The motor alone: a still character at the origin facing +Z. -------------------------

/// A shift to a level target at `yaw_deg`, from rest at the centre, once everything settled.
struct EyeHeadSplit {
  double head_share;    ///< the head's final yaw in the body over the target's yaw
  double eyes_off_deg;  ///< the eyes' final (cyclopean) yaw in the head
};
EyeHeadSplit eyeHeadSplit(double yaw_deg, const Profile& p);

/// A large level shift at 1 ms ticks, from rest at the centre.
struct LargeShift {
  double eyes_at_limit_s = 0.0;  ///< time an eye spent at 38 deg or more
  double on_target_s = -1.0;     ///< when the gaze came within 1 deg to stay (-1: never)
  double arrived_s = -1.0;       ///< when the motor first settled (ARRIVED; -1: never)
  double arrived_error_deg = 0.0;
  double head_peak_deg_s = 0.0;  ///< the head's peak speed in the body
  bool opposite = false;         ///< eyes and head apart in direction by more than 5 deg each
  double fastest_eye_deg_s = 0.0;
};
LargeShift largeShift(double yaw_deg, const Profile& p);

/// A target circling the still character at `speed_deg_s`, 5 m away, over 160 deg.
struct Pursuit {
  double fastest_smooth_deg_s = 0.0;  ///< gaze speed in ticks without a saccade, once on target
  int catch_up_saccades = 0;
  double fastest_eye_deg_s = 0.0;
};
Pursuit pursue(double speed_deg_s, double dt_s, const Profile& p);

/// Eye-only saccades (the head kept still) of the given amplitudes at 0.5 ms ticks: the
/// least-squares line through their durations, the main sequence.
struct MainSequence {
  double intercept_ms, slope_ms_per_deg;
};
MainSequence mainSequence(const Profile& p);

// --- Frames of whole runs. -----------------------------------------------------------------

/// The longest stretch (s) in which every joint stays within `tolerance_deg` of where it
/// was at the stretch's start: the frozen stare. One character's frames, dt apart.
double longestStillS(const std::vector<Frame>& frames, double dt_s, double tolerance_deg = 0.1);
/// Fixations between any two saccades (s): runs of frames in which neither eye turns faster
/// than `saccade_deg_s` (an eye tracker's velocity threshold), between two faster ones.
std::vector<double> fixationsS(const std::vector<Frame>& frames, double dt_s,
                               double saccade_deg_s = 30.0);
/// The fastest either eye turned between two consecutive frames (deg/s).
double fastestEyeDegS(const std::vector<Frame>& frames, double dt_s);

/// One run of a scene: its first character's frames, a fingerprint of every look and event
/// (to compare runs), and how many frames showed an undirected look at an object less than
/// 0.3 m ahead of the eyes along the walking direction (R24 Passed objects).
struct Walk {
  std::vector<Frame> frames;
  std::string looks;
  int behind = 0;
};
Walk walk(const Scene& scene, std::uint64_t seed, std::optional<double> tick_hz = {});

// --- Blinks (R20 Blinks and lids) of a character standing among objects of interest.
// ----------------------

/// Its frames over `seconds` at 60 Hz: 8 spheres 4 m around it, looking about with
/// `p_look_around` (0: gazing ahead at rest).
std::vector<Frame> idleRun(std::uint64_t seed, double seconds, const char* preset = "default",
                           double p_look_around = 0.5);
struct Blink {
  double start_s, duration_s;
};
/// The blinks the lid closures show (the closure above what the eyes' pitch alone gives).
std::vector<Blink> blinksOf(const std::vector<Frame>& frames, const Profile& p, double dt_s);
/// Gaze shifts over gaze_evoked_blink_deg in an idle run, and those with a blink starting
/// within 50 ms (and one frame, as a blink is seen from the frame after it starts).
struct EvokedBlinks {
  int large_shifts = 0, with_blink = 0;
};
EvokedBlinks evokedBlinks(const std::vector<Frame>& frames, const Profile& p, double dt_s);

// --- The report. -----------------------------------------------------------------------------

struct Row {
  std::string measure;
  double value;
  double low, high;  ///< the acceptance band, inclusive
  std::string unit;
  std::string human;   ///< the human reference
  std::string source;  ///< where it comes from
  bool ok() const { return value >= low && value <= high; }
};
/// Every measure, computed from the shipped scenes (seeds 1..seeds) and the motor probes.
std::vector<Row> report(int seeds = 20);

}  // namespace gazecast::fidelity
