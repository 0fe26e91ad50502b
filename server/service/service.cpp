#include "service.hpp"

#include "convert.hpp"
#include "log.hpp"

#include <future>
#include <random>
#include <regex>
#include <set>
#include <unordered_set>

namespace gazecast::service {
namespace {

using grpc::Status;
using grpc::StatusCode;

constexpr std::uint32_t kMaxStepTicks = 100000;

Status invalid(const std::string& message) { return {StatusCode::INVALID_ARGUMENT, message}; }
Status notFound(const std::string& message) { return {StatusCode::NOT_FOUND, message}; }

std::string newToken() {
  std::random_device entropy;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (int i = 0; i < 32; ++i) token += kHex[entropy() % 16];
  return token;
}

// Compares without an early exit, so the time taken says nothing about the token.
bool sameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

std::optional<std::string> bearerToken(const grpc::CallbackServerContext* context) {
  const auto& metadata = context->client_metadata();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) return std::nullopt;
  const std::string value(it->second.data(), it->second.size());
  constexpr std::string_view kBearer = "Bearer ";
  if (value.rfind(kBearer, 0) != 0) return std::string{};
  return value.substr(kBearer.size());
}

Status characterNotFound(const World& world, const std::string& id) {
  if (world.findBody(id) == nullptr) return notFound("character '" + id + "' not found");
  return Status::OK;
}

void fillOutcome(const SubmitOutcome& outcome, const std::string& request_id, std::int64_t tick,
                 Metrics& metrics, pb::RequestOutcome* out) {
  out->set_request_id(request_id);
  out->set_tick(tick);
  switch (outcome.kind) {
    case EventKind::kAccepted:
      out->set_outcome(pb::OUTCOME_ACCEPTED);
      metrics.requests_accepted += 1;
      break;
    case EventKind::kLockBusy:
      metrics.requests_lock_busy += 1;
      out->set_outcome(pb::OUTCOME_LOCK_BUSY);
      out->set_holder_request_id(outcome.holder);
      out->set_holder_requester(outcome.holder_requester);
      break;
    default:
      metrics.requests_rejected += 1;
      out->set_outcome(pb::OUTCOME_REJECTED);
      out->set_reason(convert::toProto(outcome.reason));
      break;
  }
}

void fillTick(const TickData& data, pb::WorldTick* out) {
  out->set_tick(data.tick);
  out->set_t_s(data.t_s);
  *out->mutable_frames() = data.frames.frames();
  for (const auto& a : data.awareness) *out->add_awareness() = a;
  for (const auto& e : data.events) *out->add_events() = e;
}

// ---- Watch ---------------------------------------------------------------------------

// One Watch stream. The host delivers ticks on its strand; gRPC calls OnWriteDone on its own
// threads; a recursive mutex orders both (a reaction may run inline in StartWrite).
// Protobuf wire helpers for assembling a WatchResponse from shared parts.
void appendVarint(std::string& out, std::uint64_t value) {
  while (value >= 0x80) {
    out.push_back(static_cast<char>((value & 0x7F) | 0x80));
    value >>= 7;
  }
  out.push_back(static_cast<char>(value));
}

grpc::Slice sharedSlice(const std::shared_ptr<const std::string>& bytes) {
  auto* keep = new std::shared_ptr<const std::string>(bytes);
  return grpc::Slice(
      const_cast<char*>((*keep)->data()), (*keep)->size(),
      [](void* user) { delete static_cast<std::shared_ptr<const std::string>*>(user); }, keep);
}

class WatchStream final : public grpc::ServerWriteReactor<grpc::ByteBuffer>,
                          public WatchSink,
                          public std::enable_shared_from_this<WatchStream> {
 public:
  WatchStream(std::shared_ptr<WorldHost> host, const pb::WatchRequest& request,
              std::size_t max_backlog, OpenCalls& open_calls)
      : open_calls_(open_calls),
        host_(std::move(host)),
        characters_(request.character_ids().begin(), request.character_ids().end()),
        requesters_(request.requesters().begin(), request.requesters().end()),
        max_backlog_(max_backlog) {
    open_calls_.enter();
    if (request.rate_hz() > 0.0) {
      ticks_per_message_ = std::max<std::int64_t>(
          1, static_cast<std::int64_t>(std::ceil(host_->tickHz() / request.rate_hz() - 1e-9)));
    }
  }

  // The reactor keeps itself alive until OnDone.
  void hold(std::shared_ptr<WatchStream> self) { self_ = std::move(self); }

  void deliver(const TickPtr& tick) override {
    std::lock_guard lock(mutex_);
    if (done_ || finishing_) return;
    latest_ = tick;
    for (const auto& e : tick->events) {
      if (requesters_.contains(e.requester())) pending_events_.push_back(e);
    }
    for (const auto& a : tick->awareness) {
      if (watches(a.character_id())) pending_awareness_.push_back(a);
    }
    if (pending_events_.size() + pending_awareness_.size() > max_backlog_) {
      // Events are never dropped silently: end the stream; the client can watch again.
      finishLocked(Status(StatusCode::RESOURCE_EXHAUSTED,
                          "watcher fell behind by more than " + std::to_string(max_backlog_) +
                              " events; watch again to resume from the current state"));
      return;
    }
    writeLocked();
  }

  void end(Status status) override {
    std::lock_guard lock(mutex_);
    end_status_ = std::move(status);
    writeLocked();
  }

  void OnWriteDone(bool ok) override {
    std::lock_guard lock(mutex_);
    in_flight_ = false;
    if (!ok) {
      finishLocked(Status(StatusCode::CANCELLED, "stream closed"));
      return;
    }
    writeLocked();
  }

  void OnCancel() override {
    std::lock_guard lock(mutex_);
    finishLocked(Status::CANCELLED);
  }

  void OnDone() override {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    host_->post([host = host_, self = shared_from_this()] { host->removeWatcher(self.get()); });
    open_calls_.leave();
    self_.reset();
  }

 private:
  bool watches(const std::string& character) const {
    return characters_.empty() || characters_.contains(character);
  }

  void finishLocked(Status status) {
    if (finishing_) return;
    finishing_ = true;
    if (status.error_code() == StatusCode::RESOURCE_EXHAUSTED) {
      log::warn("watcher ended", {{"world", host_->id()}, {"status", status.error_message()}});
    }
    Finish(std::move(status));
  }

  // Writes the newest frames with every pending event, when no write is in flight and the
  // watcher's rate allows; a slow reader thus skips frames but never queues them.
  void writeLocked() {
    if (in_flight_ || finishing_ || done_) return;
    if (!latest_) {
      if (end_status_) finishLocked(*end_status_);
      return;
    }
    const bool fresh = latest_->tick != last_sent_tick_;
    const bool due =
        fresh && (last_sent_tick_ < 0 || latest_->tick - last_sent_tick_ >= ticks_per_message_);
    const bool flush_for_end = end_status_ && (fresh || !pending_events_.empty());
    if (!due && !flush_for_end) {
      if (end_status_) finishLocked(*end_status_);
      return;
    }
    // WatchResponse { tick = WorldTick { frames, tick, t_s, awareness, events }, skipped,
    // initial }: the frames of a watcher of every character are the tick's shared bytes.
    std::shared_ptr<const std::string> frames;
    std::size_t frame_count = 0;
    if (characters_.empty()) {
      frames = latest_->frames_wire;
      frame_count = static_cast<std::size_t>(latest_->frames.frames_size());
    } else {
      const auto subset = latest_->framesOf(characters_);
      frames = subset.wire;
      frame_count = subset.count;
    }
    pb::WorldTick rest;
    rest.set_tick(latest_->tick);
    rest.set_t_s(latest_->t_s);
    for (auto& a : pending_awareness_) *rest.add_awareness() = std::move(a);
    for (auto& e : pending_events_) *rest.add_events() = std::move(e);
    pending_awareness_.clear();
    pending_events_.clear();
    const std::string rest_wire = rest.SerializeAsString();
    pb::WatchResponse trailer;
    const auto skipped = last_sent_tick_ < 0 ? 0
                                             : static_cast<std::uint32_t>(std::max<std::int64_t>(
                                                   0, latest_->tick - last_sent_tick_ - 1));
    trailer.set_skipped_ticks(skipped);
    trailer.set_initial_state(last_sent_tick_ < 0);
    std::string head;
    appendVarint(head, (1u << 3) | 2u);  // field 1, length-delimited
    appendVarint(head, frames->size() + rest_wire.size());
    std::string tail = rest_wire + trailer.SerializeAsString();
    grpc::Slice slices[3] = {grpc::Slice(head), sharedSlice(frames), grpc::Slice(tail)};
    buffer_ = grpc::ByteBuffer(slices, 3);
    host_->metrics().frames_sent += frame_count;
    host_->metrics().frames_skipped += skipped;
    last_sent_tick_ = latest_->tick;
    in_flight_ = true;
    StartWrite(&buffer_);
  }

  OpenCalls& open_calls_;
  std::shared_ptr<WorldHost> host_;
  std::set<std::string> characters_;
  std::unordered_set<std::string> requesters_;
  std::size_t max_backlog_;
  std::int64_t ticks_per_message_ = 1;

  std::recursive_mutex mutex_;
  std::shared_ptr<WatchStream> self_;
  TickPtr latest_;
  std::vector<pb::RequestEvent> pending_events_;
  std::vector<pb::AwarenessChange> pending_awareness_;
  std::int64_t last_sent_tick_ = -1;
  grpc::ByteBuffer buffer_;  // the write in flight
  std::optional<Status> end_status_;
  bool in_flight_ = false, finishing_ = false, done_ = false;
};

// ---- StreamSnapshots -------------------------------------------------------------------

Status applySnapshot(WorldHost& host, const pb::PushSnapshotRequest& request,
                     pb::PushSnapshotResponse* response);

// Owned through shared_ptr by the registry of client streams until OnDone, and by any
// posted apply, so a Finish from closeAll can never leave an apply with a deleted stream.
// Finish happens once (end()), whoever gets there first.
class SnapshotStream final : public grpc::ServerReadReactor<pb::StreamSnapshotsRequest>,
                             public ClientStreams::Stream,
                             public std::enable_shared_from_this<SnapshotStream> {
 public:
  SnapshotStream(std::shared_ptr<WorldHost> host, pb::StreamSnapshotsResponse* response,
                 OpenCalls& open_calls, ClientStreams& registry)
      : open_calls_(open_calls), registry_(registry), host_(std::move(host)), response_(response) {
    open_calls_.enter();
  }
  // After construction, as shared_from_this needs an owner.
  void start() {
    registry_.add(shared_from_this());
    std::lock_guard lock(mutex_);
    StartRead(&request_);
  }
  void OnReadDone(bool ok) override {
    if (!ok) {
      end(Status::OK);  // the client finished its stream (or it was ended)
      return;
    }
    host_->post([self = shared_from_this()] { self->apply(); });
  }
  void end(const Status& status) override {
    std::lock_guard lock(mutex_);
    if (finished_) return;
    finished_ = true;
    Finish(status);
  }
  void OnDone() override {
    OpenCalls& calls = open_calls_;  // the registry may hold the last owner of `this`
    registry_.remove(this);
    calls.leave();
  }

 private:
  // On the world's strand: one message, then the next read.
  void apply() {
    std::lock_guard lock(mutex_);
    if (finished_) return;
    if (host_->closed()) {
      end(Status(StatusCode::UNAVAILABLE, "world '" + host_->id() + "' is closed"));
      return;
    }
    pb::PushSnapshotResponse one;
    const Status status = applySnapshot(*host_, request_.snapshot(), &one);
    if (!status.ok()) {
      end(Status(status.error_code(), "snapshot " + std::to_string(response_->applied()) + ": " +
                                          status.error_message()));
      return;
    }
    response_->set_applied(response_->applied() + 1);
    response_->set_last_applies_at_tick(one.applies_at_tick());
    StartRead(&request_);
  }

  OpenCalls& open_calls_;
  ClientStreams& registry_;
  std::shared_ptr<WorldHost> host_;
  pb::StreamSnapshotsResponse* response_;
  pb::StreamSnapshotsRequest request_;
  std::recursive_mutex mutex_;  // end() within apply(); gRPC's threads and the strand
  bool finished_ = false;
};

// A snapshot applies whole or not at all: everything is checked before anything changes.
Status applySnapshot(WorldHost& host, const pb::PushSnapshotRequest& request,
                     pb::PushSnapshotResponse* response) {
  World& world = host.world();
  const bool full = request.kind() == pb::SNAPSHOT_KIND_FULL;
  if (full && request.removed_object_ids_size() > 0) {
    return invalid("removed_object_ids: a FULL snapshot removes what it does not list");
  }
  std::vector<ObjectState> objects(static_cast<std::size_t>(request.objects_size()));
  std::set<std::string> listed;
  for (int i = 0; i < request.objects_size(); ++i) {
    const std::string where = "objects[" + std::to_string(i) + "]";
    convert::toCore(request.objects(i), objects[static_cast<std::size_t>(i)]);
    if (auto e = World::checkObject(objects[static_cast<std::size_t>(i)]))
      return invalid(where + ": " + *e);
    if (!listed.insert(request.objects(i).id()).second) {
      return invalid(where + ": object '" + request.objects(i).id() + "' listed twice");
    }
  }
  std::vector<BodyPose> bodies(static_cast<std::size_t>(request.bodies_size()));
  for (int i = 0; i < request.bodies_size(); ++i) {
    const auto& pose = request.bodies(i);
    const std::string where = "bodies[" + std::to_string(i) + "]";
    const BodyPose* current = world.findBody(pose.character_id());
    if (current == nullptr)
      return notFound(where + ": character '" + pose.character_id() + "' not found");
    BodyPose& body = bodies[static_cast<std::size_t>(i)];
    body = *current;
    convert::toCore(pose.body(), body);
    if (auto e = World::checkBody(body, pose.character_id())) return invalid(where + ": " + *e);
  }
  std::size_t new_objects = 0;
  for (const auto& o : objects) new_objects += world.findObject(o.id) == nullptr;
  const std::size_t after = full ? objects.size() : world.objectCount() + new_objects;
  if (after > host.limits().max_objects) {
    return {StatusCode::RESOURCE_EXHAUSTED, "the world would hold " + std::to_string(after) +
                                                " objects, the limit is " +
                                                std::to_string(host.limits().max_objects)};
  }
  // Apply.
  std::uint32_t removed = 0;
  if (full) {
    std::vector<std::string> gone;
    for (const std::string& id : world.objectIds()) {
      if (!listed.contains(id)) gone.push_back(id);
    }
    for (const auto& id : gone) removed += world.removeObject(id);
  } else {
    for (const auto& id : request.removed_object_ids()) removed += world.removeObject(id);
  }
  for (const auto& o : objects) (void)world.upsertObject(o);
  for (int i = 0; i < request.bodies_size(); ++i) {
    (void)world.setBody(request.bodies(i).character_id(), bodies[static_cast<std::size_t>(i)]);
  }
  response->set_applies_at_tick(world.nextTick());
  response->set_upserted(static_cast<std::uint32_t>(objects.size()));
  response->set_removed(removed);
  return Status::OK;
}

Status buildRequest(const std::string& request_id, const std::string& requester,
                    const pb::Target& target, pb::Glance glance, bool keep_head_still,
                    Request& out) {
  out.id = request_id;
  out.requester = requester;
  if (auto e = convert::toCore(target, out.target, "target")) return invalid(*e);
  out.glance = convert::toCore(glance);
  out.keep_head_still = keep_head_still;
  return Status::OK;
}

}  // namespace

