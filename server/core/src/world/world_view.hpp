#pragma once
// What a character's attention manager may see of its world during a tick: the objects,
// occlusion tests and the clock of the tick being computed. Owned by World.

#include "common/recycle.hpp"
#include "gazecast/types.hpp"
#include "gazecast/world_def.hpp"
#include "perception/spatial_index.hpp"

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace gazecast {

class AttentionManager;

/// Where a look's or a monitor's target was last found in the world's arrays, so that a
/// lookup repeated every tick skips hashing the target's id. Checked against the serial
/// before use (unique for an object's or a character's life), so a stale hint only misses.
struct TargetHint {
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  std::uint32_t index = kNone;
  std::uint32_t serial = 0;
};

class WorldView {
 public:
  /// R26 Characters as targets: another character's body as it stands this tick, or null
  /// (world.cpp).
  const BodyPose* findCharacterBody(const std::string& id) const;
  /// R27 Characters perceive characters, R30: another character's tags, or null.
  const std::vector<std::pair<std::string, double>>* findCharacterTags(const std::string& id) const;
  const ObjectState* find(const std::string& id) const {
    const auto it = index_.find(id);
    return it == index_.end() ? nullptr : &objects_[it->second];
  }
  /// Where the object named `id` stands, trying `hint` first (as find does): during a
  /// tick from its perceived point, which R5's checks of every monitor read, not the
  /// whole object.
  const Vec3* findPosition(const std::string& id, TargetHint& hint) const {
    if (find(id, hint) == nullptr) return nullptr;  // leaves hint on the object
    return poses_live_ ? &object_points_[hint.index].position_m : &objects_[hint.index].position_m;
  }
  /// During a tick, where the object `hint` names stands, when the hint is current (else
  /// null: look it up by id). R5's checks of every monitor read this, one cache line each.
  const Vec3* livePositionAt(const TargetHint& hint) const {
    if (!poses_live_ || hint.index >= object_points_.size()) return nullptr;
    const PerceivedPoint& point = object_points_[hint.index];
    return point.serial == hint.serial ? &point.position_m : nullptr;
  }
  /// The same, trying `hint` first and leaving it where the object was found.
  const ObjectState* find(const std::string& id, TargetHint& hint) const {
    if (hint.index < objects_.size() && serials_[hint.index] == hint.serial)
      return &objects_[hint.index];
    const auto it = index_.find(id);
    if (it == index_.end()) return nullptr;
    hint = {static_cast<std::uint32_t>(it->second), serials_[it->second]};
    return &objects_[it->second];
  }
  /// R26 Characters as targets: what a look at another character needs of its body, and its serial.
  struct Pose {
    std::uint32_t serial = 0;
    double eye_height_m = 0.0;
    Vec3 position_m{0.0};
    double heading_deg = 0.0;
  };
  /// R26 Characters as targets: the same for another character's pose (world.cpp).
  std::optional<Pose> findCharacterPose(const std::string& id, TargetHint& hint) const;
  /// During a tick, the pose of the character `hint` names, when the hint is current.
  const Pose* livePoseAt(const TargetHint& hint) const {
    if (!poses_live_ || hint.index >= poses_.size()) return nullptr;
    return poses_[hint.index].serial == hint.serial ? &poses_[hint.index] : nullptr;
  }
  /// R27 Characters perceive characters: the same for a character's stand-in, during a tick.
  const ObjectState* findPerson(const std::string& id, TargetHint& hint) const;
  /// The world's characters, in their order: how many, and each one's id and pose (R39's
  /// fixations find which of them a person looks at).
  std::size_t characterCount() const;
  const std::string& characterId(std::size_t index) const;
  Pose characterPose(std::size_t index) const {
    return poses_live_ ? poses_[index] : poseAt(index);
  }
  std::span<const ObjectState> objects() const { return objects_; }

  /// R27 Characters perceive characters: during a tick, the characters as the others perceive them,
  /// each an object-like stand-in (a box from the feet to above the eyes, the character's interest
  /// and tags). Perception indices with kPersonBit set name these; so do their serials.
  static constexpr std::uint32_t kPersonBit = gazecast::kPersonBit;
  bool isPerson(const ObjectState& o) const {
    return people_live_ && &o >= people_.data() && &o < people_.data() + people_.size();
  }
  /// An object of the world or a perceived character (object and character ids share one
  /// namespace), by id.
  const ObjectState* findPerceived(const std::string& id) const {
    if (const ObjectState* object = find(id)) return object;
    return findPerson(id);
  }
  const ObjectState* findPerson(const std::string& id) const;
  /// R19 Awareness list: by serial, for lists that keep serials rather than ids (world.cpp).
  /// Serials grow with each object (and each character) added, and both keep the order they were
  /// added in, so a binary search finds them. The id of the object or character of `serial`, or
  /// null when it is no longer here.
  const std::string* idOf(std::uint32_t serial) const;
  /// During a tick, the object or the character's stand-in of `serial`, or null.
  const ObjectState* findPerceived(std::uint32_t serial) const;
  /// What a perception index (from query) names.
  const ObjectState& perceived(std::uint32_t index) const {
    return (index & kPersonBit) != 0 ? people_[index & ~kPersonBit] : objects_[index];
  }
  /// During a tick, where a perceived object or character stands, how far its shape reaches
  /// horizontally and its serial, apart from its full state: the perception loop rejects
  /// most candidates on these alone, reading one cache line instead of three.
  struct PerceivedPoint {
    Vec3 position_m;
    double horizontal_radius_m = 0.0;  // horizontalRadius(shape)
    double speed_m_s = 0.0;            // glm::length(velocity_m_s)
    std::uint32_t serial = 0;
    bool has_tags = false;  // what tag controllers need to look further
  };
  const PerceivedPoint& point(std::uint32_t index) const {
    return (index & kPersonBit) != 0 ? people_points_[index & ~kPersonBit] : object_points_[index];
  }

  /// A number that names an object (or a character, R27) for as long as it is in the world
  /// (ids are strings; per-character bookkeeping keys on this, which is cheaper to hash).
  std::uint32_t serialOf(const ObjectState& object) const {
    if (isPerson(object))
      return people_serials_[static_cast<std::size_t>(&object - people_.data())];
    return serials_[static_cast<std::size_t>(&object - objects_.data())];
  }
  /// Appends the indices of matching objects and, with `people` during a tick, of the
  /// characters' stand-ins (R27 Characters perceive characters, marked with kPersonBit), in no
  /// set order and maybe repeated, through the world's one index of what is perceived.
  template <typename Query>
  void query(const Query& q, bool people, std::vector<std::uint32_t>& out) const {
    perceived_index_->query(
        q, people && people_live_ ? Layers::kObjectsAndPeople : Layers::kObjects, out);
  }
  bool hasPeople() const { return people_live_; }
  /// The highest speed of a perceived character this tick.
  double maxPersonSpeed() const { return max_person_speed_; }
  /// Changes whenever a command adds, removes or sets an object, a character, a body, a
  /// profile or controllers. Between two ticks of one epoch, everything has moved by dead
  /// reckoning alone, at the speeds below.
  std::uint64_t layoutEpoch() const { return layout_epoch_; }
  /// The highest object speed in the world, so threat queries know how far to reach.
  double maxObjectSpeed() const { return max_object_speed_; }
  /// R9 Request rejection, R16: true when the segment from `from` to `to` meets an occluder other
  /// than `target` (the object looked at, or null). Occluders that contain `from` are ignored, so a
  /// character standing inside a trigger volume still sees out of it.
  bool occluded(const Vec3& from, const Vec3& to, const ObjectState* target) const;

  std::int64_t tick = 0;
  double t = 0.0;
  double dt = 1.0 / 60.0;

 private:
  friend class World;
  friend struct WorldImpl;
  template <typename A>
  friend void transferWorld(A& a, WorldImpl& w);
  std::vector<ObjectState> objects_;
  std::vector<std::uint32_t> serials_;  // parallel to objects_
  std::uint32_t next_serial_ = 0;
  std::unordered_map<std::string, std::size_t> index_;
  // What is perceived (objects, and the stand-ins during a tick), and the occluders apart,
  // for the ray tests.
  std::unique_ptr<SpatialIndex> perceived_index_, index_occluders_;
  std::vector<PerceivedPoint> object_points_, people_points_;  // refreshed with the indices
  double max_object_speed_ = 0.0;
  std::uint64_t layout_epoch_ = 0;
  // R27 Characters perceive characters: refreshed at the start of every tick from the characters,
  // in their order; live during the tick only.
  bool people_live_ = false;
  std::vector<ObjectState> people_;
  std::vector<std::uint32_t> people_serials_;
  double max_person_speed_ = 0.0;
  Pose poseAt(std::size_t index) const;
  // The index of the character named `id`, or TargetHint::kNone (world.cpp).
  std::size_t characterIndex(const std::string& id, TargetHint& hint) const;
  // The index of the object, or of the character (a person serial), of `serial`, or
  // TargetHint::kNone.
  std::size_t objectIndexOf(std::uint32_t serial) const;
  std::size_t characterIndexOf(std::uint32_t person_serial) const;
  // During a tick, the characters' poses side by side in their order: the monitors and
  // looks on characters read them every tick, and the characters themselves are large and
  // far apart in memory. Between ticks a pose is read from the character.
  // Also says the objects' points are current: they are refreshed at the tick's start and
  // the objects move only after it ends, once poses_live_ is false again.
  bool poses_live_ = false;
  std::vector<Pose> poses_;
  // The world's characters and their index (WorldImpl's, which outlives this view).
  const std::vector<AttentionManager>* characters_ = nullptr;
  const std::unordered_map<std::string, std::size_t>* character_index_ = nullptr;
};

/// R26 Characters as targets: what a look at the character reads of its body, between ticks
/// (world_view.cpp).
WorldView::Pose poseOf(const AttentionManager& character);

/// Collects a tick's events and awareness changes, stamped with the tick and time. With
/// slot pools (during a step), each is written into a slot of an earlier tick's, whose
/// strings keep their buffers: a steady tick's events need no allocation.
struct Emitter {
  std::vector<Event>* events = nullptr;
  std::vector<AwarenessChange>* awareness = nullptr;
  std::int64_t tick = 0;
  double t = 0.0;
  SlotPool<Event>* event_slots = nullptr;
  SlotPool<AwarenessChange>* awareness_slots = nullptr;

  void event(const std::string& character, const std::string& request, const std::string& requester,
             EventKind kind, Reason reason = Reason::kNone, const std::string& holder = {}) const {
    Event& e = event_slots != nullptr ? event_slots->append(*events) : events->emplace_back();
    e.tick = tick;
    e.t = t;
    e.character = character;
    e.request = request;
    e.requester = requester;
    e.kind = kind;
    e.reason = reason;
    e.holder = holder;
    e.duplicate = reason == Reason::kDuplicateId;
    e.action.clear();
    e.period.clear();
  }
  void aware(const std::string& character, const std::string& object, bool is_aware) const {
    AwarenessChange& a = awareness_slots != nullptr ? awareness_slots->append(*awareness)
                                                    : awareness->emplace_back();
    a.tick = tick;
    a.t = t;
    a.character = character;
    a.object = object;
    a.aware = is_aware;
  }
};

}  // namespace gazecast
