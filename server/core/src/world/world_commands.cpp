// World::apply: every command is checked whole (ids, numbers, ranges, references, limits)
// before anything changes, so a refused command leaves the world as it was.

#include "world/world_impl.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <type_traits>

namespace gazecast {
namespace {

std::string quoted(const std::string& id) { return "'" + id + "'"; }
std::string characterPlace(const std::string& id) { return "character " + quoted(id) + ": "; }

Status notFound(const std::string& character) {
  return Status::notFound(characterPlace(character) + "not found");
}

// `base` with `overrides` applied, checked as a whole (so a related pair such as
// random_pitch_min/max may move together).
Status withOverrides(Profile& base, const ParameterList& overrides,
                     const cmd::ProfileExtras& extras, const std::string& where) {
  const ProfileChange change{extras.traits, overrides, extras.look_rules};
  if (auto e = applyProfileChange(base, change)) return Status::invalid(where + *e);
  return {};
}

}  // namespace

// One handler per command; each checks everything first, then changes the world.
class CommandApplier {
 public:
  explicit CommandApplier(WorldImpl& w) : w_(w) {}

  CommandResult operator()(const cmd::AddCharacter& c) {
    const CharacterDef& def = c.def;
    if (Status s = checkId("character id", def.id); !s.ok()) return fail(s);
    const std::string where = characterPlace(def.id);
    if (w_.character_index.contains(def.id))
      return fail(Status::alreadyExists(where + "already exists"));
    // R26 Characters as targets: objects and characters share one namespace.
    if (w_.view.find(def.id) != nullptr)
      return fail(Status::alreadyExists(where + "an object of the world has this id"));
    if (w_.characters.size() >= w_.def.limits.max_characters) {
      return fail(Status::exhausted("the world holds its limit of " +
                                    std::to_string(w_.def.limits.max_characters) + " characters"));
    }
    if (Status s = checkBodyPose(def.body, def.id); !s.ok()) return fail(s);
    if (Status s = checkTracking(def.tracking, def.id); !s.ok()) return fail(s);
    if (Status s = checkInterestAndTags(def.interest, def.tags, where); !s.ok()) return fail(s);
    Profile profile = def.profile;
    if (Status s = withOverrides(profile, c.profile_overrides, c.profile_extras, where); !s.ok())
      return fail(s);
    if (auto e = validateProfile(profile)) return fail(Status::invalid(where + *e));
    const auto controllers = def.controllers.value_or(defaultControllers());
    if (Status s = checkControllers(controllers, def.id); !s.ok()) return fail(s);
    if (Status s = checkReactActions(controllers, def.id); !s.ok()) return fail(s);
    for (const auto& object_id : def.aware_of) {
      if (w_.view.find(object_id) == nullptr) {
        return fail(Status::invalid(where + "aware_of names unknown object " + quoted(object_id)));
      }
    }
    w_.characters.emplace_back(def.id, w_.shareProfile(profile), def.body, w_.def.seed);
    w_.characters.back().setControllers(controllers);
    w_.characters.back().setTracking(def.tracking);  // R36
    w_.characters.back().setPresence(def.interest, def.tags,
                                     WorldView::kPersonBit | w_.next_person_serial++);
    w_.character_index.emplace(def.id, w_.characters.size() - 1);
    w_.people_stale = true;
    w_.layoutChanged();
    const Emitter emit = w_.betweenSteps();
    for (const auto& object_id : def.aware_of) {
      w_.characters.back().markAware(*w_.view.find(object_id), w_.view, emit);
    }
    return done();
  }

