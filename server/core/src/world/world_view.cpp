// WorldView's lookups: objects, characters and their stand-ins (R27 Characters perceive characters)
// by id, serial and hint.

#include "world/world_view.hpp"

#include "attention/attention_manager.hpp"

#include <algorithm>

namespace gazecast {

bool WorldView::occluded(const Vec3& from, const Vec3& to, const ObjectState* target) const {
  return index_occluders_->segmentBlocked(from, to, target);
}

const ObjectState* WorldView::findPerson(const std::string& id) const {
  if (!people_live_) return nullptr;
  const auto it = character_index_->find(id);
  return it == character_index_->end() ? nullptr : &people_[it->second];
}

const std::vector<std::pair<std::string, double>>* WorldView::findCharacterTags(
    const std::string& id) const {
  const auto it = character_index_->find(id);
  return it == character_index_->end() ? nullptr : &(*characters_)[it->second].tags();
}

const BodyPose* WorldView::findCharacterBody(const std::string& id) const {
  const auto it = character_index_->find(id);
  return it == character_index_->end() ? nullptr : &(*characters_)[it->second].body();
}

std::size_t WorldView::objectIndexOf(std::uint32_t serial) const {
  const auto it = std::lower_bound(serials_.begin(), serials_.end(), serial);
  return it != serials_.end() && *it == serial ? static_cast<std::size_t>(it - serials_.begin())
                                               : TargetHint::kNone;
}

std::size_t WorldView::characterIndexOf(std::uint32_t person_serial) const {
  const std::vector<AttentionManager>& characters = *characters_;
  const auto it = std::lower_bound(
      characters.begin(), characters.end(), person_serial,
      [](const AttentionManager& c, std::uint32_t serial) { return c.personSerial() < serial; });
  return it != characters.end() && it->personSerial() == person_serial
             ? static_cast<std::size_t>(it - characters.begin())
             : TargetHint::kNone;
}

const std::string* WorldView::idOf(std::uint32_t serial) const {
  if ((serial & kPersonBit) != 0) {
    const std::size_t i = characterIndexOf(serial);
    return i == TargetHint::kNone ? nullptr : &(*characters_)[i].id();
  }
  const std::size_t i = objectIndexOf(serial);
  return i == TargetHint::kNone ? nullptr : &objects_[i].id;
}

const ObjectState* WorldView::findPerceived(std::uint32_t serial) const {
  if ((serial & kPersonBit) != 0) {
    if (!people_live_) return nullptr;
    const std::size_t i = characterIndexOf(serial);
    return i == TargetHint::kNone ? nullptr : &people_[i];
  }
  const std::size_t i = objectIndexOf(serial);
  return i == TargetHint::kNone ? nullptr : &objects_[i];
}

std::size_t WorldView::characterIndex(const std::string& id, TargetHint& hint) const {
  const std::vector<AttentionManager>& characters = *characters_;
  const auto serialAt = [&](std::size_t i) {
    return poses_live_ ? poses_[i].serial : characters[i].personSerial();
  };
  if (hint.index < characters.size() && serialAt(hint.index) == hint.serial) return hint.index;
  const auto it = character_index_->find(id);
  if (it == character_index_->end()) return TargetHint::kNone;
  hint = {static_cast<std::uint32_t>(it->second), serialAt(it->second)};
  return it->second;
}

WorldView::Pose poseOf(const AttentionManager& character) {
  const BodyPose& body = character.body();
  return {character.personSerial(), body.eye_height_m, body.position_m, body.heading_deg};
}

std::size_t WorldView::characterCount() const { return characters_->size(); }
const std::string& WorldView::characterId(std::size_t index) const {
  return (*characters_)[index].id();
}
WorldView::Pose WorldView::poseAt(std::size_t index) const {
  return gazecast::poseOf((*characters_)[index]);
}

std::optional<WorldView::Pose> WorldView::findCharacterPose(const std::string& id,
                                                            TargetHint& hint) const {
  const std::size_t index = characterIndex(id, hint);
  if (index == TargetHint::kNone) return std::nullopt;
  return poses_live_ ? poses_[index] : poseOf((*characters_)[index]);
}

const ObjectState* WorldView::findPerson(const std::string& id, TargetHint& hint) const {
  if (!people_live_) return nullptr;
  const std::size_t index = characterIndex(id, hint);
  return index == TargetHint::kNone ? nullptr : &people_[index];
}

}  // namespace gazecast
