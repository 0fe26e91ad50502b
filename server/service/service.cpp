#include "service.hpp"

#include "checkpoint.hpp"
#include "convert.hpp"
#include "log.hpp"
#include "snapshot_stream.hpp"
#include "tick_wire.hpp"
#include "watch_stream.hpp"

#include <algorithm>
#include <atomic>

namespace gazecast::service {
namespace {

using grpc::Status;
using grpc::StatusCode;

constexpr std::uint32_t kMaxStepTicks = 100000;

Status invalid(const std::string& message) { return {StatusCode::INVALID_ARGUMENT, message}; }

template <typename Reactor>
struct Refused final : Reactor {
  explicit Refused(const Status& status) { this->Finish(status); }
  void OnDone() override { delete this; }
};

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

GazecastService::GazecastService(boost::asio::io_context& io, ServiceOptions options)
    : options_(std::move(options)),
      registry_(io, options_.max_worlds, options_.host, options_.metrics,
                AdminToken(options_.admin_token), options_.checkpoints) {}

std::optional<Profile> GazecastService::preset(const std::string& name) const {
  if (const auto it = options_.presets.find(name); it != options_.presets.end()) return it->second;
  return presetProfile(name.empty() ? "default" : name);
}

// On the world's strand.
pb::WorldInfo GazecastService::info(const HostedWorld& world) const {
  const WorldHost& host = *world.host;
  const HostInfo now = host.info();
  pb::WorldInfo out;
  out.set_world_id(host.id());
  out.set_seed(host.worldDef().seed);
  out.set_tick_hz(host.worldDef().tick_hz);
  out.set_clock(host.clock() == ClockMode::kStepped ? pb::CLOCK_MODE_STEPPED
                                                    : pb::CLOCK_MODE_REALTIME);
  out.set_next_tick(now.next_tick);
  out.set_character_count(static_cast<std::uint32_t>(now.characters));
  out.set_object_count(static_cast<std::uint32_t>(now.objects));
  out.set_watcher_count(static_cast<std::uint32_t>(world.fanout->watcherCount()));
  out.set_late_ticks(now.late_ticks);
  return out;
}

template <typename Work>
grpc::ServerUnaryReactor* GazecastService::onWorld(grpc::CallbackServerContext* context,
                                                   const std::string& world_id, Work work,
                                                   bool is_request) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  auto found = registry_.authorize(context, world_id);
  if (auto* status = std::get_if<Status>(&found)) {
    reactor->Finish(*status);
    return reactor;
  }
  auto world = std::get<HostedWorld>(std::move(found));
  auto call = std::make_shared<OpenCalls::Scope>(registry_.openCalls());
  world.host->post([this, world, reactor, is_request, work = std::move(work), call]() mutable {
    WorldHost& host = *world.host;
    Status status;
    if (host.closed()) {
      status = Status(StatusCode::UNAVAILABLE, "world '" + host.id() + "' is closed");
    } else if (!host.admitRequest()) {
      status = Status(StatusCode::RESOURCE_EXHAUSTED,
                      "world '" + host.id() + "' is over its limit of " +
                          std::to_string(static_cast<long>(options_.host.max_requests_per_s)) +
                          " calls per second");
    } else {
      status = work(world);
      if (is_request && !status.ok()) host.metrics().requests_invalid += 1;
    }
    reactor->Finish(std::move(status));
    call->leave();
  });
  return reactor;
}

template <typename C, typename Answer>
grpc::ServerUnaryReactor* GazecastService::applyCommand(grpc::CallbackServerContext* context,
                                                        const std::string& world_id,
                                                        std::variant<C, gazecast::Status> command,
                                                        Answer answer, bool is_request) {
  return onWorld(
      context, world_id,
      [command = std::move(command), answer = std::move(answer)](const HostedWorld& world) {
        if (const auto* refused = std::get_if<gazecast::Status>(&command))
          return convert::toGrpc(*refused);
        const CommandResult result = world.host->world().apply(std::get<C>(command));
        if (!result.status.ok()) return convert::toGrpc(result.status);
        answer(result, *world.host);
        return Status::OK;
      },
      is_request);
}

std::variant<std::pair<std::string, HostedWorld>, grpc::Status> GazecastService::createWorld(
    const pb::CreateWorldRequest& request, const std::string& fixed_token) {
  if (!pb::ClockMode_IsValid(request.clock())) {
    return Status(StatusCode::INVALID_ARGUMENT,
                  "clock: " + std::to_string(request.clock()) +
                      " is not a ClockMode (CLOCK_MODE_REALTIME, CLOCK_MODE_STEPPED)");
  }
  const double tick_hz = request.tick_hz() == 0.0 ? 60.0 : request.tick_hz();
  const ClockMode clock =
      request.clock() == pb::CLOCK_MODE_STEPPED ? ClockMode::kStepped : ClockMode::kRealtime;
  std::string token = fixed_token.empty() ? newToken() : fixed_token;
  auto created = registry_.create(request.world_id(), request.seed(), tick_hz, clock, token);
  if (auto* refused = std::get_if<Status>(&created)) return *refused;
  return std::pair(std::move(token), std::get<HostedWorld>(std::move(created)));
}

grpc::ServerUnaryReactor* GazecastService::CreateWorld(grpc::CallbackServerContext* context,
                                                       const pb::CreateWorldRequest* request,
                                                       pb::CreateWorldResponse* response) {
  auto* reactor = context->DefaultReactor();
  if (!registry_.admin().open() && !registry_.admin().carriedBy(context)) {
    reactor->Finish(
        Status(StatusCode::PERMISSION_DENIED, "creating a world needs the admin token"));
    return reactor;
  }
  if (auto status = misrouted(context, request->world_id())) {
    reactor->Finish(*status);
    return reactor;
  }
  auto created = createWorld(*request);
  if (auto* refused = std::get_if<Status>(&created)) {
    reactor->Finish(*refused);
    return reactor;
  }
  const auto& [token, world] = std::get<std::pair<std::string, HostedWorld>>(created);
  response->set_access_token(token);
  world.host->post([this, hosted = world, reactor, response] {
    *response->mutable_world() = info(hosted);
    reactor->Finish(Status::OK);
  });
  return reactor;
}

grpc::ServerUnaryReactor* GazecastService::ExportWorld(grpc::CallbackServerContext* context,
                                                       const pb::ExportWorldRequest* request,
                                                       pb::ExportWorldResponse* response) {
  if (!registry_.admin().open() && !registry_.admin().carriedBy(context)) {
    auto* reactor = context->DefaultReactor();
    reactor->Finish(
        Status(StatusCode::PERMISSION_DENIED, "exporting a world needs the admin token"));
    return reactor;
  }
  return onWorld(context, request->world_id(), [this, response](const HostedWorld& world) {
    response->set_checkpoint(world.host->checkpoint());
    *response->mutable_world() = info(world);
    return Status::OK;
  });
}

grpc::ServerUnaryReactor* GazecastService::ImportWorld(grpc::CallbackServerContext* context,
                                                       const pb::ImportWorldRequest* request,
                                                       pb::ImportWorldResponse* response) {
  auto* reactor = context->DefaultReactor();
  if (!registry_.admin().open() && !registry_.admin().carriedBy(context)) {
    reactor->Finish(
        Status(StatusCode::PERMISSION_DENIED, "importing a world needs the admin token"));
    return reactor;
  }
  // Behind a router the world must land where its calls are routed.
  const auto decoded = decodeCheckpoint(request->checkpoint());
  if (const auto* c = std::get_if<Checkpoint>(&decoded)) {
    if (auto status = misrouted(context, c->world_id)) {
      reactor->Finish(*status);
      return reactor;
    }
  }
  auto adopted = registry_.adopt(request->checkpoint());
  if (auto* refused = std::get_if<Status>(&adopted)) {
    reactor->Finish(Status(refused->error_code(), "checkpoint: " + refused->error_message()));
    return reactor;
  }
  const HostedWorld world = std::get<HostedWorld>(adopted);
  response->set_access_token(world.host->token());
  world.host->post([this, world, reactor, response] {
    *response->mutable_world() = info(world);
    reactor->Finish(Status::OK);
  });
  log::info("world imported", {{"world", world.host->id()}});
  return reactor;
}

grpc::ServerUnaryReactor* GazecastService::DeleteWorld(grpc::CallbackServerContext* context,
                                                       const pb::DeleteWorldRequest* request,
                                                       pb::DeleteWorldResponse*) {
  return onWorld(context, request->world_id(), [this](const HostedWorld& world) {
    world.host->close(Reason::kWorldDeleted);
    registry_.erase(world.host->id());
    log::info("world deleted", {{"world", world.host->id()}});
    return Status::OK;
  });
}

grpc::ServerUnaryReactor* GazecastService::GetWorld(grpc::CallbackServerContext* context,
                                                    const pb::GetWorldRequest* request,
                                                    pb::GetWorldResponse* response) {
  return onWorld(context, request->world_id(), [this, request, response](const HostedWorld& w) {
    *response->mutable_world() = info(w);
    const World& world = w.host->world();
    for (const auto& id : world.characterIds()) response->add_character_ids(id);
    if (!request->include_state()) return Status::OK;
    for (const auto& id : world.objectIds()) {
      convert::toProto(*world.findObject(id), response->add_objects());
    }
    for (const auto& id : world.characterIds()) {
      auto* c = response->add_characters();
      c->set_character_id(id);
      convert::toProto(*world.findBody(id), c->mutable_body());
      convert::toProto(*world.findProfile(id), c->mutable_profile());
      for (const auto& object : world.awareness(id)) c->add_aware_of(object);
    }
    return Status::OK;
  });
}

grpc::ServerUnaryReactor* GazecastService::ListWorlds(grpc::CallbackServerContext* context,
                                                      const pb::ListWorldsRequest*,
                                                      pb::ListWorldsResponse* response) {
  auto* reactor = context->DefaultReactor();
  const std::vector<HostedWorld> visible = registry_.openedBy(context);
  if (visible.empty()) {
    reactor->Finish(Status::OK);
    return reactor;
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
    world.host->post([this, world, gathered, reactor, response] {
      pb::WorldInfo one = info(world);
      {
        MutexLock lock(gathered->mutex);
        gathered->infos.push_back(std::move(one));
      }
      if (gathered->remaining.fetch_sub(1) != 1) return;
      MutexLock lock(gathered->mutex);
      std::sort(gathered->infos.begin(), gathered->infos.end(),
                [](const auto& a, const auto& b) { return a.world_id() < b.world_id(); });
      for (auto& i : gathered->infos) *response->add_worlds() = std::move(i);
      reactor->Finish(Status::OK);
    });
  }
  return reactor;
}

grpc::ServerUnaryReactor* GazecastService::AddCharacter(grpc::CallbackServerContext* context,
                                                        const pb::AddCharacterRequest* request,
                                                        pb::AddCharacterResponse*) {
  const auto base = preset(request->preset());
  auto command = base ? convert::toCommand(*request, *base)
                      : gazecast::Status::invalid("preset '" + request->preset() + "' is unknown");
  return applyCommand(context, request->world_id(), std::move(command),
                      [](const CommandResult&, WorldHost&) {});
}

grpc::ServerUnaryReactor* GazecastService::UpdateProfile(grpc::CallbackServerContext* context,
                                                         const pb::UpdateProfileRequest* request,
                                                         pb::UpdateProfileResponse* response) {
  std::optional<Profile> base;  // "" keeps the current profile as the base
  if (!request->preset().empty()) base = preset(request->preset());
  auto command = request->preset().empty() || base
                     ? convert::toCommand(*request, base)
                     : gazecast::Status::invalid("preset '" + request->preset() + "' is unknown");
  return applyCommand(context, request->world_id(), std::move(command),
                      [response](const CommandResult& r, WorldHost&) {
                        convert::toProto(std::get<Profile>(r.value), response->mutable_profile());
                      });
}

grpc::ServerUnaryReactor* GazecastService::SetControllers(grpc::CallbackServerContext* context,
                                                          const pb::SetControllersRequest* request,
                                                          pb::SetControllersResponse*) {
  return applyCommand(context, request->world_id(), convert::toCommand(*request),
                      [](const CommandResult&, WorldHost&) {});
}

grpc::ServerUnaryReactor* GazecastService::RemoveCharacter(
    grpc::CallbackServerContext* context, const pb::RemoveCharacterRequest* request,
    pb::RemoveCharacterResponse*) {
  return applyCommand(context, request->world_id(), convert::toCommand(*request),
                      [](const CommandResult&, WorldHost&) {});
}

grpc::ServerUnaryReactor* GazecastService::PushSnapshot(grpc::CallbackServerContext* context,
                                                        const pb::PushSnapshotRequest* request,
                                                        pb::PushSnapshotResponse* response) {
  return applyCommand(context, request->world_id(), convert::toCommand(*request),
                      [response](const CommandResult& r, WorldHost&) {
                        const auto& applied = std::get<SnapshotResult>(r.value);
                        response->set_applies_at_tick(r.tick);
                        response->set_upserted(applied.upserted);
                        response->set_removed(applied.removed);
                      });
}

grpc::ServerReadReactor<pb::StreamSnapshotsRequest>* GazecastService::StreamSnapshots(
    grpc::CallbackServerContext* context, pb::StreamSnapshotsResponse* response) {
  // The world comes from metadata here, as the stream's messages may not be read yet.
  const std::string world_id = routedWorld(context);
  if (world_id.empty()) {
    return new Refused<grpc::ServerReadReactor<pb::StreamSnapshotsRequest>>(
        invalid("StreamSnapshots needs 'x-gazecast-world' metadata"));
  }
  auto found = registry_.authorize(context, world_id);
  if (auto* status = std::get_if<Status>(&found)) {
    return new Refused<grpc::ServerReadReactor<pb::StreamSnapshotsRequest>>(*status);
  }
  return SnapshotStream::start(std::get<HostedWorld>(found).host, response, registry_.openCalls(),
                               registry_.clientStreams());
}

// R3, R9: the reply says at once ACCEPTED, LOCK_BUSY or REJECTED.
template <typename Request, typename Response>
grpc::ServerUnaryReactor* GazecastService::submit(grpc::CallbackServerContext* context,
                                                  const Request* request, Response* response) {
  return applyCommand(
      context, request->world_id(), convert::toCommand(*request),
      [request, response](const CommandResult& r, WorldHost& host) {
        const auto& outcome = std::get<SubmitOutcome>(r.value);
        countOutcome(outcome, host.metrics());
        convert::toProto(outcome, request->request_id(), r.tick, response->mutable_outcome());
      },
      /*is_request=*/true);
}

grpc::ServerUnaryReactor* GazecastService::Immediate(grpc::CallbackServerContext* context,
                                                     const pb::ImmediateRequest* request,
                                                     pb::ImmediateResponse* response) {
  return submit(context, request, response);
}

grpc::ServerUnaryReactor* GazecastService::Monitor(grpc::CallbackServerContext* context,
                                                   const pb::MonitorRequest* request,
                                                   pb::MonitorResponse* response) {
  return submit(context, request, response);
}

grpc::ServerUnaryReactor* GazecastService::Purge(grpc::CallbackServerContext* context,
                                                 const pb::PurgeRequest* request,
                                                 pb::PurgeResponse* response) {
  return applyCommand(
      context, request->world_id(), convert::toCommand(*request),
      [response](const CommandResult& r, WorldHost&) {
        response->set_removed(static_cast<std::uint32_t>(std::get<PurgeResult>(r.value).removed));
      });
}

grpc::ServerUnaryReactor* GazecastService::Step(grpc::CallbackServerContext* context,
                                                const pb::StepRequest* request,
                                                pb::StepResponse* response) {
  const std::size_t max_reply_bytes = options_.max_reply_bytes - 1024;  // the reply's framing
  return onWorld(
      context, request->world_id(), [request, response, max_reply_bytes](const HostedWorld& world) {
        WorldHost& host = *world.host;
        if (host.clock() != ClockMode::kStepped) {
          return Status(StatusCode::FAILED_PRECONDITION,
                        "world '" + host.id() + "' is REALTIME; Step needs a STEPPED world");
        }
        if (request->ticks() < 1 || request->ticks() > kMaxStepTicks) {
          return invalid("ticks must be in [1, " + std::to_string(kMaxStepTicks) + "]");
        }
        if (!request->return_frames()) {
          host.runTicks(request->ticks());
        } else {
          // Atomic: a reply too large to send leaves the world as it was, with the count that fits.
          Status too_large;
          host.tryTicks(request->ticks(), [&](const std::vector<StepResult>& results) {
            std::size_t bytes = 0, fitting = 0;
            for (const StepResult& r : results) {
              toProto(r, response->add_ticks());
              const std::size_t tick_bytes =
                  response->ticks(response->ticks_size() - 1).ByteSizeLong() + 8;
              if (bytes + tick_bytes <= max_reply_bytes) fitting += 1;
              bytes += tick_bytes;
            }
            if (bytes <= max_reply_bytes) return true;
            response->clear_ticks();
            too_large =
                Status(StatusCode::RESOURCE_EXHAUSTED,
                       "the reply of " + std::to_string(results.size()) + " ticks would be " +
                           std::to_string(bytes) + " bytes, over the limit of " +
                           std::to_string(max_reply_bytes) + "; at most " +
                           std::to_string(fitting) + " ticks fit (the world did not advance)");
            return false;
          });
          if (!too_large.ok()) return too_large;
        }
        response->set_next_tick(host.world().nextTick());
        return Status::OK;
      });
}

grpc::ServerWriteReactor<grpc::ByteBuffer>* GazecastService::Watch(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* raw) {
  using RefusedWatch = Refused<grpc::ServerWriteReactor<grpc::ByteBuffer>>;
  pb::WatchRequest request;
  {
    std::vector<grpc::Slice> slices;
    std::string bytes;
    if (raw->Dump(&slices).ok()) {
      for (const auto& slice : slices)
        bytes.append(reinterpret_cast<const char*>(slice.begin()), slice.size());
    }
    if (!request.ParseFromString(bytes)) return new RefusedWatch(invalid("malformed WatchRequest"));
  }
  auto found = registry_.authorize(context, request.world_id());
  if (auto* status = std::get_if<Status>(&found)) return new RefusedWatch(*status);
  if (!(request.rate_hz() >= 0.0 && request.rate_hz() <= 1000.0)) {
    return new RefusedWatch(invalid("rate_hz must be in [0, 1000]"));
  }
  const auto& world = std::get<HostedWorld>(found);
  return WatchStream::start(world.host, world.fanout, request, options_.max_event_backlog,
                            registry_.openCalls());
}

}  // namespace gazecast::service
