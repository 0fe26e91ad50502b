#include "tick_fanout.hpp"

#include <algorithm>

namespace gazecast::service {

TickFanout::TickFanout(Strand strand, std::string world_id, std::size_t max_watchers,
                       std::shared_ptr<Metrics> metrics, std::shared_ptr<TaskRunner> runner)
    : strand_(std::move(strand)),
      world_id_(std::move(world_id)),
      max_watchers_(max_watchers),
      metrics_(std::move(metrics)),
      runner_(std::move(runner)) {}

void TickFanout::deliverToAll(const TickPtr& tick) {
  later_.clear();
  for (const auto& watcher : watchers_) {
    if (!tick->events.empty() && watcher->awaits(*tick)) {
      watcher->deliver(tick);
    } else {
      later_.push_back(watcher.get());
    }
  }
  // Below this many watchers a tick's fan-out is cheaper than waking another thread.
  constexpr std::size_t kWatchersPerTask = 16;
  if (!runner_ || runner_->threads() < 2 || later_.size() < 2 * kWatchersPerTask) {
    for (WatchSink* watcher : later_) watcher->deliver(tick);
    return;
  }
  // Contiguous slices, a few per thread so that a slow one (a large write) is evened out.
  const std::size_t tasks =
      std::min(later_.size() / kWatchersPerTask, static_cast<std::size_t>(runner_->threads()) * 4);
  const auto slice = [&](std::size_t task) {
    const std::size_t begin = later_.size() * task / tasks;
    const std::size_t end = later_.size() * (task + 1) / tasks;
    for (std::size_t i = begin; i < end; ++i) later_[i]->deliver(tick);
  };
  runner_->run(tasks, TaskFn(slice));
}

void TickFanout::onTick(const StepResult& result) {
  assertOnStrand(strand_);
  // Every distinct watched set is serialised here, once, so the tick is final when shared
  // (encodeTick skips the sets it has already; no set is copied).
  watched_sets_.clear();
  TickNeeds needs;
  for (const auto& w : watchers_) {
    watched_sets_.push_back(&w->characters());
    const TickNeeds own = needsOf(*w);
    if (own.keys != nullptr) needs.keys = own.keys;
    needs.frame_entries = needs.frame_entries || own.frame_entries;
  }
  last_tick_ = encodeTick(result, watched_sets_, needs);
  deliverToAll(last_tick_);
}

void TickFanout::onClose(const StepResult& last_events, Reason reason) {
  assertOnStrand(strand_);
  closed_ = true;
  const grpc::Status status =
      reason == Reason::kWorldDeleted
          ? grpc::Status(grpc::StatusCode::NOT_FOUND, "world '" + world_id_ + "' was deleted")
          : grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");
  const TickPtr last = closingTick(last_tick_, last_events, keys_);
  for (const auto& watcher : watchers_) watcher->deliver(withFrames(last, watcher->characters()));
  for (const auto& watcher : watchers_) watcher->end(status);
  metrics_->watchers -= static_cast<std::int64_t>(watchers_.size());
  watchers_.clear();
}

grpc::Status TickFanout::addWatcher(const std::shared_ptr<WatchSink>& sink) {
  assertOnStrand(strand_);
  if (closed_) return {grpc::StatusCode::UNAVAILABLE, "world '" + world_id_ + "' is closed"};
  if (watchers_.size() >= max_watchers_) {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED, "the world has its limit of watchers"};
  }
  watchers_.push_back(sink);
  metrics_->watchers += 1;
  if (last_tick_) {
    // A late joiner starts from the current state.
    last_tick_ = withFrames(last_tick_, sink->characters());
    last_tick_ = withNeeds(last_tick_, needsOf(*sink));
    sink->deliver(last_tick_);
  }
  return grpc::Status::OK;
}

void TickFanout::removeWatcher(const WatchSink* sink) {
  assertOnStrand(strand_);
  metrics_->watchers -= static_cast<std::int64_t>(
      std::erase_if(watchers_, [&](const auto& w) { return w.get() == sink; }));
}

WatchSink* TickFanout::findWatcher(const std::string& watch_id) const {
  assertOnStrand(strand_);
  for (const auto& w : watchers_) {
    if (w->watchId() == watch_id) return w.get();
  }
  return nullptr;
}

std::size_t TickFanout::watcherCount() const {
  assertOnStrand(strand_);
  return watchers_.size();
}

}  // namespace gazecast::service
