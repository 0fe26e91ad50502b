// GazecastService, the streams: StreamSnapshots and Watch (reactors of their own,
// snapshot_stream and watch_stream) and UpdateWatch.

#include "service_calls.hpp"

#include "snapshot_stream.hpp"
#include "watch_stream.hpp"

namespace gazecast::service {
namespace {

using grpc::Status;
using grpc::StatusCode;

}  // namespace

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
