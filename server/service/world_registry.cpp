#include "world_registry.hpp"

#include "checkpoint.hpp"
#include "log.hpp"

#include <future>
#include <regex>

namespace gazecast::service {

WorldRegistry::WorldRegistry(boost::asio::io_context& io, std::size_t max_worlds, HostLimits limits,
                             std::shared_ptr<Metrics> metrics, AdminToken admin,
                             CheckpointOptions checkpoints, std::shared_ptr<TaskRunner> runner)
    : io_(io),
      max_worlds_(max_worlds),
      limits_(limits),
      metrics_(std::move(metrics)),
      admin_(std::move(admin)),
      checkpoints_(std::move(checkpoints)),
      runner_(std::move(runner)) {}

std::variant<HostedWorld, grpc::Status> WorldRegistry::create(const std::string& id,
                                                              std::uint64_t seed, double tick_hz,
                                                              ClockMode clock,
                                                              const std::string& token,
                                                              std::optional<World> restored) {
  static const std::regex kId("[A-Za-z0-9._-]{1,64}");
  if (!std::regex_match(id, kId)) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "world_id must match [A-Za-z0-9._-]{1,64}");
  }
  HostDef def;
  def.id = id;
  def.token = token;
  def.world.seed = seed;
  def.world.tick_hz = tick_hz;
  def.world.limits = {limits_.max_characters, limits_.max_objects};
  def.clock = clock;
  def.max_requests_per_s = limits_.max_requests_per_s;
  def.checkpoint_dir = checkpoints_.dir;
  def.checkpoint_interval_s = checkpoints_.interval_s;
  def.runner = runner_;
  if (Status s = checkWorldDef(def.world); !s.ok()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, s.message());
  }
  HostedWorld world;
  {
    MutexLock lock(mutex_);
    if (worlds_.contains(id)) {
      return grpc::Status(grpc::StatusCode::ALREADY_EXISTS, "world '" + id + "' already exists");
    }
    if (worlds_.size() >= max_worlds_) {
      return grpc::Status(
          grpc::StatusCode::RESOURCE_EXHAUSTED,
          "the server holds its limit of " + std::to_string(max_worlds_) + " worlds");
    }
    // The host and its fan-out share one strand: the fan-out runs inside the host's ticks.
    Strand strand = boost::asio::make_strand(io_);
    world.fanout =
        std::make_shared<TickFanout>(strand, id, limits_.max_watchers, metrics_, runner_);
    world.host =
        std::make_shared<WorldHost>(strand, def, metrics_, world.fanout, std::move(restored));
    worlds_.emplace(id, world);
    metrics_->worlds += 1;
  }
  world.host->start();
  log::info("world created", {{"world", id},
                              {"clock", clock == ClockMode::kStepped ? "STEPPED" : "REALTIME"},
                              {"tick_hz", std::to_string(tick_hz)}});
  return world;
}

std::variant<HostedWorld, grpc::Status> WorldRegistry::adopt(std::string_view bytes) {
  auto decoded = decodeCheckpoint(bytes);
  if (auto* error = std::get_if<std::string>(&decoded)) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, *error);
  }
  Checkpoint& c = std::get<Checkpoint>(decoded);
  auto restored = World::restore(c.world);
  if (auto* error = std::get_if<Status>(&restored)) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, error->message());
  }
  World& world = std::get<World>(restored);
  const WorldDef def = world.def();
  return create(c.world_id, def.seed, def.tick_hz, c.clock, c.token, std::move(world));
}

std::vector<std::string> WorldRegistry::restoreAll() {
  std::vector<std::string> lines;
  if (checkpoints_.dir.empty()) return lines;
  for (auto& [path, read] : readCheckpointFiles(checkpoints_.dir)) {
    if (auto* error = std::get_if<1>(&read)) {
      lines.push_back(*error);
      continue;
    }
    auto adopted = adopt(std::get<0>(read));
    if (auto* refused = std::get_if<grpc::Status>(&adopted)) {
      lines.push_back("checkpoint '" + path.string() + "' refused: " + refused->error_message());
    } else {
      lines.push_back("world '" + std::get<HostedWorld>(adopted).host->id() + "' restored from '" +
                      path.string() + "'");
    }
  }
  return lines;
}

std::optional<HostedWorld> WorldRegistry::find(const std::string& id) const {
  MutexLock lock(mutex_);
  const auto it = worlds_.find(id);
  if (it == worlds_.end()) return std::nullopt;
  return it->second;
}

std::variant<HostedWorld, grpc::Status> WorldRegistry::authorize(
    const grpc::CallbackServerContext* context, const std::string& world_id) const {
  if (auto status = misrouted(context, world_id)) return *status;
  const auto token = bearerToken(context);
  if (!token) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "missing 'authorization: Bearer TOKEN' metadata");
  }
  auto world = find(world_id);
  if (!world)
    return grpc::Status(grpc::StatusCode::NOT_FOUND, "world '" + world_id + "' not found");
  if (!sameToken(*token, world->host->token()) && !admin_.carriedBy(context)) {
    return grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                        "the token does not open world '" + world_id + "'");
  }
  return *world;
}

std::vector<HostedWorld> WorldRegistry::openedBy(const grpc::CallbackServerContext* context) const {
  const auto token = bearerToken(context);
  const bool admin = admin_.carriedBy(context);
  std::vector<HostedWorld> out;
  MutexLock lock(mutex_);
  for (const auto& [id, world] : worlds_) {
    if (admin || (token && sameToken(*token, world.host->token()))) out.push_back(world);
  }
  return out;
}

void WorldRegistry::erase(const std::string& id) {
  MutexLock lock(mutex_);
  metrics_->worlds -= static_cast<std::int64_t>(worlds_.erase(id));
}

void WorldRegistry::closeAll() {
  std::map<std::string, HostedWorld> worlds;
  {
    MutexLock lock(mutex_);
    worlds = worlds_;
  }
  std::vector<std::future<void>> done;
  for (auto& [id, world] : worlds) {
    auto promise = std::make_shared<std::promise<void>>();
    done.push_back(promise->get_future());
    world.host->post([host = world.host, promise, keep = !checkpoints_.dir.empty()] {
      if (keep) {
        host->suspend();
      } else {
        host->close(Reason::kShutdown);
      }
      promise->set_value();
    });
  }
  for (auto& f : done) f.wait();
  client_streams_.endAll(
      grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
}

}  // namespace gazecast::service
