#pragma once
// EyeLids: R20 blinks and lids (docs/model.md). Spontaneous blinks at
// blink_rate_per_min with irregular (log-normal) intervals, gaze-evoked blinks with large
// shifts, and lids that follow the eyes' pitch. Its own random stream, so R1-R19's
// decisions never depend on it; it never changes the focus.

#include "common/rng.hpp"
#include "gazecast/profile.hpp"

#include <string_view>

namespace gazecast {

class StateReader;
class StateWriter;

class EyeLids {
 public:
  EyeLids(std::uint64_t world_seed, std::string_view character_id);

  /// Whether the profile gives the character lids at all (the `paper` preset does not):
  /// frames carry lid closures only then.
  static bool live(const Profile& p) {
    return p.blink_rate_per_min > 0.0 || p.p_gaze_evoked_blink > 0.0 || p.lid_pitch_follow > 0.0;
  }
  /// A gaze shift of `amplitude_deg` starts at `t_s`: a blink with it, with probability
  /// p_gaze_evoked_blink, when it is larger than gaze_evoked_blink_deg.
  void onGazeShift(double amplitude_deg, double t_s, const Profile& p);
  /// Time has reached `t_s`: the spontaneous blink due by then starts.
  void advance(double t_s, const Profile& p);
  /// The lids' closure at `t_s` (0 open, 1 shut), the eyes pitched `eye_pitch_deg`.
  double closure(double t_s, double eye_pitch_deg, const Profile& p) const;
  /// In the closed part of a blink (closure by the blink alone at least one half).
  bool shut(double t_s, const Profile& p) const { return blinkClosure(t_s, p) >= 0.5; }

  void save(StateWriter& out) const;
  void load(StateReader& in);
  bool restoredWellFormed() const;

 private:
  double blinkClosure(double t_s, const Profile& p) const;
  void startBlink(double t_s, const Profile& p);
  void scheduleNext(double from_t_s, const Profile& p);
  template <typename Archive>
  void transfer(Archive& a);
  friend struct StreamedState;  // state_io.cpp: saves and loads the stream and the fields

  Rng rng_;
  bool blinking_ = false;
  double blink_start_t_ = 0.0;
  bool scheduled_ = false;  // a spontaneous blink is due at next_blink_t_
  double next_blink_t_ = 0.0;
};

}  // namespace gazecast
