#include "frame_selector.hpp"

#include "convert.hpp"

#include <algorithm>
#include <cmath>

namespace gazecast::service {
namespace {

constexpr double kMaxDistanceM = 1e6;

grpc::Status invalid(const std::string& what) { return {grpc::StatusCode::INVALID_ARGUMENT, what}; }

bool finiteIn(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

double groundDistanceSquared(const Vec3& a, const Vec3& b) {
  const double dx = a.x - b.x, dz = a.z - b.z;
  return dx * dx + dz * dz;
}

}  // namespace

std::variant<AreaOfInterest, grpc::Status> areaOf(const pb::AreaOfInterest& in,
                                                  const std::string& where) {
  AreaOfInterest area;
  switch (in.center_case()) {
    case pb::AreaOfInterest::kPointM: {
      const pb::Vec3& p = in.point_m();
      for (const double v : {p.x(), p.y(), p.z()}) {
        if (!finiteIn(v, -kMaxDistanceM, kMaxDistanceM)) {
          return invalid(where + ".point_m must be finite, within 1e6 m of the origin");
        }
      }
      area.point = convert::toCore(p);
      break;
    }
    case pb::AreaOfInterest::kCharacterId:
      if (in.character_id().empty()) return invalid(where + ".character_id is empty");
      area.character = in.character_id();
      break;
    case pb::AreaOfInterest::CENTER_NOT_SET:
      return invalid(where + " needs a centre: point_m or character_id");
  }
  if (!finiteIn(in.radius_m(), 0.0, kMaxDistanceM) || in.radius_m() == 0.0) {
    return invalid(where + ".radius_m must be in (0, 1e6]");
  }
  if (!finiteIn(in.full_rate_radius_m(), 0.0, kMaxDistanceM)) {
    return invalid(where + ".full_rate_radius_m must be in [0, 1e6]");
  }
  area.radius_m = in.radius_m();
  area.max_characters = in.max_characters();
  area.full_rate_radius_m = in.full_rate_radius_m();
  return area;
}

grpc::Status checkCentre(const AreaOfInterest& area, const World& world,
                         const std::string& world_id) {
  if (area.character.empty() || world.findBody(area.character) != nullptr) return grpc::Status::OK;
  return {grpc::StatusCode::NOT_FOUND, "area.character_id: character '" + area.character +
                                           "' is not in world '" + world_id + "'"};
}

grpc::Status checkBudget(double bytes_per_s, const std::string& where) {
  if (bytes_per_s == 0.0 || finiteIn(bytes_per_s, 100.0, 1e9)) return grpc::Status::OK;
  return invalid(where + " must be 0 (no budget) or in [100, 1e9] bytes a second");
}

std::optional<Vec3> FrameSelector::centre(const TickData& tick) {
  if (area_->point) return area_->point;
  const auto& frames = tick.frames->frames();
  const auto is_centre = [&](std::uint32_t i) {
    return i < static_cast<std::uint32_t>(frames.size()) &&
           frames[static_cast<int>(i)].character_id() == area_->character;
  };
  if (!centre_index_ || !is_centre(*centre_index_)) {
    centre_index_.reset();
    for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(frames.size()); ++i) {
      if (is_centre(i)) centre_index_ = i;
    }
  }
  // A centre character removed from the world: the area stays where it last stood.
  if (centre_index_) last_centre_ = tick.positions[*centre_index_];
  return last_centre_;
}

void FrameSelector::candidates(const TickData& tick, const std::vector<std::uint32_t>* watched) {
  scratch_.clear();
  const auto& keys = tick.quantised->character_keys;
  const std::uint32_t count = watched ? static_cast<std::uint32_t>(watched->size())
                                      : static_cast<std::uint32_t>(keys.size());
  const auto indexAt = [&](std::uint32_t k) { return watched ? (*watched)[k] : k; };
  if (!area_) {
    for (std::uint32_t k = 0; k < count; ++k) scratch_.push_back({indexAt(k), 0.0, -1});
  } else if (const std::optional<Vec3> c = centre(tick)) {
    // Squared distances while choosing (the order is the same); roots for those kept.
    if (!watched && tick.ground && tick.ground->usable()) {
      // Every character watched: the tick's grid finds those near the centre.
      hits_.clear();
      tick.ground->gather(*c, area_->radius_m, area_->max_characters, hits_);
      for (const auto& [d2, i] : hits_) scratch_.push_back({i, d2, -1});
    } else {
      const double r2 = area_->radius_m * area_->radius_m;
      for (std::uint32_t k = 0; k < count; ++k) {
        const std::uint32_t i = indexAt(k);
        const double d2 = groundDistanceSquared(tick.positions[i], *c);
        if (d2 <= r2) scratch_.push_back({i, d2, -1});
      }
    }
  }
  const std::size_t limit =
      area_ && area_->max_characters > 0 ? area_->max_characters : scratch_.size();
  if (scratch_.size() > limit) {
    // The nearest `limit` by distance alone, and whoever ties with the farthest of them:
    // only those need their last time sent, to break the ties below.
    const auto nearer = [](const Candidate& a, const Candidate& b) {
      return a.distance_m < b.distance_m;
    };
    std::nth_element(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(limit - 1),
                     scratch_.end(), nearer);
    const double farthest = scratch_[limit - 1].distance_m;
    scratch_.erase(
        std::partition(scratch_.begin() + static_cast<std::ptrdiff_t>(limit), scratch_.end(),
                       [&](const Candidate& c) { return c.distance_m <= farthest; }),
        scratch_.end());
  }
  for (Candidate& c : scratch_) {
    const auto it = last_sent_.find(keys[c.index]);
    if (it != last_sent_.end()) c.last_sent = it->second;
  }
  // Nearest first; at the same distance the longest unsent (never sent first), then
  // character order.
  const auto before = [](const Candidate& a, const Candidate& b) {
    if (a.distance_m != b.distance_m) return a.distance_m < b.distance_m;
    if (a.last_sent != b.last_sent) return a.last_sent < b.last_sent;
    return a.index < b.index;
  };
  std::sort(scratch_.begin(), scratch_.end(), before);
  scratch_.resize(std::min(scratch_.size(), limit));
  if (area_) {
    for (Candidate& c : scratch_) c.distance_m = std::sqrt(c.distance_m);
  }
}

bool FrameSelector::due(const Candidate& c, std::int64_t tick) const {
  if (c.last_sent < 0) return true;
  double interval = static_cast<double>(ticks_per_message_);
  if (area_ && area_->full_rate_radius_m > 0.0 && c.distance_m > area_->full_rate_radius_m) {
    interval *= c.distance_m / area_->full_rate_radius_m;  // rate ~ 1 / distance beyond it
  }
  return static_cast<double>(tick - c.last_sent) >= interval - 1e-9;
}

bool FrameSelector::choose(const TickData& tick, const std::vector<std::uint32_t>* watched,
                           const std::function<std::size_t(std::uint32_t)>& cost,
                           std::size_t fixed_bytes, bool has_entries, Choice& out) {
  out.send.clear();
  out.kept.clear();
  if (!tick.quantised) return has_entries;  // no frames this tick (a closing world)
  candidates(tick, watched);

  double room = std::numeric_limits<double>::infinity();
  if (budget_ > 0.0) {
    // One message's time earns at most one message's share: no second of messages can
    // exceed the budget.
    const double share = budget_ * static_cast<double>(ticks_per_message_) / tick_hz_;
    allowance_ = refilled_at_s_ < 0.0
                     ? share
                     : std::min(share, allowance_ + budget_ * (tick.t_s - refilled_at_s_));
    refilled_at_s_ = tick.t_s;
    if (static_cast<double>(fixed_bytes) > allowance_) {
      // Events and awareness changes are never held back: they go alone, and frames wait
      // until the budget is repaid.
      if (!has_entries) return false;
      for (const Candidate& c : scratch_) out.kept.push_back(c.index);
      std::sort(out.kept.begin(), out.kept.end());
      return true;
    }
    room = allowance_ - static_cast<double>(fixed_bytes);
  }
  // In priority order, each due frame that still fits: one too large for what is left
  // waits, and smaller ones behind it use the rest.
  for (const Candidate& c : scratch_) {
    if (room > 0.0 && due(c, tick.tick)) {
      const double bytes = budget_ > 0.0 ? static_cast<double>(cost(c.index)) : 0.0;
      if (bytes <= room) {
        room -= bytes;
        out.send.push_back(c.index);
        continue;
      }
    }
    out.kept.push_back(c.index);
  }
  if (out.send.empty() && !has_entries) return false;
  std::sort(out.send.begin(), out.send.end());
  std::sort(out.kept.begin(), out.kept.end());
  return true;
}

void FrameSelector::sent(const TickData& tick, const Choice& choice, std::size_t bytes) {
  if (budget_ > 0.0) allowance_ -= static_cast<double>(bytes);
  if (!tick.quantised) return;
  for (const std::uint32_t i : choice.send)
    last_sent_[tick.quantised->character_keys[i]] = tick.tick;
  // Characters that left the area are forgotten: back in it, they are due at once.
  if (last_sent_.size() > 2 * (choice.send.size() + choice.kept.size()) + 64) {
    absl::flat_hash_map<std::uint32_t, std::int64_t> in_area;
    for (const auto* list : {&choice.send, &choice.kept}) {
      for (const std::uint32_t i : *list) {
        const std::uint32_t key = tick.quantised->character_keys[i];
        if (const auto it = last_sent_.find(key); it != last_sent_.end()) in_area.emplace(*it);
      }
    }
    last_sent_ = std::move(in_area);
  }
}

}  // namespace gazecast::service