GazecastService::GazecastService(boost::asio::io_context& io, ServiceOptions options)
    : io_(io), options_(std::move(options)) {}

std::optional<Profile> GazecastService::preset(const std::string& name) const {
  if (const auto it = options_.presets.find(name); it != options_.presets.end()) return it->second;
  return presetProfile(name.empty() ? "default" : name);
}

bool GazecastService::isAdmin(const grpc::CallbackServerContext* context) const {
  const auto token = bearerToken(context);
  return !options_.admin_token.empty() && token && sameToken(*token, options_.admin_token);
}

namespace {

// The routing key: `x-gazecast-world` metadata, which a router hashes on to keep every
// call for one world on one replica (docker/, the router test). Empty when absent.
std::string routedWorld(const grpc::CallbackServerContext* context) {
  const auto& metadata = context->client_metadata();
  const auto it = metadata.find(kRoutingKey);
  return it == metadata.end() ? std::string() : std::string(it->second.data(), it->second.size());
}

// A call routed by one world id but naming another would reach the wrong replica.
std::optional<Status> misrouted(const grpc::CallbackServerContext* context,
                                const std::string& world_id) {
  const std::string routed = routedWorld(context);
  if (routed.empty() || routed == world_id) return std::nullopt;
  return invalid(std::string(kRoutingKey) + " metadata '" + routed +
                 "' names another world than world_id '" + world_id + "'");
}

}  // namespace

