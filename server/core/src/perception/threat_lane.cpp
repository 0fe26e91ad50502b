#include "perception/threat_lane.hpp"

#include <algorithm>

namespace gazecast {

void ThreatLane::fill(const WorldView& view, const Vec3& eye, double body_speed_m_s,
                      const Reach& reach) {
  // In kReuseTicks an object closes on the eyes by at most the fastest object's and the
  // body's speeds together (a character's by the fastest character's).
  const double ticks = static_cast<double>(kReuseTicks) * view.dt;
  const double object_margin = ticks * (view.maxObjectSpeed() + body_speed_m_s) + kRoundingM;
  double radius = reach.object_reach_m + object_margin;
  if (reach.people) {
    const double person_margin = ticks * (view.maxPersonSpeed() + body_speed_m_s) + kRoundingM;
    radius = std::max(radius, reach.person_reach_m + person_margin);
  }
  // One query of both layers, as wide as the wider: gather filters each by its own reach.
  wide_.clear();
  view.query(DiskQuery{eye, radius, -1}, reach.people, wide_);
  std::sort(wide_.begin(), wide_.end());
  wide_.erase(std::unique(wide_.begin(), wide_.end()), wide_.end());
  // Scratch that keeps twice the room this lane needs (four times once half full), so that
  // a lane which grows a little as things move needs no allocation in steady ticks.
  if (wide_.capacity() < 2 * wide_.size()) wide_.reserve(4 * wide_.size());
  filled_tick_ = view.tick;
  filled_epoch_ = view.layoutEpoch();
  filled_for_ = reach;
}

void ThreatLane::gather(const WorldView& view, const Vec3& eye, double body_speed_m_s,
                        const Reach& reach, std::vector<std::uint32_t>& out) {
  const bool reusable = filled_tick_ != kNever && filled_epoch_ == view.layoutEpoch() &&
                        filled_for_ == reach && view.tick >= filled_tick_ &&
                        view.tick - filled_tick_ < kReuseTicks;
  if (!reusable) {
    fill(view, eye, body_speed_m_s, reach);
  }
  out.reserve(out.size() + wide_.size());  // this tick's lane is part of the wider one
  // This tick's exact predicate, the one a fresh query of the index would test.
  const DiskQuery objects{eye, reach.object_reach_m, -1};
  const DiskQuery people{eye, reach.person_reach_m, -1};
  for (const std::uint32_t index : wide_) {
    const WorldView::PerceivedPoint& point = view.point(index);
    const DiskQuery& q = (index & WorldView::kPersonBit) != 0 ? people : objects;
    if (q.matches(point.position_m.x, point.position_m.z, point.horizontal_radius_m, -1))
      out.push_back(index);
  }
}

}  // namespace gazecast
