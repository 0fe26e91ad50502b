// GazecastService, the commands: characters, snapshots, attention requests (R2-R5),
// conversations (R29 Conversation gaze) and actions (R33 Action templates). Each handler
// converts its request and applies the command on the world's strand (applyCommand).

#include "service_calls.hpp"

namespace gazecast::service {
namespace {

using grpc::Status;
using grpc::StatusCode;

void countOutcome(const SubmitOutcome& outcome, Metrics& metrics) {
  switch (outcome.kind) {
    case EventKind::kAccepted:
      metrics.requests_accepted += 1;
      break;
    case EventKind::kLockBusy:
      metrics.requests_lock_busy += 1;
      break;
    default:
      metrics.requests_rejected += 1;
      break;
  }
}

}  // namespace

void GazecastService::handleAddCharacter(
    Call<pb::AddCharacterRequest, pb::AddCharacterResponse>& call) {
  const auto& request = call.request;
  // R39 Gaze privacy: raw eye samples identify people; only the operator may ask for them. A
  // server without an admin token gives them to no one.
  if (request.tracking().eye_privacy() == pb::EYE_PRIVACY_RAW &&
      (registry_.admin().open() || !registry_.admin().carriedBy(call.context()))) {
    call.finish(grpc::Status(
        grpc::StatusCode::PERMISSION_DENIED,
        "tracking.eye_privacy RAW needs the admin token" +
            std::string(registry_.admin().open() ? " (this server has none: --admin-token)" : "")));
    return;
  }
  const auto base = preset(request.preset());
  auto command = base ? convert::toCommand(request, *base)
                      : gazecast::Status::invalid("preset '" + request.preset() + "' is unknown");
  applyCommand(call, request.world_id(), std::move(command),
               [](const CommandResult&, WorldHost&) {});
}

void GazecastService::handleUpdateProfile(
    Call<pb::UpdateProfileRequest, pb::UpdateProfileResponse>& call) {
  const auto& request = call.request;
  std::optional<Profile> base;  // "" keeps the current profile as the base
  if (!request.preset().empty()) base = preset(request.preset());
  auto command = request.preset().empty() || base
                     ? convert::toCommand(request, base)
                     : gazecast::Status::invalid("preset '" + request.preset() + "' is unknown");
  applyCommand(call, request.world_id(), std::move(command),
               [&call](const CommandResult& r, WorldHost&) {
                 convert::toProto(std::get<Profile>(r.value), call.response.mutable_profile());
               });
}

void GazecastService::handleSetControllers(
    Call<pb::SetControllersRequest, pb::SetControllersResponse>& call) {
  applyCommand(call, call.request.world_id(), convert::toCommand(call.request),
               [](const CommandResult&, WorldHost&) {});
}

void GazecastService::handleRemoveCharacter(
    Call<pb::RemoveCharacterRequest, pb::RemoveCharacterResponse>& call) {
  applyCommand(call, call.request.world_id(), convert::toCommand(call.request),
               [](const CommandResult&, WorldHost&) {});
}

void GazecastService::handlePushSnapshot(
    Call<pb::PushSnapshotRequest, pb::PushSnapshotResponse>& call) {
  applyCommand(call, call.request.world_id(), convert::toCommand(call.request),
               [&call](const CommandResult& r, WorldHost&) {
                 const auto& applied = std::get<SnapshotResult>(r.value);
                 call.response.set_applies_at_tick(r.tick);
                 call.response.set_upserted(applied.upserted);
                 call.response.set_removed(applied.removed);
               });
}

// R3, R9: the reply says at once ACCEPTED, LOCK_BUSY or REJECTED.
template <typename Request, typename Response>
void GazecastService::submit(Call<Request, Response>& call) {
  applyCommand(
      call, call.request.world_id(), convert::toCommand(call.request),
      [&call](const CommandResult& r, WorldHost& host) {
        const auto& outcome = std::get<SubmitOutcome>(r.value);
        countOutcome(outcome, host.metrics());
        convert::toProto(outcome, call.request.request_id(), r.tick,
                         call.response.mutable_outcome());
      },
      /*is_request=*/true);
}

void GazecastService::handleImmediate(Call<pb::ImmediateRequest, pb::ImmediateResponse>& call) {
  submit(call);
}

void GazecastService::handleMonitor(Call<pb::MonitorRequest, pb::MonitorResponse>& call) {
  submit(call);
}

void GazecastService::handlePurge(Call<pb::PurgeRequest, pb::PurgeResponse>& call) {
  applyCommand(call, call.request.world_id(), convert::toCommand(call.request),
               [&call](const CommandResult& r, WorldHost&) {
                 call.response.set_removed(
                     static_cast<std::uint32_t>(std::get<PurgeResult>(r.value).removed));
               });
}

template <typename Request, typename Response>
void GazecastService::tickCall(Call<Request, Response>& call) {
  applyCommand(
      call, call.request.world_id(), convert::toCommand(call.request),
      [&call](const CommandResult& r, WorldHost&) { call.response.set_applies_at_tick(r.tick); });
}

void GazecastService::handleStartConversation(
    Call<pb::StartConversationRequest, pb::StartConversationResponse>& call) {
  tickCall(call);
}

void GazecastService::handleSetSpeaker(Call<pb::SetSpeakerRequest, pb::SetSpeakerResponse>& call) {
  tickCall(call);
}

void GazecastService::handleEndConversation(
    Call<pb::EndConversationRequest, pb::EndConversationResponse>& call) {
  tickCall(call);
}

void GazecastService::handleDefineAction(
    Call<pb::DefineActionRequest, pb::DefineActionResponse>& call) {
  applyCommand(call, call.request.world_id(), convert::toCommand(call.request),
               [&call](const CommandResult& r, WorldHost&) {
                 call.response.set_applies_at_tick(r.tick);
                 call.response.set_replaced(std::get<DefineActionResult>(r.value).replaced);
               });
}

void GazecastService::handleStartAction(
    Call<pb::StartActionRequest, pb::StartActionResponse>& call) {
  tickCall(call);
}

void GazecastService::handleAdvanceAction(
    Call<pb::AdvanceActionRequest, pb::AdvanceActionResponse>& call) {
  tickCall(call);
}

void GazecastService::handleStopAction(Call<pb::StopActionRequest, pb::StopActionResponse>& call) {
  tickCall(call);
}

}  // namespace gazecast::service
