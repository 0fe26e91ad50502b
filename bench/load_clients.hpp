#pragma once
// load_bench's two sides of the wire: the raw limit's plain gRPC stream (its server and
// reader), a Watch reader (callback API, counting frames from the wire format or parsing
// whole messages), and the client connections they share.

#include "gazecast/v1/service.grpc.pb.h"
#include "gazecast_bench/raw.grpc.pb.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/wire_format_lite.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/support/proto_buffer_reader.h>
#include <gazecast/client/compact_decoder.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace load_bench {

namespace pb = gazecast::v1;
using Clock = std::chrono::steady_clock;

// Client connections per side: the watchers share them round-robin, the raw limit runs one
// stream on each, so both move their bytes through the same number of transports.
constexpr int kMaxConnections = 10;

// The raw limit's server side: writes the same payload until the deadline.
class RawService final : public gazecast_bench::RawStream::CallbackService {
  grpc::ServerWriteReactor<gazecast_bench::RawChunk>* Stream(
      grpc::CallbackServerContext*, const gazecast_bench::RawRequest* request) override {
    class Writer final : public grpc::ServerWriteReactor<gazecast_bench::RawChunk> {
     public:
      explicit Writer(const gazecast_bench::RawRequest& r)
          : until_(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(r.seconds()))) {
        chunk_.set_payload(std::string(r.payload_bytes(), 'x'));
        next();
      }
      void OnWriteDone(bool ok) override {
        if (ok)
          next();
        else
          Finish(grpc::Status::CANCELLED);
      }
      void OnDone() override { delete this; }

     private:
      void next() {
        if (Clock::now() >= until_) {
          Finish(grpc::Status::OK);
          return;
        }
        StartWrite(&chunk_);
      }
      Clock::time_point until_;
      gazecast_bench::RawChunk chunk_;
    };
    return new Writer(*request);
  }
};

inline std::unique_ptr<grpc::ClientContext> authorized(const std::string& token) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->AddMetadata("authorization", "Bearer " + token);
  return context;
}

// Counts the frames of a serialised WatchResponse by walking its wire format, without
// building messages: its `tick` is a WorldTick whose `frames` repeat; a compact stream's
// `compact` holds one mask (packed, a varint each) per record.
inline std::uint64_t countFrames(const grpc::ByteBuffer& buffer, std::uint32_t* skipped) {
  using google::protobuf::internal::WireFormatLite;
  constexpr auto kLengthDelimited = WireFormatLite::WIRETYPE_LENGTH_DELIMITED;
  static const std::uint32_t kTick =
      WireFormatLite::MakeTag(pb::WatchResponse::kTickFieldNumber, kLengthDelimited);
  static const std::uint32_t kCompact =
      WireFormatLite::MakeTag(pb::WatchResponse::kCompactFieldNumber, kLengthDelimited);
  static const std::uint32_t kSkipped = WireFormatLite::MakeTag(
      pb::WatchResponse::kSkippedTicksFieldNumber, WireFormatLite::WIRETYPE_VARINT);
  static const std::uint32_t kFrame =
      WireFormatLite::MakeTag(pb::WorldTick::kFramesFieldNumber, kLengthDelimited);
  static const std::uint32_t kMasks =
      WireFormatLite::MakeTag(pb::CompactFrames::kMasksFieldNumber, kLengthDelimited);
  grpc::Slice slice;
  if (!buffer.DumpToSingleSlice(&slice).ok()) return 0;
  google::protobuf::io::CodedInputStream in(slice.begin(), static_cast<int>(slice.size()));
  std::uint64_t frames = 0;
  // Calls each(inner tag) for the fields of the length-delimited field at `in`.
  const auto inside = [&](const auto& each) {
    std::uint32_t length = 0;
    if (!in.ReadVarint32(&length)) return false;
    const auto limit = in.PushLimit(static_cast<int>(length));
    for (std::uint32_t inner = in.ReadTag(); inner != 0; inner = in.ReadTag()) {
      if (!each(inner)) return false;
    }
    in.PopLimit(limit);
    return true;
  };
  for (std::uint32_t tag = in.ReadTag(); tag != 0; tag = in.ReadTag()) {
    bool ok = true;
    if (tag == kTick) {
      ok = inside([&](std::uint32_t inner) {
        frames += inner == kFrame;
        return WireFormatLite::SkipField(&in, inner);
      });
    } else if (tag == kCompact) {
      ok = inside([&](std::uint32_t inner) {
        if (inner != kMasks) return WireFormatLite::SkipField(&in, inner);
        std::uint32_t length = 0;
        if (!in.ReadVarint32(&length)) return false;
        const auto limit = in.PushLimit(static_cast<int>(length));
        for (std::uint32_t mask = 0; in.BytesUntilLimit() > 0 && in.ReadVarint32(&mask);) ++frames;
        in.PopLimit(limit);
        return true;
      });
    } else if (tag == kSkipped) {
      ok = in.ReadVarint32(skipped);
    } else {
      ok = WireFormatLite::SkipField(&in, tag);
    }
    if (!ok) return frames;
  }
  return frames;
}

