#pragma once
// SnapshotStream: the reactor of one StreamSnapshots call. Each message is applied on the
// world's strand as one core Snapshot command, then the next is read; the first refused
// message ends the stream with its status (the ones before it were applied). Messages arrive
// as bytes and are parsed here, so one that is not a StreamSnapshotsRequest is refused with
// a reason like any other (raw_calls.hpp). Everything but
// OnReadDone and OnDone runs on the strand, so reads and the one Finish never race.

#include "open_calls.hpp"
#include "world_host.hpp"

#include "gazecast/v1/service.pb.h"

#include <grpcpp/support/server_callback.h>

#include <memory>

namespace gazecast::service {

class SnapshotStream final : public grpc::ServerReadReactor<grpc::ByteBuffer>,
                             public ClientStreams::Stream,
                             public std::enable_shared_from_this<SnapshotStream> {
 public:
  /// Makes the stream and starts reading; it owns itself until OnDone, and `registry`
  /// can end it while it waits on its client.
  static SnapshotStream* start(std::shared_ptr<WorldHost> host, grpc::ByteBuffer* reply,
                               OpenCalls& open_calls, ClientStreams& registry);

  void OnReadDone(bool ok) override;
  /// Finishes the call, on the strand, once: whoever asks first (the stream, the registry).
  void end(const grpc::Status& status) override;
  void OnDone() override;

  SnapshotStream(std::shared_ptr<WorldHost> host, grpc::ByteBuffer* reply, OpenCalls& open_calls);

 private:
  // On the world's strand.
  void apply();
  void finish(const grpc::Status& status);

  OpenCalls::Scope open_call_;
  const std::shared_ptr<WorldHost> host_;
  grpc::ByteBuffer* reply_;               // the reply's bytes, written by finish()
  v1::StreamSnapshotsResponse response_;  // written on the strand, one message at a time
  grpc::ByteBuffer read_;                 // the read in flight, applied on the strand
  // The message parsed from it, kept: a repeated field keeps its cleared elements (and their
  // strings) for the next parse, so a stream of poses at a headset's rate allocates little.
  v1::StreamSnapshotsRequest request_;
  std::shared_ptr<SnapshotStream> self_;  // set by start(), released in OnDone
  bool finished_ = false;                 // strand only
};

}  // namespace gazecast::service