std::variant<std::shared_ptr<WorldHost>, grpc::Status> GazecastService::authorize(
    const grpc::CallbackServerContext* context, const std::string& world_id) const {
  if (auto status = misrouted(context, world_id)) return *status;
  const auto token = bearerToken(context);
  if (!token)
    return Status(StatusCode::UNAUTHENTICATED, "missing 'authorization: Bearer TOKEN' metadata");
  auto host = findWorld(world_id);
  if (!host) return notFound("world '" + world_id + "' not found");
  if (!sameToken(*token, host->token()) && !isAdmin(context)) {
    return Status(StatusCode::PERMISSION_DENIED,
                  "the token does not open world '" + world_id + "'");
  }
  return host;
}

std::shared_ptr<WorldHost> GazecastService::findWorld(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = worlds_.find(id);
  return it == worlds_.end() ? nullptr : it->second;
}

template <typename Work>
grpc::ServerUnaryReactor* GazecastService::onWorld(grpc::CallbackServerContext* context,
                                                   const std::string& world_id, Work work,
                                                   bool is_request) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  auto found = authorize(context, world_id);
  if (auto* status = std::get_if<Status>(&found)) {
    reactor->Finish(*status);
    return reactor;
  }
  auto host = std::get<std::shared_ptr<WorldHost>>(std::move(found));
  open_calls_.enter();
  host->post([host, reactor, is_request, work = std::move(work), calls = &open_calls_]() mutable {
    if (!host->admitRequest()) {
      reactor->Finish(
          Status(StatusCode::RESOURCE_EXHAUSTED,
                 "world '" + host->id() + "' is over its limit of " +
                     std::to_string(static_cast<long>(host->limits().max_requests_per_s)) +
                     " calls per second"));
    } else {
      Status status = work(*host);
      if (is_request && !status.ok()) host->metrics().requests_invalid += 1;
      reactor->Finish(std::move(status));
    }
    calls->leave();
  });
  return reactor;
}

