#pragma once
// The threat lane of one character (R18 Time to contact, R19 Awareness list): every object,
// and with R27 every other character, that could grow imminent or meet its body within the
// collision horizon, around its eyes. The collision courses need it every tick, perceiving
// or not (R41 Perception rate).
//
// A tick reads it from a wider lane gathered up to kReuseTicks before, as long as nothing
// in the world has moved but by dead reckoning since (WorldView::layoutEpoch): nothing
// outside the wider lane can have come within reach meanwhile, so filtering it with this
// tick's exact predicate gives the list a fresh query would, in the same order.

#include "perception/spatial_index.hpp"
#include "world/world_view.hpp"

#include <cstdint>
#include <limits>
#include <vector>

namespace gazecast {

class ThreatLane {
 public:
  /// How far this tick's lane reaches: objects within `object_reach_m` of the eyes,
  /// characters within `person_reach_m` (when `people`), both beyond their own radius.
  struct Reach {
    double object_reach_m = 0.0;
    double person_reach_m = 0.0;
    bool people = false;
    bool operator==(const Reach&) const = default;
  };
  /// Appends this tick's lane to `out`, in ascending index order, no index twice.
  void gather(const WorldView& view, const Vec3& eye, double body_speed_m_s, const Reach& reach,
              std::vector<std::uint32_t>& out);
  /// The next gather queries afresh (the character's profile or controllers changed).
  void invalidate() { filled_tick_ = kNever; }

 private:
  static constexpr std::int64_t kReuseTicks = 8;
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min();
  // Covers the rounding of kReuseTicks dead-reckoning steps, which the margins do not.
  static constexpr double kRoundingM = 1e-6;
  void fill(const WorldView& view, const Vec3& eye, double body_speed_m_s, const Reach& reach);

  std::vector<std::uint32_t> wide_;  // ascending, no index twice
  std::int64_t filled_tick_ = kNever;
  std::uint64_t filled_epoch_ = 0;
  Reach filled_for_;
};

}  // namespace gazecast
