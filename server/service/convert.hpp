#pragma once
// Conversion between the wire contract (gazecast.v1) and the core's types: the one file
// that includes both. Requests become core Commands; what the wire alone can get wrong
// (a missing oneof, an unspecified enum) is refused here, every id, number and range is
// left to World::apply. Core Commands also convert back to calls, so a scene's script
// replays over gRPC (scene_calls).

#include "gazecast/v1/service.pb.h"
#include "gazecast/world.hpp"

#include <grpcpp/support/status.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>

namespace gazecast::convert {

namespace pb = ::gazecast::v1;

/// A command, or why the message cannot be one (INVALID_ARGUMENT naming the field).
template <typename C>
using Converted = std::variant<C, Status>;

grpc::Status toGrpc(const Status& status);

Vec3 toCore(const pb::Vec3& v);
void toProto(const Vec3& v, pb::Vec3* out);

void toCore(const pb::ObjectState& in, ObjectState& out);
void toProto(const ObjectState& in, pb::ObjectState* out);
/// The fields the pose carries.
PosePatch toCore(const pb::BodyPose& in, const std::string& character);
void toProto(const BodyPose& in, pb::BodyPose* out);
void toProto(const Profile& profile, pb::Profile* out);
pb::CharacterPart toProto(CharacterPart part);
/// The parameters set in `in`, as (canonical name, value) pairs.
ParameterList setParameters(const pb::Profile& in);
/// Parameters by canonical name into the Profile fields of the same names.
void toProto(const ParameterList& parameters, pb::Profile* out);
/// R30, R32: a profile message's traits and look rules (convert.cpp), and back.
Converted<cmd::ProfileExtras> extrasOf(const pb::Profile& in);
void toProto(const cmd::ProfileExtras& extras, pb::Profile* out);
/// Targets, glances and controllers; a refusal names `where`.
/// R36 Tracked characters: a tracking (its eye privacy a known value, else INVALID), and poses.
Converted<Tracking> toCore(const pb::Tracking& in);
void toProto(const Tracking& in, pb::Tracking* out);
Quat toCore(const pb::Quat& q);
void toProto(const Quat& q, pb::Quat* out);
TrackedPose toCore(const pb::TrackedPose& in);
void toProto(const TrackedPose& in, pb::TrackedPose* out);
Status toCore(const pb::Target& in, Target& out, const std::string& where);
void toProto(const Target& in, pb::Target* out);
Status toCore(int glance, Glance& out, const std::string& where);
pb::Glance toProto(Glance glance);
Status toCore(const pb::ControllerSpec& in, ControllerSpec& out, const std::string& where);
pb::Reason toProto(Reason reason);

/// The profile a request's `preset` names: the server's own presets (its profile files)
/// first, then the core's; "" is "default". Empty when neither knows the name.
std::optional<Profile> namedPreset(const std::string& name,
                                   const std::map<std::string, Profile>& server_presets = {});

// Requests into commands. `base` is the profile a preset names (the service knows them).
Converted<cmd::AddCharacter> toCommand(const pb::AddCharacterRequest& in, const Profile& base);
Converted<cmd::SetProfile> toCommand(const pb::UpdateProfileRequest& in,
                                     std::optional<Profile> base);
Converted<cmd::SetControllers> toCommand(const pb::SetControllersRequest& in);
Converted<cmd::RemoveCharacter> toCommand(const pb::RemoveCharacterRequest& in);
Converted<cmd::Snapshot> toCommand(const pb::PushSnapshotRequest& in);
Converted<cmd::Immediate> toCommand(const pb::ImmediateRequest& in);
Converted<cmd::Monitor> toCommand(const pb::MonitorRequest& in);
Converted<cmd::Purge> toCommand(const pb::PurgeRequest& in);
Converted<cmd::StartConversation> toCommand(const pb::StartConversationRequest& in);
Converted<cmd::SetSpeaker> toCommand(const pb::SetSpeakerRequest& in);
Converted<cmd::EndConversation> toCommand(const pb::EndConversationRequest& in);
Converted<cmd::DefineAction> toCommand(const pb::DefineActionRequest& in);
Converted<cmd::StartAction> toCommand(const pb::StartActionRequest& in);
Converted<cmd::AdvanceAction> toCommand(const pb::AdvanceActionRequest& in);
Converted<cmd::StopAction> toCommand(const pb::StopActionRequest& in);
/// R33: an action template, both ways (the core checks it).
Status toCore(const pb::ActionTemplate& in, ActionTemplate& out);
void toProto(const ActionTemplate& in, pb::ActionTemplate* out);

/// A command as the call that applies it (ImmediateRequest for cmd::Immediate, ...): its
/// RPC's name and request message.
struct Call {
  std::string rpc;
  std::shared_ptr<google::protobuf::Message> request;
};
Call toCall(const Command& command, const std::string& world_id);

void toProto(const SubmitOutcome& outcome, const std::string& request_id, std::int64_t tick,
             pb::RequestOutcome* out);
void toProto(const Frame& frame, pb::CharacterFrame* out);
void toProto(const Event& event, pb::RequestEvent* out);
void toProto(const AwarenessChange& change, pb::AwarenessChange* out);
void toProto(const ContactChange& change, pb::ContactChange* out);

}  // namespace gazecast::convert
