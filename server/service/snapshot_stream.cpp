#include "snapshot_stream.hpp"

#include "auth.hpp"
#include "convert.hpp"
#include "raw_calls.hpp"

namespace gazecast::service {

SnapshotStream* SnapshotStream::start(std::shared_ptr<WorldHost> host, grpc::ByteBuffer* reply,
                                      OpenCalls& open_calls, ClientStreams& registry) {
  auto stream = std::make_shared<SnapshotStream>(std::move(host), reply, open_calls);
  stream->self_ = stream;
  registry.add(stream);
  stream->host_->post([stream] {
    if (!stream->finished_) stream->StartRead(&stream->read_);
  });
  return stream.get();
}

SnapshotStream::SnapshotStream(std::shared_ptr<WorldHost> host, grpc::ByteBuffer* reply,
                               OpenCalls& open_calls)
    : open_call_(open_calls), host_(std::move(host)), reply_(reply) {}

void SnapshotStream::OnReadDone(bool ok) {
  if (!ok) {
    end(grpc::Status::OK);  // the client finished its stream (or it was ended)
    return;
  }
  host_->post([self = shared_from_this()] { self->apply(); });
}

void SnapshotStream::end(const grpc::Status& status) {
  host_->post([self = shared_from_this(), status] { self->finish(status); });
}

void SnapshotStream::finish(const grpc::Status& status) {
  if (finished_) return;
  finished_ = true;
  if (status.ok()) serialiseMessage(response_, *reply_);
  Finish(status);
}

void SnapshotStream::OnDone() {
  open_call_.leave();
  self_.reset();
}

void SnapshotStream::apply() {
  if (finished_) return;
  if (host_->closed()) {
    finish({grpc::StatusCode::UNAVAILABLE, "world '" + host_->id() + "' is closed"});
    return;
  }
  const std::string where = "snapshot " + std::to_string(response_.applied()) + ": ";
  v1::StreamSnapshotsRequest& request = request_;
  if (grpc::Status parsed = parseMessage(read_, request, where); !parsed.ok()) {
    finish(parsed);
    return;
  }
  const std::string& named = request.snapshot().world_id();
  if (!named.empty() && named != host_->id()) {
    // The stream is routed by its metadata; a message for another world would land here.
    finish({grpc::StatusCode::INVALID_ARGUMENT, where + "world_id '" + named +
                                                    "' differs from the stream's " + kRoutingKey +
                                                    " '" + host_->id() + "'"});
    return;
  }
  auto snapshot = convert::toCommand(request.snapshot());
  if (auto* refused = std::get_if<Status>(&snapshot)) {
    finish(convert::toGrpc(refused->prefixed(where)));
    return;
  }
  const CommandResult result = host_->world().apply(std::get<cmd::Snapshot>(std::move(snapshot)));
  if (!result.status.ok()) {
    finish(convert::toGrpc(result.status.prefixed(where)));
    return;
  }
  response_.set_applied(response_.applied() + 1);
  response_.set_last_applies_at_tick(result.tick);
  StartRead(&read_);
}

}  // namespace gazecast::service
