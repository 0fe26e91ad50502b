#pragma once
/// Statistics of a run, accumulated from its StepResults: what each character looked at,
/// through which channel, for how long, and how its head and gaze were held.

#include "gazecast/types.hpp"

#include <array>
#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace gazecast {

/// The statistics of one character.
struct CharacterSummary {
  struct LookLengths {
    int count = 0;
    double mean_s = 0.0;  ///< mean time from a look's first frame to its last
  };

  std::string character;
  std::int64_t frames = 0;
  double seconds = 0.0;  ///< frames / tick_hz
  /// Distinct looks (look_seq) per focus: the object id, "location [x, y, z]", "local" or
  /// "none"; most looked-at first, ties by name.
  std::vector<std::pair<std::string, int>> looks_per_target;
  /// Seconds of frames per source channel, in Source order (immediate .. peripheral).
  std::array<double, 5> seconds_per_source{};
  LookLengths looks, glances, gazes;      ///< looks with a focus; a look cut by the end counts
  std::array<int, 13> events_per_kind{};  ///< in EventKind order
  double head_centred_fraction = 0.0;     ///< frames with |head yaw| < 5 deg
  double gaze_pitch_mean_deg = 0.0;       ///< world pitch of gaze_dir
  double gaze_pitch_sd_deg = 0.0;         ///< population standard deviation
};

/// Accumulates StepResults; characters keep the order they first appear in.
class Summary {
 public:
  explicit Summary(double tick_hz) : tick_hz_(tick_hz) {}

  void add(const StepResult& result);
  std::vector<CharacterSummary> characters() const;
  /// Readable, aligned text.
  void print(std::ostream& out) const;

 private:
  struct Look {
    std::string target;
    bool has_focus = false;
    LookClass look = LookClass::kGaze;
    std::int64_t first_tick = 0;
    std::int64_t last_tick = 0;
  };
  struct Accumulator {
    std::int64_t frames = 0;
    std::map<std::uint64_t, Look> looks;  // by look_seq
    std::array<std::int64_t, 5> frames_per_source{};
    std::array<int, 13> events_per_kind{};
    std::int64_t head_centred_frames = 0;
    // Welford's running mean and sum of squared deviations of the gaze pitch.
    double pitch_mean_deg = 0.0;
    double pitch_m2 = 0.0;
  };

  Accumulator& accumulator(const std::string& character);

  double tick_hz_;
  std::vector<std::pair<std::string, Accumulator>> characters_;
};

}  // namespace gazecast
