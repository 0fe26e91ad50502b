// R19 Awareness list: what a character knows is there, and R27 Characters perceive
// characters: how it stands in the others' perception.

#include "attention/attention_manager.hpp"

#include <algorithm>

namespace gazecast {

std::vector<std::string> AttentionManager::awareness(const WorldView& view) const {
  std::vector<std::string> ids;
  ids.reserve(awareness_.size());
  for (const auto& entry : awareness_) ids.push_back(*view.idOf(entry.serial));
  return ids;
}

std::uint32_t* AttentionManager::markAware(const ObjectState& object, const WorldView& view,
                                           const Emitter& emit) {
  const std::uint32_t serial = view.serialOf(object);
  const auto [entry, joined] =
      aware_index_.tryEmplace(serial, static_cast<std::uint32_t>(awareness_.size()) << 1);
  if (joined) {
    awareness_.push_back({serial, emit.t});
    emit.aware(id_, object.id, true);
  } else {
    awareness_[*entry >> 1].last_seen_t = emit.t;
  }
  return entry;
}

void AttentionManager::markAwareOf(const Target& target, const WorldView& view, TargetHint& hint,
                                   const Emitter& emit) {
  const ObjectState* perceived = nullptr;
  if (target.kind == TargetKind::kObject) {
    perceived = view.find(target.object_id, hint);
  } else if (target.kind == TargetKind::kCharacter && profile_->perceive_characters != 0.0) {
    perceived = view.findPerson(target.character_id, hint);
  }
  if (perceived != nullptr) markAware(*perceived, view, emit);
}

void AttentionManager::forget(std::uint32_t serial, const std::string& id, const Emitter& emit) {
  reacted_.erase(serial);
  const std::uint32_t* entry = aware_index_.find(serial);
  if (entry == nullptr) return;
  // R19 Awareness list: what leaves the world leaves the list (which keeps its joining order);
  // those after it move up one.
  const std::size_t index = *entry >> 1;
  aware_index_.erase(serial);
  awareness_.erase(awareness_.begin() + static_cast<std::ptrdiff_t>(index));
  for (std::size_t i = index; i < awareness_.size(); ++i)
    *aware_index_.find(awareness_[i].serial) -= 2;
  emit.aware(id_, id, false);
}

void AttentionManager::aimAt(const ObjectState& perceived, const WorldView& view, Target& target) {
  resetKeepingBuffers(target);  // as Target::character and Target::object make them
  target.point = Vec3(0.0);
  if (view.isPerson(perceived)) {
    target.kind = TargetKind::kCharacter;
    target.character_id = perceived.id;
  } else {
    target.kind = TargetKind::kObject;
    target.object_id = perceived.id;
  }
}

ObjectState AttentionManager::perceivedAs() const {
  ObjectState o;
  o.id = id_;
  o.interest = interest_;
  o.tags = tags_;
  updatePerceived(o);
  return o;
}

void AttentionManager::updatePerceived(ObjectState& o) const {
  // R27 Characters perceive characters: a box from the feet to a little above the eyes, as wide as
  // the body.
  constexpr double kCrownAboveEyesM = 0.12;
  const double half_height = (body_.eye_height_m + kCrownAboveEyesM) / 2.0;
  const double radius = std::max(profile_->body_radius_m, 0.05);
  o.position_m = body_.position_m + Vec3(0.0, half_height, 0.0);
  o.velocity_m_s = body_.velocity_m_s;
  o.shape = Box{Vec3(radius, half_height, radius)};
}

}  // namespace gazecast