  CommandResult operator()(const cmd::RemoveCharacter& c) {
    const auto it = w_.character_index.find(c.character);
    if (it == w_.character_index.end()) return fail(notFound(c.character));
    const std::size_t index = it->second;
    const std::uint32_t serial = w_.characters[index].personSerial();
    w_.characters[index].cancelAll(Reason::kCharacterRemoved, w_.betweenSteps());
    w_.cancelActionsOf(c.character, Reason::kCharacterRemoved, w_.betweenSteps());  // R33
    w_.characters.erase(w_.characters.begin() + static_cast<std::ptrdiff_t>(index));
    w_.character_index.clear();
    for (std::size_t i = 0; i < w_.characters.size(); ++i) {
      w_.character_index.emplace(w_.characters[i].id(), i);
    }
    for (auto& other : w_.characters) {
      other.onCharacterRemoved(c.character, serial, w_.betweenSteps());
    }
    w_.leaveConversations(c.character, w_.betweenSteps());  // R29 Conversation gaze
    w_.people_stale = true;
    w_.layoutChanged();
    return done();
  }

  CommandResult operator()(const cmd::SetProfile& c) {
    AttentionManager* character = w_.find(c.character);
    if (character == nullptr) return fail(notFound(c.character));
    const std::string where = characterPlace(c.character);
    Profile profile = c.base.value_or(character->profile());
    if (Status s = withOverrides(profile, c.overrides, c.extras, where); !s.ok()) return fail(s);
    if (auto e = validateProfile(profile)) return fail(Status::invalid(where + *e));
    character->setProfile(w_.shareProfile(profile));
    w_.layoutChanged();  // R27: whether anyone perceives characters may change
    return done(profile);
  }

  CommandResult operator()(const cmd::SetControllers& c) {
    AttentionManager* character = w_.find(c.character);
    if (character == nullptr) return fail(notFound(c.character));
    if (Status s = checkControllers(c.controllers, c.character); !s.ok()) return fail(s);
    if (Status s = checkReactActions(c.controllers, c.character); !s.ok()) return fail(s);
    character->setControllers(c.controllers);
    w_.layoutChanged();
    return done();
  }

  CommandResult operator()(const cmd::Snapshot& c) {
    if (c.full && !c.removed_ids.empty()) {
      return fail(
          Status::invalid("removed_object_ids: a FULL snapshot removes what it does not list"));
    }
    for (const auto& id : c.removed_ids) {
      if (Status s = checkId("removed object id", id); !s.ok()) return fail(s);
    }
    // "objects[2]: ", built only for a refusal (snapshots stream in at the tick rate).
    const auto place = [](const char* list, std::size_t i) {
      return std::string(list) + "[" + std::to_string(i) + "]: ";
    };
    std::set<std::string> listed;
    std::size_t new_objects = 0;
    for (std::size_t i = 0; i < c.objects.size(); ++i) {
      if (Status s = checkObjectState(c.objects[i]); !s.ok())
        return fail(s.prefixed(place("objects", i)));
      if (!listed.insert(c.objects[i].id).second) {
        return fail(Status::invalid(place("objects", i) + "object " + quoted(c.objects[i].id) +
                                    " listed twice"));
      }
      if (w_.character_index.contains(c.objects[i].id)) {  // R26: one namespace
        return fail(Status::alreadyExists(place("objects", i) + "object " +
                                          quoted(c.objects[i].id) + ": a character has this id"));
      }
      new_objects += w_.view.find(c.objects[i].id) == nullptr;
    }
    std::vector<std::pair<AttentionManager*, BodyPose>> bodies;  // looked up once
    bodies.reserve(c.bodies.size());
    for (std::size_t i = 0; i < c.bodies.size(); ++i) {
      AttentionManager* character = w_.find(c.bodies[i].character);
      if (character == nullptr)
        return fail(notFound(c.bodies[i].character).prefixed(place("bodies", i)));
      bodies.emplace_back(character, c.bodies[i].applyTo(character->body()));
      if (Status s = checkBodyPose(bodies.back().second, c.bodies[i].character); !s.ok())
        return fail(s.prefixed(place("bodies", i)));
    }
    // R36 Tracked characters: poses only for tracked heads.
    std::vector<AttentionManager*> posed;
    posed.reserve(c.tracked_poses.size());
    for (std::size_t i = 0; i < c.tracked_poses.size(); ++i) {
      const TrackedPose& pose = c.tracked_poses[i];
      AttentionManager* character = w_.find(pose.character);
      if (character == nullptr)
        return fail(notFound(pose.character).prefixed(place("tracked_poses", i)));
      if (!character->tracking().tracked()) {
        return fail(Status::invalid(place("tracked_poses", i) + characterPlace(pose.character) +
                                    "is not tracked (AddCharacter's tracking.head is false)"));
      }
      if (Status s = checkTrackedPose(pose); !s.ok())
        return fail(s.prefixed(place("tracked_poses", i)));
      posed.push_back(character);
    }
    const std::size_t after = c.full ? c.objects.size() : w_.view.objects().size() + new_objects;
    if (after > w_.def.limits.max_objects) {
      return fail(Status::exhausted("the world would hold " + std::to_string(after) +
                                    " objects, the limit is " +
                                    std::to_string(w_.def.limits.max_objects)));
    }

    SnapshotResult result;
    if (c.full) {
      std::vector<std::string> gone;
      for (const auto& o : w_.view.objects()) {
        if (!listed.contains(o.id)) gone.push_back(o.id);
      }
      for (const auto& id : gone) result.removed += w_.removeObject(id);
    } else {
      for (const auto& id : c.removed_ids) result.removed += w_.removeObject(id);
    }
    for (const auto& o : c.objects) w_.upsertObject(o);
    result.upserted = static_cast<std::uint32_t>(c.objects.size());
    for (auto& [character, body] : bodies) character->setBody(body);
    for (std::size_t i = 0; i < posed.size(); ++i) posed[i]->applyTrackedPose(c.tracked_poses[i]);
    // A body set on a tracked character stands under its head again (R36).
    for (auto& [character, body] : bodies) character->followTrackedHead();
    if (!bodies.empty() || !posed.empty()) w_.layoutChanged();
    return done(result);
  }

