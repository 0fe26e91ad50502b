#pragma once
// World's state, shared by world.cpp (stepping, reading, hashing) and world_commands.cpp
// (checking and applying commands).

#include "actions/action.hpp"
#include "attention/attention_manager.hpp"
#include "social/conversation.hpp"
#include "world/world_view.hpp"

#include "gazecast/world.hpp"

#include <algorithm>
#include <cstddef>
#include <map>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

namespace gazecast {

struct WorldImpl {
  WorldDef def;
  std::int64_t next_tick = 0;
  WorldView view;
  bool spatial_dirty = true;  // objects changed since the spatial indices were built
  std::vector<AttentionManager> characters;
  // Profiles lately given to characters, shared by those with an equal one (a preset, a
  // scene's crowd) instead of a copy each; at most kSharedProfiles, the oldest let go.
  static constexpr std::size_t kSharedProfiles = 16;
  std::vector<std::shared_ptr<const Profile>> shared_profiles;
  std::shared_ptr<const Profile> shareProfile(const Profile& profile) {
    for (const auto& shared : shared_profiles) {
      if (*shared == profile) return shared;
    }
    if (shared_profiles.size() == kSharedProfiles) shared_profiles.erase(shared_profiles.begin());
    shared_profiles.push_back(std::make_shared<const Profile>(profile));
    return shared_profiles.back();
  }
  std::unordered_map<std::string, std::size_t> character_index;
  // Events and awareness changes of commands applied between steps, stamped with next_tick.
  std::vector<Event> pending_events;
  std::vector<AwarenessChange> pending_awareness;
  StepResult result;
  // The slots of the last result's events, awareness and contact changes, for the next
  // step's (Emitter): their strings keep their buffers.
  SlotPool<Event> event_slots;
  SlotPool<AwarenessChange> awareness_slots;
  SlotPool<ContactChange> contact_slots;
  // R27 Characters perceive characters: numbers the characters' perception serials
  // (WorldView::kPersonBit | n).
  std::uint32_t next_person_serial = 0;
  // R27 Characters perceive characters: the stand-ins' ids, interests and tags must be rebuilt
  // (characters came or went).
  bool people_stale = true;
  // R29 Conversation gaze: in order of starting.
  std::vector<Conversation> conversations;
  // R33 Action templates: the defined actions by name, and the actions under way in order of
  // starting.
  std::map<std::string, ActionTemplate> action_templates;
  std::vector<ActionRun> actions;
  // R28 Mutual gaze: the pairs holding eye contact after the last tick (a < b), sorted.
  std::vector<std::pair<std::string, std::string>> contacts;
  // Scratch of updateMutualGaze: this tick's pairs (character indices), and the strings of
  // the last frames' looked_at_by lists.
  std::vector<std::pair<std::size_t, std::size_t>> contacts_now;
  SlotPool<std::string> looked_at_slots;
  // Threads lent by the driver (World::setTaskRunner), and the events and awareness
  // changes of each range of characters stepped on them, joined in character order.
  std::shared_ptr<TaskRunner> runner;
  struct RangeOutput {
    std::vector<Event> events;
    std::vector<AwarenessChange> awareness;
    SlotPool<Event> event_slots;  // this range's own: its thread alone takes from them
    SlotPool<AwarenessChange> awareness_slots;
  };
  std::vector<RangeOutput> range_outputs;
  // The characters are stepped in the order of where they stand (rows of grid cells), so
  // that neighbours, who perceive the same objects and each other, step one after another
  // and find them in cache. The order only changes speed: each character's events and
  // awareness changes are kept apart and joined in character order.
  std::vector<std::uint32_t> step_order;     // position -> character index
  std::vector<std::uint32_t> step_position;  // character index -> position
  std::int64_t step_order_tick = -1;         // when step_order was last sorted
  struct StepSpan {                          // one character's part of its range's output
    std::uint32_t range = 0;
    std::uint32_t events_begin = 0, events_end = 0;
    std::uint32_t awareness_begin = 0, awareness_end = 0;
  };
  std::vector<StepSpan> step_spans;  // by position
  std::vector<std::tuple<std::int64_t, std::int64_t, std::uint32_t>>
      step_keys;  // row, column, index
  void refreshStepOrder(std::int64_t tick);

  double tickSeconds() const { return 1.0 / def.tick_hz; }
  double timeOf(std::int64_t tick) const { return static_cast<double>(tick) / def.tick_hz; }

