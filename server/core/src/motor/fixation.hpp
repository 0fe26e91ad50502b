#pragma once
// FixationalMovements: R21 (docs/model.md). While a look fixates, the eyes make small
// saccades: microsaccades (0.1-1 deg) at about microsaccade_rate_hz and, on targets larger
// than a point (objects, R8's directions), refixations within refixation_range_deg of the
// target. They are an offset drawn on top of the motor's eyes with their own random stream:
// the focus, the look's length, the events, the lock and every decision (which reads the
// motor's eyes) are the same with them or without.

#include "common/rng.hpp"
#include "gazecast/profile.hpp"

#include <string_view>

namespace gazecast {

class StateReader;
class StateWriter;

class FixationalMovements {
 public:
  FixationalMovements(std::uint64_t world_seed, std::string_view character_id);

  static bool live(const Profile& p) {
    return p.microsaccade_rate_hz > 0.0 || p.refixation_range_deg > 0.0;
  }
  /// A new look's saccade of `duration_s` starts: the offset returns to the target with it.
  void onLookStart(double duration_s);
  /// Advances by dt_s to t_s. While `fixating`, the small saccades come; `spread_deg` is how
  /// far refixations may land from the target (0 for a point: microsaccades only). The
  /// offset turns by at most `allowance_deg` this tick (what R25's speed limit leaves after
  /// the motor's own eye movement); what it cannot make now it makes up in later ticks.
  void advance(double t_s, double dt_s, bool fixating, double spread_deg, double allowance_deg,
               const Profile& p);
  double yawDeg() const { return yaw_deg_; }
  double pitchDeg() const { return pitch_deg_; }

  void save(StateWriter& out) const;
  void load(StateReader& in);
  bool restoredWellFormed() const;

 private:
  void scheduleNext(double from_t_s, double spread_deg, const Profile& p);
  void moveTo(double yaw_deg, double pitch_deg, double duration_s);
  template <typename Archive>
  void transfer(Archive& a);
  friend struct StreamedState;  // state_io.cpp: saves and loads the stream and the fields

  Rng rng_;
  double yaw_deg_ = 0.0, pitch_deg_ = 0.0;  // the offset from the motor's eyes
  bool moving_ = false;                     // a small saccade from `from` to `to` under way
  double from_yaw_deg_ = 0.0, from_pitch_deg_ = 0.0, to_yaw_deg_ = 0.0, to_pitch_deg_ = 0.0;
  double elapsed_s_ = 0.0, duration_s_ = 0.0;
  bool scheduled_ = false;  // the next one is due at next_t_
  double next_t_ = 0.0;
};

}  // namespace gazecast
