#include "watch_stream.hpp"

#include "log.hpp"

#include <cmath>

namespace gazecast::service {

WatchStream* WatchStream::start(std::shared_ptr<WorldHost> host, std::shared_ptr<TickFanout> fanout,
                                const pb::WatchRequest& request, std::size_t max_backlog,
                                OpenCalls& open_calls) {
  auto stream = std::make_shared<WatchStream>(host, fanout, request, max_backlog, open_calls);
  stream->self_ = stream;
  host->post([host, fanout, stream] {
    if (host->closed()) {
      stream->end({grpc::StatusCode::UNAVAILABLE, "world '" + host->id() + "' is closed"});
      return;
    }
    for (const std::string& id : stream->characters_) {
      if (host->world().findBody(id) == nullptr) {
        stream->end({grpc::StatusCode::NOT_FOUND,
                     "character_ids: character '" + id + "' is not in world '" + host->id() + "'"});
        return;
      }
    }
    if (grpc::Status refused = fanout->addWatcher(stream); !refused.ok()) {
      stream->end(refused);
    }
  });
  return stream.get();
}

WatchStream::WatchStream(std::shared_ptr<WorldHost> host, std::shared_ptr<TickFanout> fanout,
                         const pb::WatchRequest& request, std::size_t max_backlog,
                         OpenCalls& open_calls)
    : open_call_(open_calls),
      host_(std::move(host)),
      fanout_(std::move(fanout)),
      characters_(request.character_ids().begin(), request.character_ids().end()),
      compact_(request.encoding() == pb::FRAME_ENCODING_COMPACT),
      requesters_(request.requesters().begin(), request.requesters().end()),
      max_backlog_(max_backlog) {
  if (request.rate_hz() > 0.0) {
    ticks_per_message_ = std::max<std::int64_t>(
        1,
        static_cast<std::int64_t>(std::ceil(host_->worldDef().tick_hz / request.rate_hz() - 1e-9)));
  }
}

void WatchStream::perform(const Action& action) {
  if (action.write) StartWrite(&buffer_);
  if (action.finish) Finish(*action.finish);
}

void WatchStream::deliver(const TickPtr& tick) {
  const auto keep = shared_from_this();
  Action action;
  {
    MutexLock lock(mutex_);
    if (done_ || finishing_) return;
    latest_ = tick;
    // What earlier ticks left unsent: the backlog. One tick's own output never counts, so a
    // watcher that keeps up is never ended, however much a tick brings (R27: a crowd's
    // first tick makes every character aware of every other).
    const std::size_t behind = pending_.count;
    for (std::size_t i = 0; i < tick->events.size(); ++i) {
      if (!requesters_.contains(tick->events[i].requester())) continue;
      tick->events_wire.appendTo(pending_.events, i);
      ++pending_.count;
    }
    if (compact_) {
      queueCompactAwarenessLocked(*tick);
    } else if (characters_.empty()) {  // every character's: the tick's bytes as they are
      pending_.awareness += tick->awareness_wire.wire;
      pending_.count += tick->awareness.size();
    } else {
      for (std::size_t i = 0; i < tick->awareness.size(); ++i) {
        if (!watches(tick->awareness[i].character_id())) continue;
        tick->awareness_wire.appendTo(pending_.awareness, i);
        ++pending_.count;
      }
    }
    if (characters_.empty()) {
      pending_.contacts += tick->contacts_wire.wire;
      pending_.count += tick->contacts.size();
    } else {
      for (std::size_t i = 0; i < tick->contacts.size(); ++i) {
        const pb::ContactChange& c = tick->contacts[i];
        if (!watches(c.a()) && !watches(c.b())) continue;
        tick->contacts_wire.appendTo(pending_.contacts, i);
        ++pending_.count;
      }
    }
    if (behind > max_backlog_) {
      // Events are never dropped silently: end the stream; the client can watch again.
      action = finishLocked(
          grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                       "watcher fell behind by more than " + std::to_string(max_backlog_) +
                           " events; watch again to resume from the current state"));
    } else {
      action = nextLocked();
    }
  }
  perform(action);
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
    action = ok ? nextLocked()
                : finishLocked(grpc::Status(grpc::StatusCode::CANCELLED, "stream closed"));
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
  }
  host_->post([fanout = fanout_, self = shared_from_this()] { fanout->removeWatcher(self.get()); });
  self_.reset();
}

WatchStream::Action WatchStream::finishLocked(grpc::Status status) {
  if (finishing_) return {};
  finishing_ = true;
  if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
    log::warn("watcher ended", {{"world", host_->id()}, {"status", status.error_message()}});
  }
  return {false, std::move(status)};
}

// The newest frames with every pending event, when no write is in flight and the watcher's
// rate allows; a slow reader thus skips frames but never queues them.
WatchStream::Action WatchStream::nextLocked() {
  if (in_flight_ || finishing_ || done_) return {};
  if (!latest_) return end_status_ ? finishLocked(*end_status_) : Action{};
  const bool fresh = latest_->tick != last_sent_tick_;
  const bool due =
      fresh && (last_sent_tick_ < 0 || latest_->tick - last_sent_tick_ >= ticks_per_message_);
  const bool flush_for_end = end_status_ && (fresh || pending_.count > 0);
  if (!due && !flush_for_end) return end_status_ ? finishLocked(*end_status_) : Action{};

  static const TickData::Frames kNoFrames{std::make_shared<const std::string>(), 0};
  const TickData::Frames frames = compact_ ? kNoFrames : latest_->framesOf(characters_);
  const std::size_t frame_count = compact_ ? encodeCompactLocked() : frames.count;
  const auto skipped = last_sent_tick_ < 0 ? 0
                                           : static_cast<std::uint32_t>(std::max<std::int64_t>(
                                                 0, latest_->tick - last_sent_tick_ - 1));
  buffer_ = watchMessage(*latest_, frames, pending_, skipped, last_sent_tick_ < 0,
                         compact_ ? &compact_frames_ : nullptr);
  pending_.clear();
  host_->metrics().frames_sent += frame_count;
  host_->metrics().frames_skipped += skipped;
  last_sent_tick_ = latest_->tick;
  in_flight_ = true;
  return {true, std::nullopt};
}

void WatchStream::queueCompactAwarenessLocked(const TickData& tick) {
  if (!tick.quantised) return;  // a world closing before its first tick has none
  for (std::size_t i = 0; i < tick.awareness.size(); ++i) {
    if (!watches(tick.awareness[i].character_id())) continue;
    encoder_.queueAwareness(*tick.quantised, i, &compact_frames_);
    ++pending_.count;
  }
}

// compact_frames_ holds the ids and awareness changes queued since the last message; the
// records join them.
std::size_t WatchStream::encodeCompactLocked() {
  compact::StreamEncoder::agesAt(latest_->tick, &compact_frames_);
  if (!latest_->quantised) return 0;
  const compact::TickFrames& tick = *latest_->quantised;
  if (characters_.empty()) {
    encoder_.encodeAll(tick, &compact_frames_);
    return tick.frames.size();
  }
  indices_.clear();
  const auto& frames = latest_->frames->frames();
  for (int i = 0; i < frames.size(); ++i) {
    if (characters_.contains(frames[i].character_id()))
      indices_.push_back(static_cast<std::uint32_t>(i));
  }
  encoder_.encode(tick, indices_, {}, &compact_frames_);
  return indices_.size();
}

}  // namespace gazecast::service