  Emitter betweenSteps() {
    return {&pending_events, &pending_awareness, next_tick, timeOf(next_tick), nullptr, nullptr};
  }
  AttentionManager* find(const std::string& id) {
    const auto it = character_index.find(id);
    return it == character_index.end() ? nullptr : &characters[it->second];
  }
  const AttentionManager* find(const std::string& id) const {
    const auto it = character_index.find(id);
    return it == character_index.end() ? nullptr : &characters[it->second];
  }
  void rebuildIdIndex() {
    view.index_.clear();
    for (std::size_t i = 0; i < view.objects_.size(); ++i)
      view.index_.emplace(view.objects_[i].id, i);
  }
  // The spatial indices see the objects as they stand; rebuilt (O(n)) when they changed.
  void refreshSpatial() {
    if (!spatial_dirty) return;
    view.perceived_index_->rebuild(view.objects_, false);
    view.index_occluders_->rebuild(view.objects_, true);
    refreshPoints(view.objects_, view.serials_, view.object_points_);
    view.max_object_speed_ = 0.0;
    for (const auto& o : view.objects_) {
      view.max_object_speed_ = std::max(view.max_object_speed_, glm::length(o.velocity_m_s));
    }
    spatial_dirty = false;
  }

  /// Something moved other than by dead reckoning (WorldView::layoutEpoch).
  void layoutChanged() { ++view.layout_epoch_; }

  static void refreshPoints(const std::vector<ObjectState>& perceived,
                            const std::vector<std::uint32_t>& serials,
                            std::vector<WorldView::PerceivedPoint>& points) {
    points.resize(perceived.size());
    for (std::size_t i = 0; i < perceived.size(); ++i)
      points[i] = {perceived[i].position_m, horizontalRadius(perceived[i].shape),
                   glm::length(perceived[i].velocity_m_s), serials[i], !perceived[i].tags.empty()};
  }

  Conversation* findConversation(const std::string& id) {
    const auto it = std::find_if(conversations.begin(), conversations.end(),
                                 [&](const Conversation& c) { return c.id() == id; });
    return it == conversations.end() ? nullptr : &*it;
  }
  /// R29 Conversation gaze: its members' conversational requests end (CONVERSATION_ENDED) and it
  /// goes.
  void endConversation(const std::string& id, const Emitter& emit);
  /// R29 Conversation gaze: a character left the world: its conversation goes on without it, or
  /// ends when fewer than two members remain.
  void leaveConversations(const std::string& character, const Emitter& emit);

  ActionRun* findAction(const std::string& character, const std::string& name) {
    const auto it = std::find_if(actions.begin(), actions.end(), [&](const ActionRun& a) {
      return a.character() == character && a.name() == name;
    });
    return it == actions.end() ? nullptr : &*it;
  }
  /// R33 Action templates: ACTION_STARTED now; its periods start from the next stepActions.
  void startAction(const std::string& character, const ActionTemplate& action,
                   const std::string& requester, std::vector<Target> bound, const Emitter& emit);
  /// R33 Action templates: each action's due periods start, and those that end go (before the
  /// characters step, so this tick processes their requests).
  void stepActions(const Emitter& emit);
  /// R34 Reactive actions: the actions the characters' react controllers asked for this tick start,
  /// and their first periods with them.
  void startReactions(const Emitter& emit);
  /// R33 Action templates: the character's actions are cancelled with the reason (it left the
  /// world).
  void cancelActionsOf(const std::string& character, Reason reason, const Emitter& emit);

  /// R27 Characters perceive characters: the characters as the others perceive them this tick, when
  /// any of them does.
  void refreshPeople();
  /// Every character's tick, on the runner's threads when it has more than one; events in
  /// character order either way.
  void stepCharacters(StepResult& r, const Emitter& emit);

  /// R28 Mutual gaze: looking_at, eye_contact and looked_at_by on this tick's frames, and the
  /// contact changes against the last tick's pairs (world.cpp).
  void updateMutualGaze(StepResult& r);

  // Changes that cannot fail, once a command has been checked whole.
  void upsertObject(const ObjectState& object);
  /// Monitors on it go (R5 OBJECT_REMOVED), awareness lists drop it (R19 Awareness list).
  bool removeObject(const std::string& id);
};

// The checks World::apply makes of a snapshot's parts, also made of a restored world.
Status checkObjectState(const ObjectState& object);
Status checkInterestAndTags(double interest,
                            const std::vector<std::pair<std::string, double>>& tags,
                            const std::string& where);
Status checkBodyPose(const BodyPose& body, const std::string& character);
/// R36 Tracked characters: a tracking that can be set (eyes only with the head).
Status checkTracking(const Tracking& tracking, const std::string& character);
/// R36: a pose's numbers (finite, in range, unit quaternion and directions within
/// kUnitTolerance), not whom it is for.
Status checkTrackedPose(const TrackedPose& pose);

Status checkId(std::string_view what, const std::string& id, bool may_be_empty = false);
Status checkTarget(const Target& target, const std::string& where);
Status checkRequest(const Request& request);
Status checkControllers(const std::vector<ControllerSpec>& list, const std::string& character);

}  // namespace gazecast
