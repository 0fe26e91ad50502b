#pragma once
// FramePlayer (R35): a character's frames, which arrive at the tick rate with network jitter,
// played back at the display's rate. It renders a small delay behind the newest arrival,
// interpolating between the two ticks around the render time, extrapolating briefly when
// ticks stop and rejoining smoothly when they resume. The algorithm, shared step for step
// with the Python and JavaScript players, is docs/frame_player.md.
//
//   gazecast::client::FramePlayer player;
//   // on each WatchResponse:  for (auto& f : tick.frames()) player.push(f, tick.t_s(), now());
//   // on each display frame:  if (auto f = player.sample("ann", now())) applyToAvatar(*f);
//
// Not thread-safe: push and sample from one thread (or guard it).

#include "gazecast/v1/types.pb.h"

#include <array>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>

namespace gazecast::client {

class FramePlayer {
 public:
  struct Options {
    /// How far behind the newest arrival to render [s, > 0]; unset: two tick intervals as
    /// measured from the frames (0.1 s until two ticks were seen).
    std::optional<double> delay_s;
    /// How long to go on at the last velocity when ticks stop, before holding [s, >= 0].
    double max_extrapolation_s = 0.1;
  };

  FramePlayer() = default;
  /// Throws std::invalid_argument for a delay that is not positive and finite, or a
  /// negative or non-finite extrapolation limit.
  explicit FramePlayer(Options options);

  /// A character's frame at its tick's time `t_s` (the server's clock: WorldTick.t_s) that
  /// arrived at local time `arrival_s` (any monotonic clock, in seconds). Returns false, and
  /// ignores it, when either time is not finite.
  bool push(const v1::CharacterFrame& frame, double t_s, double arrival_s);

  /// The frame to show for `character_id` at local time `now_s`, or nullopt before its first
  /// frame. Times given out of order render the latest time again (never back).
  std::optional<v1::CharacterFrame> sample(const std::string& character_id, double now_s);
  /// The same into `out`, reusing its storage (no allocation once `out` has held a frame of
  /// the character): the call for a render loop over many characters. False, and `out`
  /// untouched, before the character's first frame.
  bool sampleInto(const std::string& character_id, double now_s, v1::CharacterFrame& out);

  /// The same without a copy: the player's own frame, valid until the next call on the
  /// player; nullptr before the character's first frame. The fastest of the three (a
  /// render loop that reads the angles off it copies nothing).
  const v1::CharacterFrame* sampleView(const std::string& character_id, double now_s);

  /// Forgets a character (it left the world).
  void forget(const std::string& character_id) { tracks_.erase(character_id); }

  /// The server-clock time the last sample rendered (NaN before the first).
  double renderTimeS() const { return render_s_; }
  /// The delay in use [s].
  double delayS() const;

  /// Continuous fields, interpolated (docs/frame_player.md); the rest come from a tick.
  enum Field {
    kLeftEyeYaw,
    kLeftEyePitch,
    kRightEyeYaw,
    kRightEyePitch,
    kHeadYaw,
    kHeadPitch,
    kHeadRoll,  // R36: tracked heads only (0, and not written, for the others)
    kShoulderYaw,
    kLeftLid,
    kRightLid,
    kGazeX,
    kGazeY,
    kGazeZ,
    kFixationX,
    kFixationY,
    kFixationZ,
    kFieldCount
  };
  using Values = std::array<double, kFieldCount>;

 private:
  struct Tick {
    double t_s = 0.0;
    Values values{};  // its continuous fields as pushed
    // Its discrete fields go out with a sample; the continuous ones hold the last sample's
    // output when it was the tick rendered (sampleView hands out this frame).
    v1::CharacterFrame frame;
  };
  struct Track {
    std::deque<Tick> ticks;     // sorted by t_s
    Values output{};            // the last sample's continuous fields
    double output_now_s = 0.0;  // and its local time
    bool has_output = false;
    bool extrapolating = false;  // the last sample was past the newest tick
    Values rejoin_error{};       // R35's rejoin: what is blended away after a gap
    double rejoin_start_s = 0.0;
    bool rejoining = false;
  };

  void observeArrival(double t_s, double arrival_s);
  void dropOld(Track& track) const;
  void advanceClock(double now_s);
  // The truth at the render time and the tick whose discrete fields go with it.
  Tick& truthAt(Track& track, Values& truth, bool& extrapolating) const;
  bool droppable(const Track& track) const;

  Options options_;
  std::unordered_map<std::string, Track> tracks_;
  // The clock (one server, one clock): docs/frame_player.md, "The clock".
  double offset_estimate_s_ = 0.0, offset_used_s_ = 0.0;
  int outliers_in_a_row_ = 0;
  std::deque<double> ticks_seen_;  // the newest distinct t_s, sorted (empty: no offset yet)
  double tick_interval_s_ = 0.0;   // 0: not yet measured
  double render_s_ = std::numeric_limits<double>::quiet_NaN();
  double last_now_s_ = 0.0;
};

}  // namespace gazecast::client
