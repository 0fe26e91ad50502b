// GazecastService: its methods served raw, its start-up world, and what every handler
// shares. The handlers are in files by job: service_worlds.cpp (worlds and Step),
// service_requests.cpp (characters, snapshots, requests, conversations, actions) and
// service_watch.cpp (the two streams and UpdateWatch).

#include "service_calls.hpp"

namespace gazecast::service {
namespace {

using grpc::Status;
using grpc::StatusCode;

const google::protobuf::ServiceDescriptor* const kGazecast =
    pb::WatchRequest::descriptor()->file()->FindServiceByName("Gazecast");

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
}  // namespace gazecast::service