// One watcher, read with the callback API (no thread per stream on the client either).
// Counting watchers take each message as bytes and only walk its wire format, as the raw
// limit's readers do; the latency probe parses its messages whole, as an avatar client would.
class Watcher final : public grpc::ClientReadReactor<grpc::ByteBuffer> {
 public:
  Watcher(const std::shared_ptr<grpc::Channel>& channel, const std::string& token,
          pb::WatchRequest request)
      : context_(authorized(token)), request_(std::move(request)) {
    static const grpc::internal::RpcMethod kWatch("/gazecast.v1.Gazecast/Watch",
                                                  grpc::internal::RpcMethod::SERVER_STREAMING);
    grpc::internal::ClientCallbackReaderFactory<grpc::ByteBuffer>::Create(
        channel.get(), kWatch, context_.get(), &request_, this);
  }
  /// After on_message_ is set, if it is: a compact stream is decoded from its first message.
  void start() {
    StartRead(&message_);
    StartCall();
  }
  void OnReadDone(bool ok) override {
    if (!ok) return;
    const auto now = Clock::now();
    ++messages_;
    bytes_ += message_.Length();
    if (on_message_) {
      pb::WatchResponse parsed;
      grpc::ProtoBufferReader reader(&message_);
      if (parsed.ParseFromZeroCopyStream(&reader)) {
        frames_ += static_cast<std::uint64_t>(parsed.tick().frames_size()) +
                   static_cast<std::uint64_t>(
                       gazecast::client::CompactDecoder::recordCount(parsed.compact()));
        skipped_ += parsed.skipped_ticks();
        on_message_(parsed, now);
      }
    } else {
      std::uint32_t skipped = 0;
      frames_ += countFrames(message_, &skipped);
      skipped_ += skipped;
    }
    StartRead(&message_);
  }
  void OnDone(const grpc::Status& status) override {
    if (!status.ok() && status.error_code() != grpc::StatusCode::CANCELLED) {
      std::fprintf(stderr, "load_bench: a watch ended: %s\n", status.error_message().c_str());
    }
    std::lock_guard lock(done_mutex_);
    done_ = true;
    done_cv_.notify_all();
  }
  void stop() {
    context_->TryCancel();
    std::unique_lock lock(done_mutex_);
    done_cv_.wait(lock, [&] { return done_; });
  }
  std::atomic<std::uint64_t> frames_{0}, skipped_{0}, messages_{0}, bytes_{0};
  std::function<void(const pb::WatchResponse&, Clock::time_point)> on_message_;

 private:
  std::unique_ptr<grpc::ClientContext> context_;
  pb::WatchRequest request_;
  grpc::ByteBuffer message_;
  std::mutex done_mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
};

// One raw stream read with the callback API, counting its messages: a watcher's twin.
class RawReader final : public grpc::ClientReadReactor<gazecast_bench::RawChunk> {
 public:
  RawReader(gazecast_bench::RawStream::Stub& stub, std::uint32_t bytes, double seconds,
            std::atomic<std::uint64_t>& messages)
      : messages_(messages) {
    request_.set_payload_bytes(bytes);
    request_.set_seconds(seconds);
    stub.async()->Stream(&context_, &request_, this);
    StartRead(&chunk_);
    StartCall();
  }
  void OnReadDone(bool ok) override {
    if (!ok) return;
    ++messages_;
    StartRead(&chunk_);
  }
  void OnDone(const grpc::Status&) override {
    std::lock_guard lock(mutex_);
    done_ = true;
    cv_.notify_all();
  }
  void wait() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return done_; });
  }

 private:
  std::atomic<std::uint64_t>& messages_;
  grpc::ClientContext context_;
  gazecast_bench::RawRequest request_;
  gazecast_bench::RawChunk chunk_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
};

// `count` separate connections to `target` (a channel arg keeps gRPC from sharing one).
inline std::vector<std::shared_ptr<grpc::Channel>> connections(const std::string& target,
                                                               int count) {
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  for (int i = 0; i < count; ++i) {
    grpc::ChannelArguments args;
    args.SetInt("gazecast.bench.connection", i);
    channels.push_back(grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args));
  }
  return channels;
}

}  // namespace load_bench