  // R29 Conversation gaze: members are characters of the world, each in one conversation at a time.
  CommandResult operator()(const cmd::StartConversation& c) {
    if (Status s = checkId("conversation id", c.conversation); !s.ok()) return fail(s);
    const std::string where = "conversation " + quoted(c.conversation) + ": ";
    if (c.conversation.size() > kMaxConversationIdBytes) {
      return fail(Status::invalid(where + "the id must be at most " +
                                  std::to_string(kMaxConversationIdBytes) + " bytes"));
    }
    if (w_.findConversation(c.conversation) != nullptr)
      return fail(Status::alreadyExists(where + "already exists"));
    if (c.members.size() < 2 || c.members.size() > kMaxConversationMembers) {
      return fail(Status::invalid(where + "needs 2 to " + std::to_string(kMaxConversationMembers) +
                                  " members"));
    }
    for (std::size_t i = 0; i < c.members.size(); ++i) {
      const std::string& member = c.members[i];
      if (w_.find(member) == nullptr) return fail(notFound(member).prefixed(where));
      if (std::find(c.members.begin(), c.members.begin() + static_cast<std::ptrdiff_t>(i),
                    member) != c.members.begin() + static_cast<std::ptrdiff_t>(i)) {
        return fail(Status::invalid(where + "member " + quoted(member) + " listed twice"));
      }
      for (const Conversation& other : w_.conversations) {
        if (other.hasMember(member)) {
          return fail(Status::alreadyExists(where + "character " + quoted(member) +
                                            " is in conversation " + quoted(other.id())));
        }
      }
    }
    if (!c.speaker.empty() &&
        std::find(c.members.begin(), c.members.end(), c.speaker) == c.members.end()) {
      return fail(Status::invalid(where + "speaker " + quoted(c.speaker) + " is not a member"));
    }
    w_.conversations.emplace_back(c.conversation, c.members, c.speaker, w_.def.seed);
    return done();
  }

  CommandResult operator()(const cmd::SetSpeaker& c) {
    Conversation* conversation = w_.findConversation(c.conversation);
    if (conversation == nullptr) return fail(unknownConversation(c.conversation));
    if (!c.speaker.empty() && !conversation->hasMember(c.speaker)) {
      return fail(Status::invalid("conversation " + quoted(c.conversation) + ": speaker " +
                                  quoted(c.speaker) + " is not a member"));
    }
    conversation->setSpeaker(c.speaker);
    return done();
  }

