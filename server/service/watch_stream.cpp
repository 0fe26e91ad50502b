#include "watch_stream.hpp"

#include "auth.hpp"
#include "log.hpp"

#include <utility>

namespace gazecast::service {

namespace {

// View messages a watcher may hold unwritten (besides the one in flight) before it leaves
// its view: a reader that slow skips frames on its own instead.
constexpr std::size_t kMaxQueued = 2;

}  // namespace

WatchStream* WatchStream::start(grpc::CallbackServerContext* context,
                                std::shared_ptr<WorldHost> host, std::shared_ptr<TickFanout> fanout,
                                WatchSettings settings, WatchLimits limits, OpenCalls& open_calls) {
  auto stream =
      std::make_shared<WatchStream>(context, host, fanout, std::move(settings), limits, open_calls);
  stream->self_ = stream;
  host->post([host, fanout, stream] {
    if (host->closed()) {
      stream->end({grpc::StatusCode::UNAVAILABLE, "world '" + host->id() + "' is closed"});
      return;
    }
    for (const std::string& id : stream->settings_.characters) {
      if (host->world().findBody(id) == nullptr) {
        stream->end({grpc::StatusCode::NOT_FOUND,
                     "character_ids: character '" + id + "' is not in world '" + host->id() + "'"});
        return;
      }
    }
    if (const auto& area = stream->settings_.area) {
      if (grpc::Status missing = checkCentre(*area, host->world(), host->id()); !missing.ok()) {
        stream->end(missing);
        return;
      }
    }
    if (grpc::Status refused = fanout->addWatcher(stream); !refused.ok()) {
      stream->end(refused);
    }
  });
  return stream.get();
}

WatchStream::WatchStream(grpc::CallbackServerContext* context, std::shared_ptr<WorldHost> host,
                         std::shared_ptr<TickFanout> fanout, WatchSettings settings,
                         WatchLimits limits, OpenCalls& open_calls)
    : open_call_(open_calls),
      context_(context),
      host_(std::move(host)),
      fanout_(std::move(fanout)),
      settings_(std::move(settings)),
      watch_id_(newToken()),
      limits_(limits) {
  MutexLock lock(mutex_);
  own_.emplace(settings_, host_->worldDef().tick_hz);
}

void WatchStream::perform(const Action& action, From from) {
  if (action.cancel) context_->TryCancel();
  if (action.write) {
    // Interactive first, to the socket: a tick writes its awaited events itself, and leaves
    // the bulk to the io threads. buffer_ stays put until OnWriteDone, and a Finish waits
    // for it (the write is in flight from now on).
    if (from == From::kTick && !action.awaited) {
      host_->postOffStrand([self = shared_from_this()] { self->StartWrite(&self->buffer_); });
    } else {
      StartWrite(&buffer_);
    }
  }
  if (action.finish) Finish(*action.finish);
}

std::optional<WatchStream::Action> WatchStream::hearLocked(const TickPtr& tick) {
  // Ending (its last write not yet taken): nothing more is heard, but a client that never
  // takes that write is still let go.
  if (deferred_finish_) return cancelIfStalledLocked();
  latest_ = tick;
  if (!awaited_since_ && settings_.awaits(*tick)) awaited_since_ = tick->decided_at;
  const std::size_t behind = own_->hear(*tick);
  if (behind <= limits_.max_backlog) return std::nullopt;
  // Events are never dropped silently. A client that still reads gets them all, however
  // slowly, up to the hard limit; one that has stopped reading is ended (it can watch
  // again, from the current state).
  const bool stalled = stalledLocked();
  if (!stalled && behind <= WatchLimits::kHardFactor * limits_.max_backlog) return std::nullopt;
  const std::string why =
      stalled ? "its client took no message for " + std::to_string(limits_.stall_s) + " s with " +
                    std::to_string(behind) + " events waiting"
              : "it fell behind by more than " +
                    std::to_string(WatchLimits::kHardFactor * limits_.max_backlog) + " events";
  Action ended = finishLocked(
      grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                   "watcher ended: " + why + "; watch again to resume from the current state"));
  if (stalled) ended.cancel = cancelIfStalledLocked().cancel;
  return ended;
}

bool WatchStream::stalledLocked() const {
  return in_flight_ &&
         Clock::now() - write_started_ >= std::chrono::duration<double>(limits_.stall_s);
}

WatchStream::Action WatchStream::cancelIfStalledLocked() {
  // A write its client never takes would hold the stream (and the Finish behind it) open:
  // the call is cancelled, which fails the write.
  if (cancelled_ || !stalledLocked()) return {};
  cancelled_ = true;
  host_->metrics().watchers_stalled += 1;
  Action cancel;
  cancel.cancel = true;
  return cancel;
}

void WatchStream::deliver(const TickPtr& tick) {
  const auto keep = shared_from_this();
  Action action;
  {
    MutexLock lock(mutex_);
    if (done_ || finishing_ || !own_) return;
    std::optional<Action> ended = hearLocked(tick);
    action = ended ? *ended : nextLocked();
  }
  perform(action, From::kTick);
}

bool WatchStream::deliverAndJoin(const TickPtr& tick, const WatchComposer* view,
                                 const compact::Keys& keys, std::optional<WatchComposer>* founder) {
  const auto keep = shared_from_this();
  Action action;
  bool joined = false;
  {
    MutexLock lock(mutex_);
    if (done_ || finishing_ || !own_) return false;
    if (std::optional<Action> ended = hearLocked(tick)) {
      action = *ended;
    } else if (in_flight_ || !queued_.empty() || end_status_ || !own_->due(*tick)) {
      action = nextLocked();
    } else {
      // Idle and due: this message brings its client to the view's state (the view's ids
      // too), so the view's next message is its next.
      if (view != nullptr) own_->nameAsIn(*view, keys);
      if (std::optional<WireMessage> m = own_->compose(*tick, watch_id_)) {
        action = writeLocked(toByteBuffer(*m), own_->lastFrames(), own_->lastSkipped(),
                             std::exchange(awaited_since_, std::nullopt));
        if (view == nullptr) founder->emplace(std::move(*own_));
        own_.reset();
        joined = true;
      }
    }
  }
  perform(action, From::kTick);
  return joined;
}

