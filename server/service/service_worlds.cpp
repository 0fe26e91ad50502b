// GazecastService, the worlds: create, export, import, delete, get, list, and Step.

#include "service_calls.hpp"

#include "checkpoint.hpp"
#include "log.hpp"
#include "tick_wire.hpp"

#include <algorithm>
#include <atomic>

namespace gazecast::service {
namespace {

using grpc::Status;
using grpc::StatusCode;

constexpr std::uint32_t kMaxStepTicks = 100000;

}  // namespace

void GazecastService::handleCreateWorld(
    Call<pb::CreateWorldRequest, pb::CreateWorldResponse>& call) {
  if (!registry_.admin().open() && !registry_.admin().carriedBy(call.context())) {
    call.finish(Status(StatusCode::PERMISSION_DENIED, "creating a world needs the admin token"));
    return;
  }
  if (auto status = misrouted(call.context(), call.request.world_id())) {
    call.finish(*status);
    return;
  }
  auto created = createWorld(call.request);
  if (auto* refused = std::get_if<Status>(&created)) {
    call.finish(*refused);
    return;
  }
  const auto& [token, world] = std::get<std::pair<std::string, HostedWorld>>(created);
  call.response.set_access_token(token);
  world.host->post([this, hosted = world, &call] {
    *call.response.mutable_world() = info(hosted);
    call.finish(Status::OK);
  });
}

void GazecastService::handleExportWorld(
    Call<pb::ExportWorldRequest, pb::ExportWorldResponse>& call) {
  if (!registry_.admin().open() && !registry_.admin().carriedBy(call.context())) {
    call.finish(Status(StatusCode::PERMISSION_DENIED, "exporting a world needs the admin token"));
    return;
  }
  onWorld(call, call.request.world_id(), [this, &call](const HostedWorld& world) {
    call.response.set_checkpoint(world.host->checkpoint());
    *call.response.mutable_world() = info(world);
    return Status::OK;
  });
}

void GazecastService::handleImportWorld(
    Call<pb::ImportWorldRequest, pb::ImportWorldResponse>& call) {
  if (!registry_.admin().open() && !registry_.admin().carriedBy(call.context())) {
    call.finish(Status(StatusCode::PERMISSION_DENIED, "importing a world needs the admin token"));
    return;
  }
  // Behind a router the world must land where its calls are routed.
  const auto decoded = decodeCheckpoint(call.request.checkpoint());
  if (const auto* c = std::get_if<Checkpoint>(&decoded)) {
    if (auto status = misrouted(call.context(), c->world_id)) {
      call.finish(*status);
      return;
    }
  }
  auto adopted = registry_.adopt(call.request.checkpoint());
  if (auto* refused = std::get_if<Status>(&adopted)) {
    call.finish(Status(refused->error_code(), "checkpoint: " + refused->error_message()));
    return;
  }
  const HostedWorld world = std::get<HostedWorld>(adopted);
  call.response.set_access_token(world.host->token());
  log::info("world imported", {{"world", world.host->id()}});
  world.host->post([this, world, &call] {
    *call.response.mutable_world() = info(world);
    call.finish(Status::OK);
  });
}

void GazecastService::handleDeleteWorld(
    Call<pb::DeleteWorldRequest, pb::DeleteWorldResponse>& call) {
  onWorld(call, call.request.world_id(), [this](const HostedWorld& world) {
    world.host->close(Reason::kWorldDeleted);
    registry_.erase(world.host->id());
    log::info("world deleted", {{"world", world.host->id()}});
    return Status::OK;
  });
}

void GazecastService::handleGetWorld(Call<pb::GetWorldRequest, pb::GetWorldResponse>& call) {
  onWorld(call, call.request.world_id(), [this, &call](const HostedWorld& w) {
    pb::GetWorldResponse& response = call.response;
    *response.mutable_world() = info(w);
    const World& world = w.host->world();
    for (const auto& id : world.characterIds()) response.add_character_ids(id);
    if (!call.request.include_state()) return Status::OK;
    for (const auto& id : world.objectIds()) {
      convert::toProto(*world.findObject(id), response.add_objects());
    }
    for (const auto& id : world.characterIds()) {
      auto* c = response.add_characters();
      c->set_character_id(id);
      convert::toProto(*world.findBody(id), c->mutable_body());
      convert::toProto(*world.findProfile(id), c->mutable_profile());
      for (const auto& object : world.awareness(id)) c->add_aware_of(object);
      c->set_interest(world.findInterest(id).value_or(0.0));
      for (const auto& [name, value] : world.tags(id)) (*c->mutable_tags())[name] = value;
      // R36: what is tracked, and the tracked head's last pose (never the eye samples).
      convert::toProto(*world.findTracking(id), c->mutable_tracking());
      if (const TrackedPose* pose = world.findTrackedPose(id)) {
        convert::toProto(pose->head_position_m, c->mutable_tracked_head_position_m());
        convert::toProto(pose->head_orientation, c->mutable_tracked_head_orientation());
      }
    }
    for (const auto& conversation : world.conversations()) {
      auto* c = response.add_conversations();
      c->set_conversation_id(conversation.id);
      for (const auto& member : conversation.members) c->add_members(member);
      c->set_speaker(conversation.speaker);
    }
    for (const auto& action : world.actions()) {  // R33
      auto* a = response.add_actions();
      a->set_character_id(action.character);
      a->set_action_id(action.action);
      a->set_period(action.period);
      a->set_requester(action.requester);
    }
    for (const auto& name : world.actionNames()) response.add_action_names(name);
    return Status::OK;
  });
}

void GazecastService::handleListWorlds(Call<pb::ListWorldsRequest, pb::ListWorldsResponse>& call) {
  const std::vector<HostedWorld> visible = registry_.openedBy(call.context());
  if (visible.empty()) {
    call.finish(Status::OK);
    return;
  }
  // Each world's info is read on its own strand; the last one to answer finishes the call.
  struct Gathered {
    Mutex mutex;
    std::vector<pb::WorldInfo> infos GAZECAST_GUARDED_BY(mutex);
    std::atomic<std::size_t> remaining;
  };
  auto gathered = std::make_shared<Gathered>();
  gathered->remaining = visible.size();
  for (const auto& world : visible) {
    world.host->post([this, world, gathered, &call] {
      pb::WorldInfo one = info(world);
      {
        MutexLock lock(gathered->mutex);
        gathered->infos.push_back(std::move(one));
      }
      if (gathered->remaining.fetch_sub(1) != 1) return;
      MutexLock lock(gathered->mutex);
      std::sort(gathered->infos.begin(), gathered->infos.end(),
                [](const auto& a, const auto& b) { return a.world_id() < b.world_id(); });
      for (auto& i : gathered->infos) *call.response.add_worlds() = std::move(i);
      call.finish(Status::OK);
    });
  }
}

void GazecastService::handleStep(Call<pb::StepRequest, pb::StepResponse>& call) {
  const std::size_t max_reply_bytes = options_.max_reply_bytes - 1024;  // the reply's framing
  onWorld(call, call.request.world_id(), [&call, max_reply_bytes](const HostedWorld& world) {
    const pb::StepRequest& request = call.request;
    pb::StepResponse& response = call.response;
    WorldHost& host = *world.host;
    if (host.clock() != ClockMode::kStepped) {
      return Status(StatusCode::FAILED_PRECONDITION,
                    "world '" + host.id() + "' is REALTIME; Step needs a STEPPED world");
    }
    if (request.ticks() < 1 || request.ticks() > kMaxStepTicks) {
      return invalid("ticks must be in [1, " + std::to_string(kMaxStepTicks) + "]");
    }
    if (!request.return_frames()) {
      host.runTicks(request.ticks());
    } else {
      // Atomic: a reply too large to send leaves the world as it was, with the count that fits.
      Status too_large;
      host.tryTicks(request.ticks(), [&](const std::vector<StepResult>& results) {
        std::size_t bytes = 0, fitting = 0;
        for (const StepResult& r : results) {
          toProto(r, response.add_ticks());
          const std::size_t tick_bytes =
              response.ticks(response.ticks_size() - 1).ByteSizeLong() + 8;
          if (bytes + tick_bytes <= max_reply_bytes) fitting += 1;
          bytes += tick_bytes;
        }
        if (bytes <= max_reply_bytes) return true;
        response.clear_ticks();
        too_large = Status(StatusCode::RESOURCE_EXHAUSTED,
                           "the reply of " + std::to_string(results.size()) + " ticks would be " +
                               std::to_string(bytes) + " bytes, over the limit of " +
                               std::to_string(max_reply_bytes) + "; at most " +
                               std::to_string(fitting) + " ticks fit (the world did not advance)");
        return false;
      });
      if (!too_large.ok()) return too_large;
    }
    response.set_next_tick(host.world().nextTick());
    return Status::OK;
  });
}

}  // namespace gazecast::service