std::variant<std::string, grpc::Status> GazecastService::createWorld(
    const pb::CreateWorldRequest& request, const std::string& fixed_token) {
  static const std::regex kId("[A-Za-z0-9._-]{1,64}");
  if (!std::regex_match(request.world_id(), kId)) {
    return invalid("world_id must match [A-Za-z0-9._-]{1,64}");
  }
  const double tick_hz = request.tick_hz() == 0.0 ? 60.0 : request.tick_hz();
  if (!(tick_hz >= 1.0 && tick_hz <= 1000.0)) return invalid("tick_hz must be in [1, 1000]");
  pb::WorldInfo info;
  info.set_world_id(request.world_id());
  info.set_seed(request.seed());
  info.set_tick_hz(tick_hz);
  info.set_clock(request.clock() == pb::CLOCK_MODE_STEPPED ? pb::CLOCK_MODE_STEPPED
                                                           : pb::CLOCK_MODE_REALTIME);
  std::string token = fixed_token.empty() ? newToken() : fixed_token;
  std::shared_ptr<WorldHost> host;
  {
    std::lock_guard lock(mutex_);
    if (worlds_.contains(request.world_id())) {
      return Status(StatusCode::ALREADY_EXISTS,
                    "world '" + request.world_id() + "' already exists");
    }
    if (worlds_.size() >= options_.max_worlds) {
      return Status(
          StatusCode::RESOURCE_EXHAUSTED,
          "the server holds its limit of " + std::to_string(options_.max_worlds) + " worlds");
    }
    host = std::make_shared<WorldHost>(io_, info, token, options_.host, options_.metrics);
    worlds_.emplace(request.world_id(), host);
    options_.metrics->worlds += 1;
  }
  host->start();
  log::info("world created",
            {{"world", request.world_id()},
             {"clock", info.clock() == pb::CLOCK_MODE_STEPPED ? "STEPPED" : "REALTIME"},
             {"tick_hz", std::to_string(tick_hz)}});
  return token;
}

