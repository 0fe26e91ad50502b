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

const google::protobuf::ServiceDescriptor* const kGazecast =
    pb::WatchRequest::descriptor()->file()->FindServiceByName("Gazecast");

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
                AdminToken(options_.admin_token), options_.checkpoints, options_.step_runner) {
  serve(&GazecastService::handleCreateWorld);
  serve(&GazecastService::handleDeleteWorld);
  serve(&GazecastService::handleGetWorld);
  serve(&GazecastService::handleListWorlds);
  serve(&GazecastService::handleExportWorld);
  serve(&GazecastService::handleImportWorld);
  serve(&GazecastService::handleAddCharacter);
  serve(&GazecastService::handleUpdateProfile);
  serve(&GazecastService::handleSetControllers);
  serve(&GazecastService::handleRemoveCharacter);
  serve(&GazecastService::handlePushSnapshot);
  serve(&GazecastService::handleImmediate);
  serve(&GazecastService::handleMonitor);
  serve(&GazecastService::handlePurge);
  serve(&GazecastService::handleStartConversation);
  serve(&GazecastService::handleSetSpeaker);
  serve(&GazecastService::handleEndConversation);
  serve(&GazecastService::handleDefineAction);
  serve(&GazecastService::handleStartAction);
  serve(&GazecastService::handleAdvanceAction);
  serve(&GazecastService::handleStopAction);
  serve(&GazecastService::handleStep);
  serve(&GazecastService::handleUpdateWatch);
  MarkMethodRawCallback(
      methodIndex(pb::StreamSnapshotsRequest::descriptor()),
      new grpc::internal::CallbackClientStreamingHandler<grpc::ByteBuffer, grpc::ByteBuffer>(
          [this](grpc::CallbackServerContext* context, grpc::ByteBuffer* reply) {
            return handleStreamSnapshots(context, reply);
          }));
  MarkMethodRawCallback(
      methodIndex(pb::WatchRequest::descriptor()),
      new grpc::internal::CallbackServerStreamingHandler<grpc::ByteBuffer, grpc::ByteBuffer>(
          [this](grpc::CallbackServerContext* context, const grpc::ByteBuffer* request) {
            return handleWatch(context, request);
          }));
  // Every method served raw: one left to the generated synchronous stubs would abort().
  GPR_ASSERT(served_ + 2 == kGazecast->method_count());
}

int GazecastService::methodIndex(const google::protobuf::Descriptor* request_type) {
  for (int i = 0; i < kGazecast->method_count(); ++i) {
    if (kGazecast->method(i)->input_type() == request_type) return i;
  }
  GPR_ASSERT(false && "no method of gazecast.v1.Gazecast takes this request type");
  return -1;
}

template <typename Request, typename Response>
void GazecastService::serve(void (GazecastService::*handler)(Call<Request, Response>&)) {
  const int index = methodIndex(Request::descriptor());
  GPR_ASSERT(kGazecast->method(index)->output_type() == Response::descriptor());
  served_ += 1;
  MarkMethodRawCallback(
      index, new grpc::internal::CallbackUnaryHandler<grpc::ByteBuffer, grpc::ByteBuffer>(
                 [this, handler](grpc::CallbackServerContext* context,
                                 const grpc::ByteBuffer* request, grpc::ByteBuffer* reply) {
                   auto* call = new Call<Request, Response>(context, reply);
                   if (const Status parsed = parseMessage(*request, call->request); parsed.ok()) {
                     (this->*handler)(*call);
                   } else {
                     call->finish(parsed);
                   }
                   return call;
                 }));
}

