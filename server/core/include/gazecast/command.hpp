#pragma once
/// The core's one input language: every change a client, a scene script or a test makes to
/// a world is a Command, applied by World::apply, which checks it whole (every id, number
/// and range) and answers with a Status and, for some commands, a result. A command that
/// fails changes nothing.

#include "gazecast/action.hpp"
#include "gazecast/controllers.hpp"
#include "gazecast/profile.hpp"
#include "gazecast/status.hpp"
#include "gazecast/types.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace gazecast {

/// Profile parameters by canonical name, applied over a base profile.
using ParameterList = std::vector<std::pair<std::string, double>>;

struct CharacterDef {
  std::string id;  ///< unique in its world, not empty
  Profile profile;
  BodyPose body;
  std::vector<std::string> aware_of;  ///< objects known from the start (R17, R19)
  /// R27 Characters perceive characters: how the other characters perceive this one: its interest
  /// for their undirected attention (R7 Looking around) [Limit: 0..1] and its tags (name -> value
  /// in [0, 1]) for tag controllers.
  double interest = 0.5;
  std::vector<std::pair<std::string, double>> tags;
  /// Peripheral controllers (R17 Peripheral controllers); empty optional: the walking task's
  /// interest, moving, path.
  std::optional<std::vector<ControllerSpec>> controllers;
  /// R36 Tracked characters: what a client tracks (nothing: the model drives it all).
  Tracking tracking;
};

/// A partial body pose: the fields given replace the character's current (dead-reckoned)
/// pose, the others keep it.
struct PosePatch {
  std::string character;
  std::optional<Vec3> position_m;
  std::optional<double> heading_deg;
  std::optional<Vec3> velocity_m_s;
  std::optional<double> eye_height_m;
  std::optional<double> ipd_m;

  /// `current` with the given fields replaced.
  BodyPose applyTo(BodyPose current) const;
  bool operator==(const PosePatch&) const = default;
};

/// What a Purge removes (R5 Monitor removal): one request, all monitors of a requester or of a
/// target.
struct PurgeFilter {
  enum class By : std::uint8_t { kRequest, kRequester, kTarget };
  By by = By::kRequest;
  std::string name;    ///< request id or requester, for kRequest / kRequester
  Target target;       ///< for kTarget
  std::string purger;  ///< who asked, told of an unknown request id (may be empty)
};

namespace cmd {

/// The parts of a profile change besides its parameters (see ProfileChange): traits are
/// applied before the parameters, so an explicit parameter wins (R32 Personality traits); look
/// rules replace the profile's own when given (R30 Target-dependent looks).
struct ProfileExtras {
  std::optional<Traits> traits;
  std::optional<std::vector<LookRule>> look_rules;
  bool operator==(const ProfileExtras&) const = default;
};

struct AddCharacter {
  CharacterDef def;
  ParameterList profile_overrides;  ///< applied over def.profile, checked as a whole
  ProfileExtras profile_extras;
};
/// Its live requests get CANCELLED (CHARACTER_REMOVED).
struct RemoveCharacter {
  std::string character;
};
/// The profile becomes `base` (or stays the current one) with `overrides` applied.
struct SetProfile {
  std::string character;
  std::optional<Profile> base;
  ParameterList overrides;
  ProfileExtras extras;
};
/// R17 Peripheral controllers: replaces the character's peripheral controllers.
struct SetControllers {
  std::string character;
  std::vector<ControllerSpec> controllers;
};
/// Objects and body poses, applied whole or not at all before the next tick. A full
/// snapshot removes every object it does not list; a delta upserts and removes by id
/// (removing an id that is not there is harmless and not counted).
struct Snapshot {
  bool full = false;
  std::vector<ObjectState> objects;      ///< whole states, upserted
  std::vector<std::string> removed_ids;  ///< delta only
  std::vector<PosePatch> bodies;
  /// R36 Tracked characters: poses of tracked heads (and eyes), applied after the bodies; of
  /// several for one character the latest by t_s is kept.
  std::vector<TrackedPose> tracked_poses;

