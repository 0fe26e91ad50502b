#pragma once
// WatchStream: the reactor of one Watch call. The fan-out delivers ticks on the world's
// strand; gRPC calls OnWriteDone and OnCancel on its own threads; one mutex orders them,
// and gRPC is only called (StartWrite, Finish) with it released, since a reaction may run
// inline; so Finish waits for the write in flight (it must not overtake its StartWrite).
// One write in flight: each tick replaces the frames waiting to go (latest-wins), events
// and awareness changes accumulate until sent.

#include "open_calls.hpp"
#include "thread_annotations.hpp"
#include "tick_fanout.hpp"

#include <grpcpp/support/server_callback.h>

#include <atomic>
#include <memory>
#include <optional>
#include <unordered_set>
#include <vector>

namespace gazecast::service {

class WatchStream final : public grpc::ServerWriteReactor<grpc::ByteBuffer>,
                          public WatchSink,
                          public std::enable_shared_from_this<WatchStream> {
 public:
  /// Makes the stream and registers it with the world's fan-out; it owns itself until
  /// OnDone, like every reactor of the service.
  /// `area` is the request's, checked.
  static WatchStream* start(std::shared_ptr<WorldHost> host, std::shared_ptr<TickFanout> fanout,
                            const pb::WatchRequest& request, std::optional<AreaOfInterest> area,
                            std::size_t max_backlog, OpenCalls& open_calls);

  const CharacterSet& characters() const override { return characters_; }
  bool compact() const override { return compact_; }
  bool selective() const override { return selective_; }
  const std::string& watchId() const override { return watch_id_; }
  void update(std::optional<AreaOfInterest> area, std::optional<double> budget) override
      GAZECAST_EXCLUDES(mutex_);
  bool awaits(const TickData& tick) const override;
  void deliver(const TickPtr& tick) override GAZECAST_EXCLUDES(mutex_);
  void end(grpc::Status status) override GAZECAST_EXCLUDES(mutex_);

  void OnWriteDone(bool ok) override GAZECAST_EXCLUDES(mutex_);
  void OnCancel() override GAZECAST_EXCLUDES(mutex_);
  void OnDone() override;

  WatchStream(std::shared_ptr<WorldHost> host, std::shared_ptr<TickFanout> fanout,
              const pb::WatchRequest& request, std::optional<AreaOfInterest> area,
              std::size_t max_backlog, OpenCalls& open_calls);

 private:
  // What to ask of gRPC once the mutex is released.
  struct Action {
    bool write = false;
    std::optional<grpc::Status> finish;
  };
  void perform(const Action& action);
  bool watches(const std::string& character) const {
    return characters_.empty() || characters_.contains(character);
  }
  Action finishLocked(grpc::Status status) GAZECAST_REQUIRES(mutex_);
  Action nextLocked() GAZECAST_REQUIRES(mutex_);
  /// The latest tick's compact frames into compact_frames_ (those of choice_ when
  /// `chosen`, else every watched character's); returns how many.
  std::size_t encodeCompactLocked(bool chosen) GAZECAST_REQUIRES(mutex_);
  /// The watched characters' frame indices in the latest tick into indices_ (all: null).
  const std::vector<std::uint32_t>* watchedLocked() GAZECAST_REQUIRES(mutex_);
  /// By area and budget: the frames of the next message into choice_; false: wait.
  bool chooseLocked() GAZECAST_REQUIRES(mutex_);
  void queueCompactAwarenessLocked(const TickData& tick) GAZECAST_REQUIRES(mutex_);
  /// The tick's awareness changes that are this watcher's, by index in order: of watched
  /// characters, in the area when there is one.
  const std::vector<std::uint32_t>& awarenessOfLocked(const TickData& tick)
      GAZECAST_REQUIRES(mutex_);
  /// Whether `character` was in the area at the last message (R28: its contacts are sent).
  bool inAreaLocked(const TickData& tick, const std::string& character) const
      GAZECAST_REQUIRES(mutex_);

  OpenCalls::Scope open_call_;
  const std::shared_ptr<WorldHost> host_;
  const std::shared_ptr<TickFanout> fanout_;
  const CharacterSet characters_;
  const bool compact_;
  const std::string watch_id_;
  const bool omit_awareness_;
  std::atomic<bool> selective_;  // read by the fan-out on the strand, set under mutex_
  const std::unordered_set<std::string> requesters_;
  const std::size_t max_backlog_;
  const std::int64_t ticks_per_message_;
  std::shared_ptr<WatchStream> self_;  // set by start(), released in OnDone

  Mutex mutex_;
  TickPtr latest_ GAZECAST_GUARDED_BY(mutex_);
  WireBatch pending_ GAZECAST_GUARDED_BY(mutex_);  // entries not yet sent (R28: contacts too)
  std::int64_t last_sent_tick_ GAZECAST_GUARDED_BY(mutex_) = -1;
  compact::StreamEncoder encoder_ GAZECAST_GUARDED_BY(mutex_);
  // The next message's compact part: the ids and awareness changes queued since the last.
  pb::CompactFrames compact_frames_ GAZECAST_GUARDED_BY(mutex_);
  std::vector<std::uint32_t> indices_ GAZECAST_GUARDED_BY(mutex_);  // scratch of nextLocked
  FrameSelector selector_ GAZECAST_GUARDED_BY(mutex_);
  FrameSelector::Choice choice_ GAZECAST_GUARDED_BY(mutex_);
  std::vector<std::uint32_t> area_members_ GAZECAST_GUARDED_BY(mutex_);       // keys, ascending
  std::vector<std::uint32_t> awareness_indices_ GAZECAST_GUARDED_BY(mutex_);  // scratch
  grpc::ByteBuffer buffer_;  // the write in flight: set under the mutex while none is
  std::optional<grpc::Status> end_status_ GAZECAST_GUARDED_BY(mutex_);
  // A Finish asked for while a write was in flight: OnWriteDone issues it.
  std::optional<grpc::Status> deferred_finish_ GAZECAST_GUARDED_BY(mutex_);
  bool in_flight_ GAZECAST_GUARDED_BY(mutex_) = false;
  bool finishing_ GAZECAST_GUARDED_BY(mutex_) = false;
  bool done_ GAZECAST_GUARDED_BY(mutex_) = false;
};

}  // namespace gazecast::service
