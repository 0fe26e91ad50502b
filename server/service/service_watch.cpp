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
  auto settings = WatchSettings::parse(request);
  if (auto* status = std::get_if<Status>(&settings)) return new RefusedWatch(*status);
  const auto& world = std::get<HostedWorld>(found);
  return WatchStream::start(context, world.host, world.fanout,
                            std::get<WatchSettings>(std::move(settings)), options_.watch,
                            registry_.openCalls());
}

void GazecastService::handleUpdateWatch(
    Call<pb::UpdateWatchRequest, pb::UpdateWatchResponse>& call) {
  auto parsed = WatchSettings::parse(call.request);
  if (auto* status = std::get_if<Status>(&parsed)) return call.finish(*status);
  onWorld(call, call.request.world_id(),
          [&call,
           change = std::get<WatchSettings::Change>(std::move(parsed))](const HostedWorld& world) {
            if (change.area) {
              if (Status missing = checkCentre(*change.area, world.host->world(), world.host->id());
                  !missing.ok()) {
                return missing;
              }
            }
            const std::string& id = call.request.watch_id();
            if (!world.fanout->updateWatcher(id, change)) {
              return Status(StatusCode::NOT_FOUND,
                            "watch_id: no watch '" + id + "' on world '" + world.host->id() + "'");
            }
            return Status::OK;
          });
}

}  // namespace gazecast::service