std::optional<Profile> GazecastService::preset(const std::string& name) const {
  return convert::namedPreset(name, options_.presets);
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
void GazecastService::onWorld(UnaryCall& call, const std::string& world_id, Work work,
                              bool is_request) {
  auto found = registry_.authorize(call.context(), world_id);
  if (auto* status = std::get_if<Status>(&found)) {
    call.finish(*status);
    return;
  }
  auto world = std::get<HostedWorld>(std::move(found));
  auto open = std::make_shared<OpenCalls::Scope>(registry_.openCalls());
  world.host->post([this, world, &call, is_request, work = std::move(work), open]() mutable {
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
    call.finish(status);
    open->leave();
  });
}

template <typename C, typename Answer>
void GazecastService::applyCommand(UnaryCall& call, const std::string& world_id,
                                   std::variant<C, gazecast::Status> command, Answer answer,
                                   bool is_request) {
  onWorld(
      call, world_id,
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
  HostedWorld world = std::get<HostedWorld>(std::move(created));
  if (!options_.actions.empty()) {
    // R33: --actions-dir's templates, defined before any call reaches the world (its strand
    // runs work in order). They were checked when the server loaded them.
    world.host->post([host = world.host, &actions = options_.actions] {
      for (const ActionTemplate& action : actions)
        (void)host->world().apply(cmd::DefineAction{action});
    });
  }
  return std::pair(std::move(token), std::move(world));
}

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

void GazecastService::handleAddCharacter(
    Call<pb::AddCharacterRequest, pb::AddCharacterResponse>& call) {
  const auto& request = call.request;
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

grpc::ServerReadReactor<grpc::ByteBuffer>* GazecastService::handleStreamSnapshots(
    grpc::CallbackServerContext* context, grpc::ByteBuffer* reply) {
  using RefusedStream = Refused<grpc::ServerReadReactor<grpc::ByteBuffer>>;
  // The world comes from metadata here, as the stream's messages may not be read yet.
  const std::string world_id = routedWorld(context);
  if (world_id.empty()) {
    return new RefusedStream(invalid("StreamSnapshots needs 'x-gazecast-world' metadata"));
  }
  auto found = registry_.authorize(context, world_id);
  if (auto* status = std::get_if<Status>(&found)) return new RefusedStream(*status);
  return SnapshotStream::start(std::get<HostedWorld>(found).host, reply, registry_.openCalls(),
                               registry_.clientStreams());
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

grpc::ServerWriteReactor<grpc::ByteBuffer>* GazecastService::handleWatch(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* raw) {
  using RefusedWatch = Refused<grpc::ServerWriteReactor<grpc::ByteBuffer>>;
  pb::WatchRequest request;
  if (Status parsed = parseMessage(*raw, request); !parsed.ok()) return new RefusedWatch(parsed);
  auto found = registry_.authorize(context, request.world_id());
  if (auto* status = std::get_if<Status>(&found)) return new RefusedWatch(*status);
  if (!(request.rate_hz() >= 0.0 && request.rate_hz() <= 1000.0)) {
    return new RefusedWatch(invalid("rate_hz must be in [0, 1000]"));
  }
  if (!pb::FrameEncoding_IsValid(request.encoding())) {
    return new RefusedWatch(invalid("encoding " + std::to_string(request.encoding()) +
                                    " is not a FrameEncoding (FULL, COMPACT)"));
  }
  std::optional<AreaOfInterest> area;
  if (request.has_area()) {
    auto checked = areaOf(request.area(), "area");
    if (auto* status = std::get_if<Status>(&checked)) return new RefusedWatch(*status);
    area = std::get<AreaOfInterest>(std::move(checked));
  }
  if (Status budget = checkBudget(request.max_bytes_per_s(), "max_bytes_per_s"); !budget.ok()) {
    return new RefusedWatch(budget);
  }
  const auto& world = std::get<HostedWorld>(found);
  return WatchStream::start(world.host, world.fanout, request, std::move(area),
                            options_.max_event_backlog, registry_.openCalls());
}

void GazecastService::handleUpdateWatch(
    Call<pb::UpdateWatchRequest, pb::UpdateWatchResponse>& call) {
  const pb::UpdateWatchRequest& request = call.request;
  std::optional<AreaOfInterest> area;
  if (request.has_area()) {
    auto checked = areaOf(request.area(), "area");
    if (auto* status = std::get_if<Status>(&checked)) return call.finish(*status);
    area = std::get<AreaOfInterest>(std::move(checked));
  }
  std::optional<double> budget;
  if (request.has_max_bytes_per_s()) {
    if (Status checked = checkBudget(request.max_bytes_per_s(), "max_bytes_per_s"); !checked.ok()) {
      return call.finish(checked);
    }
    budget = request.max_bytes_per_s();
  }
  onWorld(call, request.world_id(), [&call, area, budget](const HostedWorld& world) {
    const std::string& id = call.request.watch_id();
    WatchSink* watch = world.fanout->findWatcher(id);
    if (watch == nullptr) {
      return Status(StatusCode::NOT_FOUND,
                    "watch_id: no watch '" + id + "' on world '" + world.host->id() + "'");
    }
    if (area) {
      if (Status missing = checkCentre(*area, world.host->world(), world.host->id());
          !missing.ok()) {
        return missing;
      }
    }
    watch->update(area, budget);
    return Status::OK;
  });
}

}  // namespace gazecast::service
