// convert, part two: service requests to core commands (toCommand), commands back to
// requests (toCall, for replaying scenes over the service), and replies.

#include "convert.hpp"
#include "wire_enum.hpp"

#include "gazecast/profile.hpp"

#include <google/protobuf/descriptor.h>

#include <algorithm>

namespace gazecast::convert {
namespace {

// The overloads below would hide those of the enclosing namespace.
using convert::toCore;
using convert::toProto;

Status invalid(std::string message) { return Status::invalid(std::move(message)); }

// The fields Immediate and Monitor share, into a core request.
template <typename Message>
Status requestOf(const Message& m, Request& r) {
  r.id = m.request_id();
  r.requester = m.requester();
  if (Status s = toCore(m.target(), r.target, "target"); !s.ok()) return s;
  if (Status s = toCore(m.glance(), r.glance, "glance"); !s.ok()) return s;
  r.keep_head_still = m.keep_head_still();
  if (m.has_min_distance_m()) r.min_distance_m = m.min_distance_m();
  return {};
}

// The fields Immediate and Monitor share, from a core request.
template <typename Message>
Message requestToProto(const std::string& character, const Request& r) {
  Message m;
  m.set_character_id(character);
  m.set_request_id(r.id);
  m.set_requester(r.requester);
  toProto(r.target, m.mutable_target());
  m.set_glance(toProto(r.glance));
  m.set_keep_head_still(r.keep_head_still);
  m.set_min_distance_m(r.min_distance_m);
  return m;
}

Converted<std::vector<ControllerSpec>> controllersOf(
    const google::protobuf::RepeatedPtrField<pb::ControllerSpec>& in) {
  std::vector<ControllerSpec> out(static_cast<std::size_t>(in.size()));
  for (int i = 0; i < in.size(); ++i) {
    const std::string where = "controllers[" + std::to_string(i) + "]";
    if (Status s = toCore(in[i], out[static_cast<std::size_t>(i)], where); !s.ok()) return s;
  }
  return out;
}

void toProto(const ControllerSpec& in, pb::ControllerSpec* out) {
  out->set_kind(toWire<pb::ControllerKind>(in.kind));
  if (in.kind == ControllerKind::kReact) {  // R34 Reactive actions
    out->set_action_id(in.action);
    out->set_within_m(in.within_m);
  }
  out->set_tag_name(in.tag_name);
  toProto(in.overrides, out->mutable_overrides());
}

void toProto(const PosePatch& in, pb::BodyPose* out) {
  if (in.position_m) toProto(*in.position_m, out->mutable_position_m());
  if (in.heading_deg) out->set_heading_deg(*in.heading_deg);
  if (in.velocity_m_s) toProto(*in.velocity_m_s, out->mutable_velocity_m_s());
  if (in.eye_height_m) out->set_eye_height_m(*in.eye_height_m);
  if (in.ipd_m) out->set_ipd_m(*in.ipd_m);
}

}  // namespace

grpc::Status toGrpc(const Status& status) {
  switch (status.code()) {
    case StatusCode::kOk:
      return grpc::Status::OK;
    case StatusCode::kInvalid:
      return {grpc::StatusCode::INVALID_ARGUMENT, status.message()};
    case StatusCode::kNotFound:
      return {grpc::StatusCode::NOT_FOUND, status.message()};
    case StatusCode::kAlreadyExists:
      return {grpc::StatusCode::ALREADY_EXISTS, status.message()};
    case StatusCode::kExhausted:
      return {grpc::StatusCode::RESOURCE_EXHAUSTED, status.message()};
  }
  return {grpc::StatusCode::INTERNAL, status.message()};
}

PosePatch toCore(const pb::BodyPose& in, const std::string& character) {
  PosePatch patch;
  patch.character = character;
  if (in.has_position_m()) patch.position_m = toCore(in.position_m());
  if (in.has_heading_deg()) patch.heading_deg = in.heading_deg();
  if (in.has_velocity_m_s()) patch.velocity_m_s = toCore(in.velocity_m_s());
  if (in.has_eye_height_m()) patch.eye_height_m = in.eye_height_m();
  if (in.has_ipd_m()) patch.ipd_m = in.ipd_m();
  return patch;
}

Converted<cmd::AddCharacter> toCommand(const pb::AddCharacterRequest& in, const Profile& base) {
  cmd::AddCharacter c;
  c.def.id = in.character_id();
  c.def.profile = base;
  c.profile_overrides = setParameters(in.profile());
  auto extras = extrasOf(in.profile());
  if (auto* s = std::get_if<Status>(&extras)) return *s;
  c.profile_extras = std::get<cmd::ProfileExtras>(std::move(extras));
  c.def.body = toCore(in.body(), in.character_id()).applyTo(BodyPose{});
  if (in.has_controllers()) {
    auto list = controllersOf(in.controllers().controllers());
    if (auto* s = std::get_if<Status>(&list)) return *s;
    c.def.controllers = std::get<std::vector<ControllerSpec>>(std::move(list));
  }
  c.def.aware_of.assign(in.aware_of().begin(), in.aware_of().end());
  if (in.has_interest()) c.def.interest = in.interest();  // R27; the core checks the range
  for (const auto& [name, value] : in.tags()) c.def.tags.emplace_back(name, value);
  std::sort(c.def.tags.begin(), c.def.tags.end());  // a map's order is unspecified
  auto tracking = toCore(in.tracking());            // R36
  if (auto* s = std::get_if<Status>(&tracking)) return *s;
  c.def.tracking = std::get<Tracking>(tracking);
  return c;
}

Converted<cmd::SetProfile> toCommand(const pb::UpdateProfileRequest& in,
                                     std::optional<Profile> base) {
  auto extras = extrasOf(in.profile());
  if (auto* s = std::get_if<Status>(&extras)) return *s;
  return cmd::SetProfile{in.character_id(), std::move(base), setParameters(in.profile()),
                         std::get<cmd::ProfileExtras>(std::move(extras))};
}

Converted<cmd::SetControllers> toCommand(const pb::SetControllersRequest& in) {
  auto list = controllersOf(in.controllers());
  if (auto* s = std::get_if<Status>(&list)) return *s;
  return cmd::SetControllers{in.character_id(), std::get<std::vector<ControllerSpec>>(list)};
}

Converted<cmd::RemoveCharacter> toCommand(const pb::RemoveCharacterRequest& in) {
  return cmd::RemoveCharacter{in.character_id()};
}

Converted<cmd::Snapshot> toCommand(const pb::PushSnapshotRequest& in) {
  if (!pb::SnapshotKind_IsValid(in.kind())) {
    return invalid("kind: " + std::to_string(in.kind()) +
                   " is not a SnapshotKind (SNAPSHOT_KIND_FULL, SNAPSHOT_KIND_DELTA)");
  }
  cmd::Snapshot c;
  c.full = in.kind() == pb::SNAPSHOT_KIND_FULL;
  c.objects.resize(static_cast<std::size_t>(in.objects_size()));
  for (int i = 0; i < in.objects_size(); ++i) {
    toCore(in.objects(i), c.objects[static_cast<std::size_t>(i)]);
  }
  c.removed_ids.assign(in.removed_object_ids().begin(), in.removed_object_ids().end());
  for (const auto& pose : in.bodies()) c.bodies.push_back(toCore(pose.body(), pose.character_id()));
  c.tracked_poses.reserve(static_cast<std::size_t>(in.tracked_poses_size()));
  for (const auto& pose : in.tracked_poses()) c.tracked_poses.push_back(toCore(pose));  // R36
  return c;
}

Converted<cmd::Immediate> toCommand(const pb::ImmediateRequest& in) {
  cmd::Immediate c{in.character_id(), {}};
  if (Status s = requestOf(in, c.request); !s.ok()) return s;
  c.request.priority = in.priority();  // R31; the core checks its range
  return c;
}

Converted<cmd::Monitor> toCommand(const pb::MonitorRequest& in) {
  cmd::Monitor c{in.character_id(), {}};
  if (Status s = requestOf(in, c.request); !s.ok()) return s;
  if (in.has_interval_s()) c.request.interval_s = in.interval_s();
  // Past int's range is out of the core's range too; the core names the limit.
  if (in.has_max_times())
    c.request.max_times = static_cast<int>(std::min<std::uint32_t>(in.max_times(), INT32_MAX));
  return c;
}

Converted<cmd::StartConversation> toCommand(const pb::StartConversationRequest& in) {
  return cmd::StartConversation{
      in.conversation_id(), {in.members().begin(), in.members().end()}, in.speaker()};
}

Converted<cmd::SetSpeaker> toCommand(const pb::SetSpeakerRequest& in) {
  return cmd::SetSpeaker{in.conversation_id(), in.speaker()};
}

Converted<cmd::EndConversation> toCommand(const pb::EndConversationRequest& in) {
  return cmd::EndConversation{in.conversation_id()};
}

Converted<cmd::DefineAction> toCommand(const pb::DefineActionRequest& in) {
  cmd::DefineAction c;
  if (Status s = toCore(in.action(), c.action); !s.ok()) return s;
  return c;
}

Converted<cmd::StartAction> toCommand(const pb::StartActionRequest& in) {
  cmd::StartAction c;
  c.character = in.character_id();
  c.action = in.action_id();
  c.requester = in.requester();
  // A map arrives in no particular order: sorted by name, so equal calls are equal commands.
  for (const auto& [name, target] : in.bindings()) {
    Target t;
    if (Status s = toCore(target, t, "bindings['" + name.substr(0, 40) + "']"); !s.ok()) return s;
    c.bindings.emplace_back(name, std::move(t));
  }
  std::sort(c.bindings.begin(), c.bindings.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  return c;
}

Converted<cmd::AdvanceAction> toCommand(const pb::AdvanceActionRequest& in) {
  return cmd::AdvanceAction{in.character_id(), in.action_id()};
}

Converted<cmd::StopAction> toCommand(const pb::StopActionRequest& in) {
  return cmd::StopAction{in.character_id(), in.action_id()};
}

Converted<cmd::Purge> toCommand(const pb::PurgeRequest& in) {
  cmd::Purge c{in.character_id(), {}};
  c.filter.purger = in.purger();
  switch (in.by_case()) {
    case pb::PurgeRequest::kRequestId:
      c.filter.by = PurgeFilter::By::kRequest;
      c.filter.name = in.request_id();
      break;
    case pb::PurgeRequest::kRequester:
      c.filter.by = PurgeFilter::By::kRequester;
      c.filter.name = in.requester();
      break;
    case pb::PurgeRequest::kTarget:
      c.filter.by = PurgeFilter::By::kTarget;
      if (Status s = toCore(in.target(), c.filter.target, "target"); !s.ok()) return s;
      break;
    case pb::PurgeRequest::BY_NOT_SET:
      return invalid("purge must set one of request_id, requester, target");
  }
  return c;
}

namespace {

// Each command as its request, all but the world (toCall sets it).

pb::AddCharacterRequest requestOf(const cmd::AddCharacter& c) {
  // The whole profile travels, over the default preset; so do its overrides.
  pb::AddCharacterRequest m;
  m.set_character_id(c.def.id);
  Profile profile = c.def.profile;
  (void)applyProfileChange(
      profile, {c.profile_extras.traits, c.profile_overrides, c.profile_extras.look_rules});
  toProto(profile, m.mutable_profile());
  toProto(c.def.body, m.mutable_body());
  if (c.def.controllers) {
    for (const auto& spec : *c.def.controllers)
      toProto(spec, m.mutable_controllers()->add_controllers());
  }
  for (const auto& id : c.def.aware_of) m.add_aware_of(id);
  m.set_interest(c.def.interest);
  for (const auto& [name, value] : c.def.tags) (*m.mutable_tags())[name] = value;
  if (c.def.tracking.tracked()) toProto(c.def.tracking, m.mutable_tracking());  // R36
  return m;
}

pb::RemoveCharacterRequest requestOf(const cmd::RemoveCharacter& c) {
  pb::RemoveCharacterRequest m;
  m.set_character_id(c.character);
  return m;
}

pb::UpdateProfileRequest requestOf(const cmd::SetProfile& c) {
  pb::UpdateProfileRequest m;
  m.set_character_id(c.character);
  if (c.base) {
    // A base profile travels whole, with its overrides applied.
    Profile profile = *c.base;
    (void)applyProfileChange(profile, {c.extras.traits, c.overrides, c.extras.look_rules});
    toProto(profile, m.mutable_profile());
  } else {
    toProto(c.overrides, m.mutable_profile());
    toProto(c.extras, m.mutable_profile());
  }
  return m;
}

pb::SetControllersRequest requestOf(const cmd::SetControllers& c) {
  pb::SetControllersRequest m;
  m.set_character_id(c.character);
  for (const auto& spec : c.controllers) toProto(spec, m.add_controllers());
  return m;
}

pb::PushSnapshotRequest requestOf(const cmd::Snapshot& c) {
  pb::PushSnapshotRequest m;
  m.set_kind(c.full ? pb::SNAPSHOT_KIND_FULL : pb::SNAPSHOT_KIND_DELTA);
  for (const auto& o : c.objects) toProto(o, m.add_objects());
  for (const auto& id : c.removed_ids) m.add_removed_object_ids(id);
  for (const auto& body : c.bodies) {
    auto* pose = m.add_bodies();
    pose->set_character_id(body.character);
    toProto(body, pose->mutable_body());
  }
  for (const auto& pose : c.tracked_poses) toProto(pose, m.add_tracked_poses());  // R36
  return m;
}

pb::ImmediateRequest requestOf(const cmd::Immediate& c) {
  auto m = requestToProto<pb::ImmediateRequest>(c.character, c.request);
  m.set_priority(c.request.priority);  // R31 Request priorities
  return m;
}

pb::MonitorRequest requestOf(const cmd::Monitor& c) {
  auto m = requestToProto<pb::MonitorRequest>(c.character, c.request);
  m.set_interval_s(c.request.interval_s);
  if (c.request.max_times) m.set_max_times(static_cast<std::uint32_t>(*c.request.max_times));
  return m;
}

pb::PurgeRequest requestOf(const cmd::Purge& c) {
  pb::PurgeRequest m;
  m.set_character_id(c.character);
  m.set_purger(c.filter.purger);
  switch (c.filter.by) {
    case PurgeFilter::By::kRequest:
      m.set_request_id(c.filter.name);
      break;
    case PurgeFilter::By::kRequester:
      m.set_requester(c.filter.name);
      break;
    case PurgeFilter::By::kTarget:
      toProto(c.filter.target, m.mutable_target());
      break;
  }
  return m;
}

// R29 Conversation gaze: each call names its conversation.
template <typename Message>
Message conversationRequest(const std::string& conversation) {
  Message m;
  m.set_conversation_id(conversation);
  return m;
}

pb::StartConversationRequest requestOf(const cmd::StartConversation& c) {
  auto m = conversationRequest<pb::StartConversationRequest>(c.conversation);
  for (const auto& member : c.members) m.add_members(member);
  m.set_speaker(c.speaker);
  return m;
}

pb::SetSpeakerRequest requestOf(const cmd::SetSpeaker& c) {
  auto m = conversationRequest<pb::SetSpeakerRequest>(c.conversation);
  m.set_speaker(c.speaker);
  return m;
}

pb::EndConversationRequest requestOf(const cmd::EndConversation& c) {
  return conversationRequest<pb::EndConversationRequest>(c.conversation);
}

// R33 Action templates: StartAction, AdvanceAction and StopAction name a character's action.
template <typename Message, typename C>
Message actionRequest(const C& c) {
  Message m;
  m.set_character_id(c.character);
  m.set_action_id(c.action);
  return m;
}

pb::DefineActionRequest requestOf(const cmd::DefineAction& c) {
  pb::DefineActionRequest m;
  toProto(c.action, m.mutable_action());
  return m;
}

pb::StartActionRequest requestOf(const cmd::StartAction& c) {
  auto m = actionRequest<pb::StartActionRequest>(c);
  m.set_requester(c.requester);
  for (const auto& [name, target] : c.bindings) toProto(target, &(*m.mutable_bindings())[name]);
  return m;
}

pb::AdvanceActionRequest requestOf(const cmd::AdvanceAction& c) {
  return actionRequest<pb::AdvanceActionRequest>(c);
}

pb::StopActionRequest requestOf(const cmd::StopAction& c) {
  return actionRequest<pb::StopActionRequest>(c);
}

// The name of the Gazecast method that takes `request_type`.
std::string rpcTaking(const google::protobuf::Descriptor* request_type) {
  const auto* service = request_type->file()->FindServiceByName("Gazecast");
  for (int i = 0; i < service->method_count(); ++i) {
    if (service->method(i)->input_type() == request_type) return service->method(i)->name();
  }
  return {};
}

}  // namespace

Call toCall(const Command& command, const std::string& world_id) {
  return std::visit(
      [&](const auto& c) -> Call {
        auto m = requestOf(c);
        m.set_world_id(world_id);
        using Message = decltype(m);
        return {rpcTaking(Message::descriptor()), std::make_shared<Message>(std::move(m))};
      },
      command);
}

void toProto(const SubmitOutcome& outcome, const std::string& request_id, std::int64_t tick,
             pb::RequestOutcome* out) {
  out->set_request_id(request_id);
  out->set_tick(tick);
  switch (outcome.kind) {
    case EventKind::kAccepted:
      out->set_outcome(pb::OUTCOME_ACCEPTED);
      break;
    case EventKind::kLockBusy:
      out->set_outcome(pb::OUTCOME_LOCK_BUSY);
      out->set_holder_request_id(outcome.holder);
      out->set_holder_requester(outcome.holder_requester);
      break;
    default:
      out->set_outcome(pb::OUTCOME_REJECTED);
      out->set_reason(toProto(outcome.reason));
      break;
  }
}

}  // namespace gazecast::convert
