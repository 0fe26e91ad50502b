#include "watch_stream.hpp"

#include "auth.hpp"
#include "log.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace gazecast::service {

namespace {

std::int64_t ticksPerMessage(double tick_hz, double rate_hz) {
  if (rate_hz <= 0.0) return 1;
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(tick_hz / rate_hz - 1e-9)));
}

}  // namespace

WatchStream* WatchStream::start(std::shared_ptr<WorldHost> host, std::shared_ptr<TickFanout> fanout,
                                const pb::WatchRequest& request, std::optional<AreaOfInterest> area,
                                std::size_t max_backlog, OpenCalls& open_calls) {
  auto stream = std::make_shared<WatchStream>(host, fanout, request, area, max_backlog, open_calls);
  stream->self_ = stream;
  host->post([host, fanout, stream, area = std::move(area)] {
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
    if (area) {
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

WatchStream::WatchStream(std::shared_ptr<WorldHost> host, std::shared_ptr<TickFanout> fanout,
                         const pb::WatchRequest& request, std::optional<AreaOfInterest> area,
                         std::size_t max_backlog, OpenCalls& open_calls)
    : open_call_(open_calls),
      host_(std::move(host)),
      fanout_(std::move(fanout)),
      characters_(request.character_ids().begin(), request.character_ids().end()),
      compact_(request.encoding() == pb::FRAME_ENCODING_COMPACT),
      watch_id_(newToken()),
      omit_awareness_(request.omit_awareness()),
      selective_(area.has_value() || request.max_bytes_per_s() > 0.0),
      requesters_(request.requesters().begin(), request.requesters().end()),
      max_backlog_(max_backlog),
      ticks_per_message_(ticksPerMessage(host_->worldDef().tick_hz, request.rate_hz())),
      selector_(ticks_per_message_, host_->worldDef().tick_hz) {
  selector_.setArea(std::move(area));
  selector_.setBudget(request.max_bytes_per_s());
}

void WatchStream::update(std::optional<AreaOfInterest> area, std::optional<double> budget) {
  MutexLock lock(mutex_);
  selector_.setArea(std::move(area));
  if (budget) selector_.setBudget(*budget);
  selective_ = selector_.selective();
}

void WatchStream::perform(const Action& action) {
  if (action.write) StartWrite(&buffer_);
  if (action.finish) Finish(*action.finish);
}

bool WatchStream::awaits(const TickData& tick) const {
  return std::any_of(tick.events.begin(), tick.events.end(), [&](const pb::RequestEvent& e) {
    return requesters_.contains(e.requester());
  });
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
    if (omit_awareness_) {
      // frames and events only
    } else if (compact_) {
      queueCompactAwarenessLocked(*tick);
    } else if (characters_.empty() && !selector_.hasArea()) {
      // Every character's: the tick's bytes as they are.
      pending_.awareness += tick->awareness_wire.wire;
      pending_.count += tick->awareness.size();
    } else {
      for (const std::uint32_t i : awarenessOfLocked(*tick)) {
        tick->awareness_wire.appendTo(pending_.awareness, i);
        ++pending_.count;
      }
    }
    if (characters_.empty() && !selector_.hasArea()) {
      pending_.contacts += tick->contacts_wire.wire;
      pending_.count += tick->contacts.size();
    } else {
      for (std::size_t i = 0; i < tick->contacts.size(); ++i) {
        const pb::ContactChange& c = tick->contacts[i];
        if (!watches(c.a()) && !watches(c.b())) continue;
        if (selector_.hasArea() && !inAreaLocked(*tick, c.a()) && !inAreaLocked(*tick, c.b()))
          continue;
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
  }
  host_->post([fanout = fanout_, self = shared_from_this()] { fanout->removeWatcher(self.get()); });
  self_.reset();
}

WatchStream::Action WatchStream::finishLocked(grpc::Status status) {
  if (finishing_) return {};
  if (in_flight_) {
    // A write is in flight, or about to start on another thread (perform runs unlocked):
    // Finish must not overtake its StartWrite. OnWriteDone finishes.
    if (!deferred_finish_) deferred_finish_ = std::move(status);
    return {};
  }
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

  // By area or budget (once the tick has what that needs: a watch updated to choose
  // starts with the next tick).
  const bool choosing =
      selective_ && latest_->quantised &&
      (compact_ || latest_->frame_entries.size() == latest_->quantised->frames.size());
  const bool with_frames = !choosing || chooseLocked();
  if (!with_frames && !end_status_) return {};  // nothing to send: no frame due or affordable

  static const TickData::Frames kNoFrames{std::make_shared<const std::string>(), 0};
  TickData::Frames frames = kNoFrames;
  std::size_t frame_count = 0;
  if (compact_) {
    compact::StreamEncoder::agesAt(latest_->tick, &compact_frames_);
    if (with_frames) frame_count = encodeCompactLocked(choosing);
  } else if (choosing && with_frames) {
    auto chosen = std::make_shared<std::string>();
    for (const std::uint32_t i : choice_.send) latest_->frame_entries.appendTo(*chosen, i);
    frames = {std::move(chosen), choice_.send.size()};
    frame_count = choice_.send.size();
  } else if (!choosing) {
    frames = latest_->framesOf(characters_);
    frame_count = frames.count;
  }
  const auto skipped = last_sent_tick_ < 0 ? 0
                                           : static_cast<std::uint32_t>(std::max<std::int64_t>(
                                                 0, latest_->tick - last_sent_tick_ - 1));
  const bool first = last_sent_tick_ < 0;
  buffer_ = watchMessage(*latest_, frames, pending_, skipped, first,
                         compact_ ? &compact_frames_ : nullptr, first ? watch_id_ : "");
  if (choosing) {
    if (!with_frames) choice_ = {};
    selector_.sent(*latest_, choice_, buffer_.Length());
    area_members_.clear();
    for (const auto* list : {&choice_.send, &choice_.kept}) {
      for (const std::uint32_t i : *list) {
        area_members_.push_back(latest_->quantised->character_keys[i]);
      }
    }
    std::sort(area_members_.begin(), area_members_.end());
  }
  pending_.clear();
  host_->metrics().frames_sent += frame_count;
  host_->metrics().frames_skipped += skipped;
  last_sent_tick_ = latest_->tick;
  in_flight_ = true;
  return {true, std::nullopt};
}

void WatchStream::queueCompactAwarenessLocked(const TickData& tick) {
  if (!tick.quantised) return;  // a world closing before its first tick has none
  for (const std::uint32_t i : awarenessOfLocked(tick)) {
    encoder_.queueAwareness(*tick.quantised, i, &compact_frames_);
    ++pending_.count;
  }
}

const std::vector<std::uint32_t>& WatchStream::awarenessOfLocked(const TickData& tick) {
  awareness_indices_.clear();
  if (selector_.hasArea()) {
    // The characters in the area at the last message (those sent or held back), each
    // one's changes found by key, then put back in order of occurrence.
    if (!tick.quantised) return awareness_indices_;
    const auto& by_character = tick.quantised->awareness_by_character;
    for (const std::uint32_t member : area_members_) {
      auto it = std::lower_bound(by_character.begin(), by_character.end(),
                                 std::pair<std::uint32_t, std::uint32_t>{member, 0});
      for (; it != by_character.end() && it->first == member; ++it) {
        if (watches(tick.awareness[it->second].character_id()))
          awareness_indices_.push_back(it->second);
      }
    }
    std::sort(awareness_indices_.begin(), awareness_indices_.end());
    return awareness_indices_;
  }
  for (std::size_t i = 0; i < tick.awareness.size(); ++i) {
    if (watches(tick.awareness[i].character_id()))
      awareness_indices_.push_back(static_cast<std::uint32_t>(i));
  }
  return awareness_indices_;
}

bool WatchStream::inAreaLocked(const TickData& tick, const std::string& character) const {
  if (!tick.quantised) return false;
  // The area's characters at the last message, by key; their ids from this tick's names
  // (one that has left the world is in none of them).
  return std::any_of(area_members_.begin(), area_members_.end(), [&](std::uint32_t member) {
    const std::string* id = tick.quantised->findName(member);
    return id != nullptr && *id == character;
  });
}

const std::vector<std::uint32_t>* WatchStream::watchedLocked() {
  if (characters_.empty()) return nullptr;
  indices_.clear();
  const auto& frames = latest_->frames->frames();
  for (int i = 0; i < frames.size(); ++i) {
    if (characters_.contains(frames[i].character_id()))
      indices_.push_back(static_cast<std::uint32_t>(i));
  }
  return &indices_;
}

bool WatchStream::chooseLocked() {
  // What the message holds besides frames: its framing (at most this much), the queued
  // entries, and a compact stream's queued ids and awareness changes.
  constexpr std::size_t kFramingBytes = 96;
  const std::size_t fixed = kFramingBytes + pending_.awareness.size() + pending_.events.size() +
                            pending_.contacts.size() +
                            (compact_ ? compact_frames_.ByteSizeLong() : 0);
  const TickData& tick = *latest_;
  const compact::StreamEncoder* encoder = &encoder_;  // the lambda runs with the mutex held
  const auto cost = [&](std::uint32_t i) -> std::size_t {
    return compact_ ? encoder->recordBytes(*tick.quantised, i) : tick.frame_entries.sizeOf(i);
  };
  return selector_.choose(tick, watchedLocked(), cost, fixed, pending_.count > 0, choice_);
}

// compact_frames_ holds the ids and awareness changes queued since the last message; the
// records join them: the chosen ones, or every watched character's.
std::size_t WatchStream::encodeCompactLocked(bool chosen) {
  if (!latest_->quantised) return 0;
  const compact::TickFrames& tick = *latest_->quantised;
  if (chosen) {
    encoder_.encode(tick, choice_.send, choice_.kept, &compact_frames_);
    return choice_.send.size();
  }
  const std::vector<std::uint32_t>* watched = watchedLocked();
  if (watched == nullptr) {
    encoder_.encodeAll(tick, &compact_frames_);
    return tick.frames.size();
  }
  encoder_.encode(tick, *watched, {}, &compact_frames_);
  return watched->size();
}

}  // namespace gazecast::service