void GazecastService::closeAll() {
  std::map<std::string, std::shared_ptr<WorldHost>> worlds;
  {
    std::lock_guard lock(mutex_);
    worlds = worlds_;
  }
  std::vector<std::future<void>> done;
  for (auto& [id, host] : worlds) {
    auto promise = std::make_shared<std::promise<void>>();
    done.push_back(promise->get_future());
    host->post([host, promise] {
      host->close(Reason::kShutdown,
                  Status(StatusCode::UNAVAILABLE, "the server is shutting down"));
      promise->set_value();
    });
  }
  for (auto& f : done) f.wait();
  client_streams_.endAll(Status(StatusCode::UNAVAILABLE, "the server is shutting down"));
}

grpc::ServerUnaryReactor* GazecastService::CreateWorld(grpc::CallbackServerContext* context,
                                                       const pb::CreateWorldRequest* request,
                                                       pb::CreateWorldResponse* response) {
  auto* reactor = context->DefaultReactor();
  if (!options_.admin_token.empty() && !isAdmin(context)) {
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
  response->set_access_token(std::get<std::string>(created));
  auto host = findWorld(request->world_id());
  host->post([host, reactor, response] {
    *response->mutable_world() = host->info();
    reactor->Finish(Status::OK);
  });
  return reactor;
}

grpc::ServerUnaryReactor* GazecastService::DeleteWorld(grpc::CallbackServerContext* context,
                                                       const pb::DeleteWorldRequest* request,
                                                       pb::DeleteWorldResponse*) {
  return onWorld(context, request->world_id(), [this, id = request->world_id()](WorldHost& host) {
    host.close(Reason::kWorldDeleted,
               Status(StatusCode::NOT_FOUND, "world '" + id + "' was deleted"));
    std::lock_guard lock(mutex_);
    options_.metrics->worlds -= static_cast<std::int64_t>(worlds_.erase(id));
    log::info("world deleted", {{"world", id}});
    return Status::OK;
  });
}

grpc::ServerUnaryReactor* GazecastService::GetWorld(grpc::CallbackServerContext* context,
                                                    const pb::GetWorldRequest* request,
                                                    pb::GetWorldResponse* response) {
  return onWorld(context, request->world_id(), [request, response](WorldHost& host) {
    *response->mutable_world() = host.info();
    const World& world = host.world();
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
  const auto token = bearerToken(context);
  const bool admin = isAdmin(context);
  std::vector<std::shared_ptr<WorldHost>> visible;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, host] : worlds_) {
      if (admin || (token && sameToken(*token, host->token()))) visible.push_back(host);
    }
  }
  // Each world's info is read on its own strand; the last one to answer finishes the call.
  if (visible.empty()) {
    reactor->Finish(Status::OK);
    return reactor;
  }
  auto state = std::make_shared<std::pair<std::mutex, std::vector<pb::WorldInfo>>>();
  auto remaining = std::make_shared<std::atomic<std::size_t>>(visible.size());
  for (const auto& host : visible) {
    host->post([host, state, remaining, reactor, response] {
      {
        std::lock_guard lock(state->first);
        state->second.push_back(host->info());
      }
      if (remaining->fetch_sub(1) == 1) {
        std::sort(state->second.begin(), state->second.end(),
                  [](const auto& a, const auto& b) { return a.world_id() < b.world_id(); });
        for (auto& info : state->second) *response->add_worlds() = std::move(info);
        reactor->Finish(Status::OK);
      }
    });
  }
  return reactor;
}