  CommandResult operator()(const cmd::EndConversation& c) {
    if (w_.findConversation(c.conversation) == nullptr)
      return fail(unknownConversation(c.conversation));
    w_.endConversation(c.conversation, w_.betweenSteps());
    return done();
  }

  // R33 Action templates: a new name, or a new definition of a known one (actions under way keep
  // theirs).
  CommandResult operator()(const cmd::DefineAction& c) {
    if (Status s = checkActionTemplate(c.action); !s.ok()) return fail(s);
    if (!w_.action_templates.contains(c.action.name) &&
        w_.action_templates.size() >= kMaxActionTemplates) {
      return fail(Status::exhausted("the world holds its limit of " +
                                    std::to_string(kMaxActionTemplates) + " actions"));
    }
    const bool replaced = !w_.action_templates.insert_or_assign(c.action.name, c.action).second;
    return done(DefineActionResult{replaced});
  }

  CommandResult operator()(const cmd::StartAction& c) {
    AttentionManager* character = w_.find(c.character);
    if (character == nullptr) return fail(notFound(c.character));
    if (Status s = checkId("action name", c.action); !s.ok()) return fail(s);
    const std::string where = characterPlace(c.character) + "action " + quoted(c.action) + ": ";
    const auto it = w_.action_templates.find(c.action);
    if (it == w_.action_templates.end())
      return fail(Status::notFound(where + "no action of this name is defined"));
    const ActionTemplate& action = it->second;
    if (w_.findAction(c.character, c.action) != nullptr)
      return fail(Status::alreadyExists(where + "already under way"));
    if (Status s = checkId("requester", c.requester, true); !s.ok()) return fail(s.prefixed(where));
    std::vector<std::optional<Target>> bound(action.targets.size());
    for (const auto& [name, target] : c.bindings) {
      const std::string place = where + "bindings: " + quoted(name) + ": ";
      const auto at = std::find(action.targets.begin(), action.targets.end(), name);
      if (at == action.targets.end())
        return fail(
            Status::invalid(place + "not a target of the action (" + targetList(action) + ")"));
      std::optional<Target>& slot = bound[static_cast<std::size_t>(at - action.targets.begin())];
      if (slot) return fail(Status::invalid(place + "bound twice"));
      if (Status s = checkTarget(target, place); !s.ok()) return fail(s);
      if (target.kind == TargetKind::kObject && w_.view.find(target.object_id) == nullptr)
        return fail(Status::notFound(place + "object " + quoted(target.object_id) +
                                     " is not in the world"));
      if (target.kind == TargetKind::kCharacter) {
        if (target.character_id == c.character)
          return fail(Status::invalid(place + "a character cannot look at itself"));
        if (w_.find(target.character_id) == nullptr)
          return fail(notFound(target.character_id).prefixed(place));
      }
      slot = target;
    }
    std::vector<Target> targets;
    for (std::size_t i = 0; i < bound.size(); ++i) {
      if (!bound[i])
        return fail(Status::invalid(where + "bindings: target " + quoted(action.targets[i]) +
                                    " is not bound"));
      targets.push_back(*bound[i]);
    }
    w_.startAction(c.character, action, c.requester, std::move(targets), w_.betweenSteps());
    return done();
  }

  CommandResult operator()(const cmd::AdvanceAction& c) {
    ActionRun* run = nullptr;
    if (Status s = findRun(c.character, c.action, run); !s.ok()) return fail(s);
    if (!run->canAdvance()) {
      return fail(Status::invalid(characterPlace(c.character) + "action " + quoted(c.action) +
                                  ": the advances before the next tick already end it"));
    }
    run->advance();
    return done();
  }

  CommandResult operator()(const cmd::StopAction& c) {
    ActionRun* run = nullptr;
    if (Status s = findRun(c.character, c.action, run); !s.ok()) return fail(s);
    run->cancel(w_.find(c.character), Reason::kActionStopped, true, w_.betweenSteps());
    w_.actions.erase(w_.actions.begin() + (run - w_.actions.data()));
    return done();
  }