  /// The one-change deltas of a scene script's set_object, remove_object and set_body.
  static Snapshot upserting(ObjectState object) {
    Snapshot s;
    s.objects.push_back(std::move(object));
    return s;
  }
  static Snapshot removing(std::string id) {
    Snapshot s;
    s.removed_ids.push_back(std::move(id));
    return s;
  }
  static Snapshot posing(PosePatch body) {
    Snapshot s;
    s.bodies.push_back(std::move(body));
    return s;
  }
  static Snapshot tracking(TrackedPose pose) {
    Snapshot s;
    s.tracked_poses.push_back(std::move(pose));
    return s;
  }
};
/// R2 Immediate shift, R3, R9: answered at once with a SubmitOutcome.
struct Immediate {
  std::string character;
  Request request;
};
/// R4 Monitor scheduling: answered at once with a SubmitOutcome.
struct Monitor {
  std::string character;
  Request request;
};
/// R5 Monitor removal: answered with a PurgeResult.
struct Purge {
  std::string character;
  PurgeFilter filter;
};

/// R29 Conversation gaze: members' gaze follows the conversation until it ends. Members are
/// characters of the world, 2 to kMaxConversationMembers, each in one conversation at a time; the
/// speaker is one of them or empty (nobody speaks).
struct StartConversation {
  std::string conversation;
  std::vector<std::string> members;
  std::string speaker;
};
/// R29 Conversation gaze: a turn change (empty: nobody speaks).
struct SetSpeaker {
  std::string conversation;
  std::string speaker;
};
/// R29 Conversation gaze: the members' conversational requests end (ENDED CONVERSATION_ENDED).
struct EndConversation {
  std::string conversation;
};

/// R33 Action templates: defines an action template in the world, or replaces the one of the same
/// name (actions under way keep the definition they started with).
struct DefineAction {
  ActionTemplate action;
};
/// R33 Action templates: starts a defined action on a character, every target bound exactly once
/// (an object or a character of the world, a location or a direction). Its events go to `requester`
/// (empty: "action:NAME"); one action of a name at a time per character.
struct StartAction {
  std::string character;
  std::string action;
  std::string requester;
  std::vector<std::pair<std::string, Target>> bindings;  ///< target name -> target
};
/// R33 Action templates: the action's next period starts at the next tick (after the last: the
/// action ends).
struct AdvanceAction {
  std::string character;
  std::string action;
};
/// R33 Action templates: the action is cancelled (ACTION_CANCELLED, ACTION_STOPPED), its requests
/// end.
struct StopAction {
  std::string character;
  std::string action;
};

}  // namespace cmd

inline constexpr std::size_t kMaxConversationMembers = 16;
/// So that its requester, "conversation:" + id, is an id (kMaxIdBytes).
inline constexpr std::size_t kMaxConversationIdBytes = kMaxIdBytes - 13;

using Command =
    std::variant<cmd::AddCharacter, cmd::RemoveCharacter, cmd::SetProfile, cmd::SetControllers,
                 cmd::Snapshot, cmd::Immediate, cmd::Monitor, cmd::Purge, cmd::StartConversation,
                 cmd::SetSpeaker, cmd::EndConversation, cmd::DefineAction, cmd::StartAction,
                 cmd::AdvanceAction, cmd::StopAction>;

/// The answer to a submission (R3, R9): exactly one of these, at once.
struct SubmitOutcome {
  EventKind kind = EventKind::kAccepted;  ///< kAccepted, kLockBusy or kRejected
  Reason reason = Reason::kNone;          ///< on kRejected
  std::string holder;                     ///< on kLockBusy: request id holding the lock
  std::string holder_requester;           ///< on kLockBusy: its requester
};
struct SnapshotResult {
  std::uint32_t upserted = 0;
  std::uint32_t removed = 0;
};
struct PurgeResult {
  int removed = 0;  ///< monitors removed
};
struct DefineActionResult {
  bool replaced = false;  ///< a definition of the name existed (R33 Action templates)
};

/// What World::apply returns: the status, the tick the command takes effect in, and the
/// command's result when it has one and succeeded (Immediate, Monitor: SubmitOutcome;
/// Snapshot: SnapshotResult; Purge: PurgeResult; SetProfile: the profile now in effect).
struct CommandResult {
  Status status;
  std::int64_t tick = 0;
  std::variant<std::monostate, SubmitOutcome, SnapshotResult, PurgeResult, Profile,
               DefineActionResult>
      value;
};

}  // namespace gazecast