grpc::ServerUnaryReactor* GazecastService::AddCharacter(grpc::CallbackServerContext* context,
                                                        const pb::AddCharacterRequest* request,
                                                        pb::AddCharacterResponse*) {
  return onWorld(context, request->world_id(), [this, request](WorldHost& host) {
    World& world = host.world();
    if (world.characterCount() >= host.limits().max_characters) {
      return Status(StatusCode::RESOURCE_EXHAUSTED,
                    "the world holds its limit of " + std::to_string(host.limits().max_characters) +
                        " characters");
    }
    CharacterDef def;
    def.id = request->character_id();
    const auto base = preset(request->preset());
    if (!base) return invalid("preset '" + request->preset() + "' is unknown");
    def.profile = *base;
    if (auto e = convert::applyProfile(request->profile(), def.profile, "profile"))
      return invalid(*e);
    convert::toCore(request->body(), def.body);
    if (request->has_controllers()) {
      def.controllers.emplace();
      for (int i = 0; i < request->controllers().controllers_size(); ++i) {
        ControllerSpec spec;
        if (auto e = convert::toCore(request->controllers().controllers(i), spec,
                                     "controllers[" + std::to_string(i) + "]")) {
          return invalid(*e);
        }
        def.controllers->push_back(std::move(spec));
      }
    }
    def.aware_of.assign(request->aware_of().begin(), request->aware_of().end());
    if (world.findBody(def.id) != nullptr) {
      return Status(StatusCode::ALREADY_EXISTS, "character '" + def.id + "' already exists");
    }
    if (auto e = world.addCharacter(def)) return invalid(*e);
    return Status::OK;
  });
}

grpc::ServerUnaryReactor* GazecastService::UpdateProfile(grpc::CallbackServerContext* context,
                                                         const pb::UpdateProfileRequest* request,
                                                         pb::UpdateProfileResponse* response) {
  return onWorld(context, request->world_id(), [this, request, response](WorldHost& host) {
    World& world = host.world();
    if (auto s = characterNotFound(world, request->character_id()); !s.ok()) return s;
    Profile profile = *world.findProfile(request->character_id());
    if (!request->preset().empty()) {
      const auto base = preset(request->preset());
      if (!base) return invalid("preset '" + request->preset() + "' is unknown");
      profile = *base;
    }
    if (auto e = convert::applyProfile(request->profile(), profile, "profile")) return invalid(*e);
    if (auto e = world.setProfile(request->character_id(), profile)) return invalid(*e);
    convert::toProto(profile, response->mutable_profile());
    return Status::OK;
  });
}