  CommandResult operator()(const cmd::Immediate& c) { return submit(c.character, c.request, true); }
  CommandResult operator()(const cmd::Monitor& c) { return submit(c.character, c.request, false); }

  CommandResult operator()(const cmd::Purge& c) {
    AttentionManager* character = w_.find(c.character);
    if (character == nullptr) return fail(notFound(c.character));
    if (c.filter.by == PurgeFilter::By::kTarget) {
      if (Status s = checkTarget(c.filter.target, "purge: "); !s.ok()) return fail(s);
    } else if (Status s =
                   checkId(c.filter.by == PurgeFilter::By::kRequest ? "request id" : "requester",
                           c.filter.name);
               !s.ok()) {
      return fail(s.prefixed("purge: "));
    }
    if (Status s = checkId("purger", c.filter.purger, true); !s.ok())
      return fail(s.prefixed("purge: "));
    return done(PurgeResult{character->purge(c.filter, w_.betweenSteps())});
  }

 private:
  CommandResult submit(const std::string& name, const Request& request, bool immediate) {
    AttentionManager* character = w_.find(name);
    if (character == nullptr) return fail(notFound(name));
    if (Status s = checkRequest(request); !s.ok()) return fail(s);
    if (request.target.kind == TargetKind::kCharacter && request.target.character_id == name) {
      return fail(Status::invalid(characterPlace(name) + "request " + quoted(request.id) +
                                  ": a character cannot look at itself"));
    }
    w_.refreshSpatial();
    const Emitter emit = w_.betweenSteps();
    return done(immediate ? character->submitImmediate(request, w_.view, emit)
                          : character->submitMonitor(request, w_.view, emit));
  }

  Status findRun(const std::string& character, const std::string& action, ActionRun*& run) {
    if (w_.find(character) == nullptr) return notFound(character);
    if (Status s = checkId("action name", action); !s.ok()) return s;
    run = w_.findAction(character, action);
    if (run == nullptr) {
      return Status::notFound(characterPlace(character) + "no action " + quoted(action) +
                              " is under way");
    }
    return {};
  }

  // R34 Reactive actions: a react controller names a defined action with a target to bind its
  // object to.
  Status checkReactActions(const std::vector<ControllerSpec>& list, const std::string& character) {
    for (const ControllerSpec& c : list) {
      if (c.kind != ControllerKind::kReact) continue;
      const std::string where = characterPlace(character) + "controller " + quoted(c.name()) + ": ";
      if (Status s = checkId("action name", c.action); !s.ok()) return s.prefixed(where);
      const auto it = w_.action_templates.find(c.action);
      if (it == w_.action_templates.end())
        return Status::notFound(where + "action " + quoted(c.action) + " is not defined");
      if (it->second.targets.empty())
        return Status::invalid(where + "action " + quoted(c.action) + " has no target to bind");
    }
    return {};
  }

  static std::string targetList(const ActionTemplate& action) {
    if (action.targets.empty()) return "it has none";
    std::string list = "its targets: ";
    for (std::size_t i = 0; i < action.targets.size(); ++i)
      list += (i > 0 ? ", " : "") + action.targets[i];
    return list;
  }

  static Status unknownConversation(const std::string& id) {
    return Status::notFound("conversation " + quoted(id) + " is not in the world");
  }
  CommandResult fail(Status status) const { return {std::move(status), w_.next_tick, {}}; }
  template <typename Value = std::monostate>
  CommandResult done(Value value = {}) const {
    return {Status{}, w_.next_tick, std::move(value)};
  }

  WorldImpl& w_;
};

CommandResult World::apply(const Command& command) {
  return std::visit(CommandApplier(*impl_), command);
}

BodyPose PosePatch::applyTo(BodyPose current) const {
  if (position_m) current.position_m = *position_m;
  if (heading_deg) current.heading_deg = *heading_deg;
  if (velocity_m_s) current.velocity_m_s = *velocity_m_s;
  if (eye_height_m) current.eye_height_m = *eye_height_m;
  if (ipd_m) current.ipd_m = *ipd_m;
  return current;
}

}  // namespace gazecast
