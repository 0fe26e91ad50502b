#pragma once
// Which frames a Watch message carries when the watcher asked for an area of interest or a
// byte budget (WatchRequest.area, max_bytes_per_s): the characters in the area, nearest
// first, those the rate falloff makes due, filled into the budget by priority (distance,
// then the longest since last sent). No gRPC here: the stream asks, then encodes.

#include "gazecast/v1/service.pb.h"
#include "gazecast/world.hpp"
#include "tick_wire.hpp"

#include <absl/container/flat_hash_map.h>
#include <grpcpp/support/status.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace gazecast::service {

/// WatchRequest.area, checked.
struct AreaOfInterest {
  std::optional<Vec3> point;  ///< the centre, when not a character
  std::string character;      ///< the centre's character, when not a point
  double radius_m = 0.0;
  std::uint32_t max_characters = 0;  ///< 0: no limit
  double full_rate_radius_m = 0.0;   ///< 0: no falloff
};

/// The area, or INVALID_ARGUMENT naming `where` and what is wrong with it. Whether the
/// centre's character exists is the caller's to check (on the world's strand).
std::variant<AreaOfInterest, grpc::Status> areaOf(const pb::AreaOfInterest& in,
                                                  const std::string& where);
/// OK, or NOT_FOUND when the area's centre is a character `world` does not have. On the
/// world's strand.
grpc::Status checkCentre(const AreaOfInterest& area, const World& world,
                         const std::string& world_id);
/// OK, or INVALID_ARGUMENT naming `where`: 0, or [100, 1e9] bytes a second.
grpc::Status checkBudget(double bytes_per_s, const std::string& where);

class FrameSelector {
 public:
  /// `ticks_per_message`: the watcher's rate, in ticks; `tick_hz`: the world's.
  FrameSelector(std::int64_t ticks_per_message, double tick_hz)
      : ticks_per_message_(ticks_per_message), tick_hz_(tick_hz) {}

  void setArea(std::optional<AreaOfInterest> area) {
    area_ = std::move(area);
    centre_index_.reset();  // a new centre is looked for afresh
    last_centre_.reset();
  }
  void setBudget(double bytes_per_s) { budget_ = bytes_per_s; }
  /// Whether it chooses at all: without an area or a budget every watched frame goes.
  bool selective() const { return area_.has_value() || budget_ > 0.0; }
  bool hasArea() const { return area_.has_value(); }

  struct Choice {
    std::vector<std::uint32_t> send;  ///< frame indices, in character order
    std::vector<std::uint32_t> kept;  ///< in the area but held back (rate, budget)
  };
  /// The frames of `tick` (its quantised keys needed) for the next message, from `watched`
  /// (frame indices, ascending; null: every frame). `cost(i)` is frame i's bytes in the
  /// message, `fixed_bytes` the rest of it (events, awareness, framing). False: the
  /// message would carry nothing (no frame due or within the budget, no entries); nothing
  /// changes then but the budget's refill.
  bool choose(const TickData& tick, const std::vector<std::uint32_t>* watched,
              const std::function<std::size_t(std::uint32_t)>& cost, std::size_t fixed_bytes,
              bool has_entries, Choice& out);
  /// The chosen message went, `bytes` long.
  void sent(const TickData& tick, const Choice& choice, std::size_t bytes);

 private:
  struct Candidate {
    std::uint32_t index;
    double distance_m;
    std::int64_t last_sent;  // tick; -1: never
  };
  /// The area's candidates of `watched` (all of them without an area), nearest first.
  void candidates(const TickData& tick, const std::vector<std::uint32_t>* watched);
  bool due(const Candidate& c, std::int64_t tick) const;
  std::optional<Vec3> centre(const TickData& tick);

  const std::int64_t ticks_per_message_;
  const double tick_hz_;
  std::optional<AreaOfInterest> area_;
  double budget_ = 0.0;
  double allowance_ = 0.0;     // bytes the next message may spend
  double refilled_at_s_ = -1;  // world time of the last refill; < 0: never (starts full)
  std::optional<std::uint32_t> centre_index_;  // the centre character's frame, last found
  std::optional<Vec3> last_centre_;            // kept while its character is gone
  absl::flat_hash_map<std::uint32_t, std::int64_t> last_sent_;  // by character key
  std::vector<Candidate> scratch_;
  std::vector<GroundGrid::Hit> hits_;  // scratch of candidates
};

}  // namespace gazecast::service