grpc::ServerUnaryReactor* GazecastService::SetControllers(grpc::CallbackServerContext* context,
                                                          const pb::SetControllersRequest* request,
                                                          pb::SetControllersResponse*) {
  return onWorld(context, request->world_id(), [request](WorldHost& host) {
    World& world = host.world();
    if (auto s = characterNotFound(world, request->character_id()); !s.ok()) return s;
    std::vector<ControllerSpec> list;
    for (int i = 0; i < request->controllers_size(); ++i) {
      ControllerSpec spec;
      if (auto e = convert::toCore(request->controllers(i), spec,
                                   "controllers[" + std::to_string(i) + "]")) {
        return invalid(*e);
      }
      list.push_back(std::move(spec));
    }
    if (auto e = world.setControllers(request->character_id(), list)) return invalid(*e);
    return Status::OK;
  });
}

grpc::ServerUnaryReactor* GazecastService::RemoveCharacter(
    grpc::CallbackServerContext* context, const pb::RemoveCharacterRequest* request,
    pb::RemoveCharacterResponse*) {
  return onWorld(context, request->world_id(), [request](WorldHost& host) {
    if (!host.world().removeCharacter(request->character_id())) {
      return notFound("character '" + request->character_id() + "' not found");
    }
    return Status::OK;
  });
}

grpc::ServerUnaryReactor* GazecastService::PushSnapshot(grpc::CallbackServerContext* context,
                                                        const pb::PushSnapshotRequest* request,
                                                        pb::PushSnapshotResponse* response) {
  return onWorld(context, request->world_id(), [request, response](WorldHost& host) {
    return applySnapshot(host, *request, response);
  });
}

grpc::ServerReadReactor<pb::StreamSnapshotsRequest>* GazecastService::StreamSnapshots(
    grpc::CallbackServerContext* context, pb::StreamSnapshotsResponse* response) {
  // The world comes from metadata here, as the stream's messages may not be read yet.
  const std::string world_id = routedWorld(context);
  auto found = authorize(context, world_id);
  if (auto* status = std::get_if<Status>(&found)) {
    struct Refused final : grpc::ServerReadReactor<pb::StreamSnapshotsRequest> {
      explicit Refused(const Status& s) { Finish(s); }
      void OnDone() override { delete this; }
    };
    return new Refused(
        world_id.empty() ? invalid("StreamSnapshots needs 'x-gazecast-world' metadata") : *status);
  }
  auto stream = std::make_shared<SnapshotStream>(std::get<std::shared_ptr<WorldHost>>(found),
                                                 response, open_calls_, client_streams_);
  stream->start();
  return stream.get();
}

namespace {

// The fields Immediate and Monitor share, into a core request.
template <typename Message>
Status requestFrom(const World& world, const Message& m, Request& r) {
  if (auto s = characterNotFound(world, m.character_id()); !s.ok()) return s;
  if (auto s = buildRequest(m.request_id(), m.requester(), m.target(), m.glance(),
                            m.keep_head_still(), r);
      !s.ok()) {
    return s;
  }
  if (m.has_min_distance_m()) r.min_distance_m = m.min_distance_m();
  return Status::OK;
}

// Submits on the world's strand and answers with the outcome at once (R3, R9).
template <typename Submit>
Status answer(WorldHost& host, const Request& r, Submit submit, pb::RequestOutcome* out) {
  const std::int64_t tick = host.world().nextTick();
  auto outcome = submit();
  if (auto* error = std::get_if<std::string>(&outcome)) return invalid(*error);
  fillOutcome(std::get<SubmitOutcome>(outcome), r.id, tick, host.metrics(), out);
  return Status::OK;
}

}  // namespace

grpc::ServerUnaryReactor* GazecastService::Immediate(grpc::CallbackServerContext* context,
                                                     const pb::ImmediateRequest* request,
                                                     pb::ImmediateResponse* response) {
  return onWorld(
      context, request->world_id(),
      [request, response](WorldHost& host) {
        Request r;
        if (auto s = requestFrom(host.world(), *request, r); !s.ok()) return s;
        return answer(
            host, r, [&] { return host.world().submitImmediate(request->character_id(), r); },
            response->mutable_outcome());
      },
      /*is_request=*/true);
}