void WatchStream::update(const WatchSettings::Change& change) {
  MutexLock lock(mutex_);
  if (own_) own_->update(change);
}

bool WatchStream::lagging() const {
  MutexLock lock(mutex_);
  return queued_.size() >= kMaxQueued;
}

void WatchStream::detach(const WatchComposer& view) {
  MutexLock lock(mutex_);
  own_.emplace(view);
}

void WatchStream::send(const grpc::ByteBuffer& message, std::size_t frames, std::uint32_t skipped,
                       std::optional<Clock::time_point> decided) {
  const auto keep = shared_from_this();
  Action action;
  {
    MutexLock lock(mutex_);
    if (done_ || finishing_ || deferred_finish_) return;
    if (in_flight_) {
      queued_.push_back({message, decided});  // the buffer's slices, shared
      countSent(frames, skipped);
      return;
    }
    action = writeLocked(message, frames, skipped, decided);
  }
  perform(action, From::kTick);
}

void WatchStream::end(grpc::Status status) {
  const auto keep = shared_from_this();
  Action action;
  {
    MutexLock lock(mutex_);
    end_status_ = std::move(status);
    action = nextLocked();
  }
  perform(action);
}

void WatchStream::OnWriteDone(bool ok) {
  const auto keep = shared_from_this();
  Action action;
  {
    MutexLock lock(mutex_);
    in_flight_ = false;
    if (const auto decided = std::exchange(in_flight_decided_, std::nullopt); decided && ok) {
      host_->metrics().event_written.record(
          std::chrono::duration<double>(Clock::now() - *decided).count());
    }
    if (deferred_finish_) {
      action = finishLocked(*std::exchange(deferred_finish_, std::nullopt));
    } else {
      action = ok ? nextLocked()
                  : finishLocked(grpc::Status(grpc::StatusCode::CANCELLED, "stream closed"));
    }
  }
  perform(action);
}

void WatchStream::OnCancel() {
  const auto keep = shared_from_this();
  Action action;
  {
    MutexLock lock(mutex_);
    action = finishLocked(grpc::Status::CANCELLED);
  }
  perform(action);
}

void WatchStream::OnDone() {
  {
    MutexLock lock(mutex_);
    done_ = true;
    queued_.clear();
  }
  host_->post([fanout = fanout_, self = shared_from_this()] { fanout->removeWatcher(self.get()); });
  self_.reset();
}

WatchStream::Action WatchStream::finishLocked(grpc::Status status) {
  if (finishing_) return {};
  if (in_flight_) {
    // A write is in flight, or about to start on another thread (perform runs unlocked):
    // Finish must not overtake its StartWrite. OnWriteDone finishes.
    if (!deferred_finish_) {
      logEnd(status);
      deferred_finish_ = std::move(status);
    }
    return {};
  }
  finishing_ = true;
  logEnd(status);
  return {false, std::move(status)};
}

void WatchStream::logEnd(const grpc::Status& status) const {
  if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
    log::warn("watcher ended", {{"world", host_->id()}, {"status", status.error_message()}});
  }
}

void WatchStream::countSent(std::size_t frames, std::uint32_t skipped) const {
  host_->metrics().frames_sent += frames;
  host_->metrics().frames_skipped += skipped;
}

WatchStream::Action WatchStream::writeLocked(grpc::ByteBuffer message, std::size_t frames,
                                             std::uint32_t skipped,
                                             std::optional<Clock::time_point> decided) {
  buffer_ = std::move(message);
  countSent(frames, skipped);
  return startWriteLocked(decided);
}

WatchStream::Action WatchStream::startWriteLocked(std::optional<Clock::time_point> decided) {
  in_flight_ = true;
  in_flight_decided_ = decided;
  write_started_ = Clock::now();
  Action write;
  write.write = true;
  write.awaited = decided.has_value();
  return write;
}

WatchStream::Action WatchStream::endIfAskedLocked() {
  return end_status_ ? finishLocked(*end_status_) : Action{};
}

WatchStream::Action WatchStream::nextLocked() {
  if (in_flight_ || finishing_ || done_) return {};
  if (!queued_.empty()) {
    // A view's message, counted when it was queued.
    buffer_ = std::move(queued_.front().message);
    const auto decided = queued_.front().decided;
    queued_.pop_front();
    return startWriteLocked(decided);
  }
  if (!own_ || !latest_) return endIfAskedLocked();  // in a view: its messages come to it
  // The newest frames with every pending entry, when the rate allows; a slow reader thus
  // skips frames but never queues them.
  const bool fresh = latest_->tick != own_->lastSentTick();
  const bool flush_for_end = end_status_ && (fresh || own_->pending());
  if (!own_->due(*latest_) && !flush_for_end) return endIfAskedLocked();
  std::optional<WireMessage> m = own_->compose(*latest_, watch_id_, end_status_.has_value());
  if (!m) return {};  // nothing to send: no frame due or affordable
  return writeLocked(toByteBuffer(*m), own_->lastFrames(), own_->lastSkipped(),
                     std::exchange(awaited_since_, std::nullopt));
}

}  // namespace gazecast::service
