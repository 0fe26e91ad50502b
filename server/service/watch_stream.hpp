#pragma once
// WatchStream: the reactor of one Watch call. The fan-out serves it on the world's strand
// or step threads; gRPC calls OnWriteDone and OnCancel on its own threads; one mutex
// orders them, and gRPC is only called (StartWrite, Finish) with it released, since a
// reaction may run inline; so Finish waits for the write in flight (it must not overtake
// its StartWrite). One write in flight; a tick starts only its awaited events' writes
// itself, and posts the others off the strand. In a view, the view's messages queue (shared
// buffers) until written; on its own, its composer makes the next message from the newest
// tick whenever the last is written (latest-wins: a slow reader skips frames, never
// events).

#include "open_calls.hpp"
#include "thread_annotations.hpp"
#include "tick_fanout.hpp"

#include <grpcpp/support/server_callback.h>

#include <chrono>
#include <deque>
#include <memory>
#include <optional>

namespace gazecast::service {

class WatchStream final : public grpc::ServerWriteReactor<grpc::ByteBuffer>,
                          public WatchSink,
                          public std::enable_shared_from_this<WatchStream> {
 public:
  using Clock = std::chrono::steady_clock;
  /// Makes the stream and registers it with the world's fan-out; it owns itself until
  /// OnDone, like every reactor of the service.
  static WatchStream* start(grpc::CallbackServerContext* context, std::shared_ptr<WorldHost> host,
                            std::shared_ptr<TickFanout> fanout, WatchSettings settings,
                            WatchLimits limits, OpenCalls& open_calls);

  const WatchSettings& settings() const override { return settings_; }
  const std::string& watchId() const override { return watch_id_; }
  void deliver(const TickPtr& tick) override GAZECAST_EXCLUDES(mutex_);
  bool deliverAndJoin(const TickPtr& tick, const WatchComposer* view, const compact::Keys& keys,
                      std::optional<WatchComposer>* founder) override GAZECAST_EXCLUDES(mutex_);
  void update(const WatchSettings::Change& change) override GAZECAST_EXCLUDES(mutex_);
  bool lagging() const override GAZECAST_EXCLUDES(mutex_);
  void detach(const WatchComposer& view) override GAZECAST_EXCLUDES(mutex_);
  void send(const grpc::ByteBuffer& message, std::size_t frames, std::uint32_t skipped,
            std::optional<Clock::time_point> decided) override GAZECAST_EXCLUDES(mutex_);
  void end(grpc::Status status) override GAZECAST_EXCLUDES(mutex_);

  void OnWriteDone(bool ok) override GAZECAST_EXCLUDES(mutex_);
  void OnCancel() override GAZECAST_EXCLUDES(mutex_);
  void OnDone() override;

  WatchStream(grpc::CallbackServerContext* context, std::shared_ptr<WorldHost> host,
              std::shared_ptr<TickFanout> fanout, WatchSettings settings, WatchLimits limits,
              OpenCalls& open_calls);

 private:
  // What to ask of gRPC once the mutex is released.
  struct Action {
    bool write = false;
    std::optional<grpc::Status> finish;
    bool cancel = false;   // its client stopped reading
    bool awaited = false;  // the write carries events its requesters await
  };
  /// Where a write is started: on the calling thread, or (bulk frames from a tick) posted
  /// off the world's strand, so that the tick does not wait for gRPC's transport.
  enum class From { kAnyThread, kTick };
  void perform(const Action& action, From from = From::kAnyThread);
  /// Hears `tick` on its own composer; an action if the backlog ends the stream.
  std::optional<Action> hearLocked(const TickPtr& tick) GAZECAST_REQUIRES(mutex_);
  /// Whether the write in flight has waited limits_.stall_s for its client.
  bool stalledLocked() const GAZECAST_REQUIRES(mutex_);
  /// Cancels the call (once) if its client has stopped reading.
  Action cancelIfStalledLocked() GAZECAST_REQUIRES(mutex_);
  Action finishLocked(grpc::Status status) GAZECAST_REQUIRES(mutex_);
  /// Finishes if end() asked for it (nothing is left to send then).
  Action endIfAskedLocked() GAZECAST_REQUIRES(mutex_);
  void logEnd(const grpc::Status& status) const;
  /// A message's frames and skipped ticks in the metrics (when written or queued).
  void countSent(std::size_t frames, std::uint32_t skipped) const;
  /// The next write: a queued view message, or its own composer's from the newest tick.
  Action nextLocked() GAZECAST_REQUIRES(mutex_);
  Action writeLocked(grpc::ByteBuffer message, std::size_t frames, std::uint32_t skipped,
                     std::optional<Clock::time_point> decided) GAZECAST_REQUIRES(mutex_);
  Action startWriteLocked(std::optional<Clock::time_point> decided) GAZECAST_REQUIRES(mutex_);

  OpenCalls::Scope open_call_;
  grpc::CallbackServerContext* const context_;  // the call's, until OnDone
  const std::shared_ptr<WorldHost> host_;
  const std::shared_ptr<TickFanout> fanout_;
  const WatchSettings settings_;
  const std::string watch_id_;
  const WatchLimits limits_;
  std::shared_ptr<WatchStream> self_;  // set by start(), released in OnDone

  mutable Mutex mutex_;
  std::optional<WatchComposer> own_ GAZECAST_GUARDED_BY(mutex_);  // set while on its own
  TickPtr latest_ GAZECAST_GUARDED_BY(mutex_);                    // the newest tick heard
  // View messages to write, each with when its awaited events were decided (if any).
  struct Queued {
    grpc::ByteBuffer message;
    std::optional<Clock::time_point> decided;
  };
  std::deque<Queued> queued_ GAZECAST_GUARDED_BY(mutex_);
  // On its own: the first tick since its last message with events its requesters await.
  std::optional<Clock::time_point> awaited_since_ GAZECAST_GUARDED_BY(mutex_);
  // The write in flight's: when its awaited events were decided (timed at OnWriteDone).
  std::optional<Clock::time_point> in_flight_decided_ GAZECAST_GUARDED_BY(mutex_);
  grpc::ByteBuffer buffer_;  // the write in flight: set under the mutex while none is
  std::optional<grpc::Status> end_status_ GAZECAST_GUARDED_BY(mutex_);
  // A Finish asked for while a write was in flight: OnWriteDone issues it.
  std::optional<grpc::Status> deferred_finish_ GAZECAST_GUARDED_BY(mutex_);
  bool in_flight_ GAZECAST_GUARDED_BY(mutex_) = false;
  bool cancelled_ GAZECAST_GUARDED_BY(mutex_) = false;
  // When the write in flight started: a client that takes no message for
  // limits_.stall_s has stopped reading.
  Clock::time_point write_started_ GAZECAST_GUARDED_BY(mutex_);
  bool finishing_ GAZECAST_GUARDED_BY(mutex_) = false;
  bool done_ GAZECAST_GUARDED_BY(mutex_) = false;
};

}  // namespace gazecast::service