grpc::ServerUnaryReactor* GazecastService::Monitor(grpc::CallbackServerContext* context,
                                                   const pb::MonitorRequest* request,
                                                   pb::MonitorResponse* response) {
  return onWorld(
      context, request->world_id(),
      [request, response](WorldHost& host) {
        Request r;
        if (auto s = requestFrom(host.world(), *request, r); !s.ok()) return s;
        if (request->has_interval_s()) r.interval_s = request->interval_s();
        if (request->has_max_times()) {
          if (request->max_times() == 0 || request->max_times() > 1000000) {
            return invalid("max_times must be in [1, 1000000]");
          }
          r.max_times = static_cast<int>(request->max_times());
        }
        return answer(
            host, r, [&] { return host.world().submitMonitor(request->character_id(), r); },
            response->mutable_outcome());
      },
      /*is_request=*/true);
}

grpc::ServerUnaryReactor* GazecastService::Purge(grpc::CallbackServerContext* context,
                                                 const pb::PurgeRequest* request,
                                                 pb::PurgeResponse* response) {
  return onWorld(context, request->world_id(), [request, response](WorldHost& host) {
    World& world = host.world();
    if (auto s = characterNotFound(world, request->character_id()); !s.ok()) return s;
    PurgeFilter filter;
    filter.purger = request->purger();
    switch (request->by_case()) {
      case pb::PurgeRequest::kRequestId:
        filter.by = PurgeFilter::By::kRequest;
        filter.name = request->request_id();
        break;
      case pb::PurgeRequest::kRequester:
        filter.by = PurgeFilter::By::kRequester;
        filter.name = request->requester();
        break;
      case pb::PurgeRequest::kTarget:
        filter.by = PurgeFilter::By::kTarget;
        if (auto e = convert::toCore(request->target(), filter.target, "target"))
          return invalid(*e);
        break;
      case pb::PurgeRequest::BY_NOT_SET:
        return invalid("purge must set one of request_id, requester, target");
    }
    auto removed = world.purge(request->character_id(), filter);
    if (auto* error = std::get_if<std::string>(&removed)) return invalid(*error);
    response->set_removed(static_cast<std::uint32_t>(std::get<int>(removed)));
    return Status::OK;
  });
}

grpc::ServerUnaryReactor* GazecastService::Step(grpc::CallbackServerContext* context,
                                                const pb::StepRequest* request,
                                                pb::StepResponse* response) {
  return onWorld(context, request->world_id(), [request, response](WorldHost& host) {
    if (host.clock() != pb::CLOCK_MODE_STEPPED) {
      return Status(StatusCode::FAILED_PRECONDITION,
                    "world '" + host.id() + "' is REALTIME; Step needs a STEPPED world");
    }
    if (request->ticks() < 1 || request->ticks() > kMaxStepTicks) {
      return invalid("ticks must be in [1, " + std::to_string(kMaxStepTicks) + "]");
    }
    std::vector<TickPtr> ticks;
    host.runTicks(request->ticks(), request->return_frames() ? &ticks : nullptr);
    for (const auto& t : ticks) fillTick(*t, response->add_ticks());
    response->set_next_tick(host.world().nextTick());
    return Status::OK;
  });
}

grpc::ServerWriteReactor<grpc::ByteBuffer>* GazecastService::Watch(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* raw) {
  struct Refused final : grpc::ServerWriteReactor<grpc::ByteBuffer> {
    explicit Refused(const Status& s) { Finish(s); }
    void OnDone() override { delete this; }
  };
  pb::WatchRequest request;
  {
    std::vector<grpc::Slice> slices;
    std::string bytes;
    if (raw->Dump(&slices).ok()) {
      for (const auto& slice : slices)
        bytes.append(reinterpret_cast<const char*>(slice.begin()), slice.size());
    }
    if (!request.ParseFromString(bytes)) return new Refused(invalid("malformed WatchRequest"));
  }
  auto found = authorize(context, request.world_id());
  if (auto* status = std::get_if<Status>(&found)) return new Refused(*status);
  if (!(request.rate_hz() >= 0.0 && request.rate_hz() <= 1000.0)) {
    return new Refused(invalid("rate_hz must be in [0, 1000]"));
  }
  auto host = std::get<std::shared_ptr<WorldHost>>(found);
  auto stream =
      std::make_shared<WatchStream>(host, request, options_.max_event_backlog, open_calls_);
  stream->hold(stream);
  host->post([host, stream] {
    if (Status refused = host->addWatcher(stream); !refused.ok()) stream->end(refused);
  });
  return stream.get();
}

}  // namespace gazecast::service
