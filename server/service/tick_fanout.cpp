#include "tick_fanout.hpp"

#include <algorithm>

namespace gazecast::service {

TickFanout::TickFanout(Strand strand, std::string world_id, std::size_t max_watchers,
                       std::shared_ptr<Metrics> metrics, std::shared_ptr<TaskRunner> runner)
    : strand_(std::move(strand)),
      off_strand_(boost::asio::make_strand(strand_.get_inner_executor())),
      world_id_(std::move(world_id)),
      max_watchers_(max_watchers),
      metrics_(std::move(metrics)),
      runner_(std::move(runner)) {}

bool TickFanout::sameView(const WatchSettings& a, const WatchSettings& b) {
  return a.compact == b.compact && a.omit_awareness == b.omit_awareness && a.rate_hz == b.rate_hz &&
         a.characters == b.characters && a.requesters == b.requesters;
}

TickFanout::View* TickFanout::viewFor(const Member& member, const TickData& tick) {
  for (const auto& view : views_) {
    // A view that composed this tick is at the phase a watcher due now can join.
    if (view->composer.lastSentTick() == tick.tick &&
        sameView(view->composer.settings(), member.settings)) {
      return view.get();
    }
  }
  return nullptr;
}

void TickFanout::forEach(TaskRunner* runner, std::size_t count,
                         const std::function<void(std::size_t)>& work) {
  // Below this many items a tick's work is cheaper than waking another thread.
  constexpr std::size_t kItemsPerTask = 16;
  if (runner == nullptr || runner->threads() < 2 || count < 2 * kItemsPerTask) {
    for (std::size_t i = 0; i < count; ++i) work(i);
    return;
  }
  // Contiguous slices, a few per thread so that a slow one (a large write) is evened out.
  const std::size_t tasks =
      std::min(count / kItemsPerTask, static_cast<std::size_t>(runner->threads()) * 4);
  const auto slice = [&](std::size_t task) {
    const std::size_t end = count * (task + 1) / tasks;
    for (std::size_t i = count * task / tasks; i < end; ++i) work(i);
  };
  runner->run(tasks, TaskFn(slice));
}

void TickFanout::serveOffStrand(const TickPtr& tick,
                                std::vector<std::shared_ptr<WatchSink>> sinks) {
  boost::asio::post(
      off_strand_, [tick, sinks = std::move(sinks), runner = runner_, metrics = metrics_] {
        const auto started = std::chrono::steady_clock::now();
        forEach(runner.get(), sinks.size(), [&](std::size_t i) { sinks[i]->deliver(tick); });
        metrics->off_strand_nanoseconds +=
            static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                           std::chrono::steady_clock::now() - started)
                                           .count());
      });
}

void TickFanout::composeView(View& view, const TickPtr& tick) {
  view.message.reset();
  view.sent_decided.reset();
  // A member still holding earlier messages leaves before this one is made: its copy of
  // the composer is then at the last message it was given.
  for (Member*& member : view.members) {
    if (!member->sink->lagging()) continue;
    member->sink->detach(view.composer);
    member->sink->deliver(tick);  // this tick's entries, on its own from now on
    member->view = nullptr;
    member = nullptr;
  }
  std::erase(view.members, nullptr);
  if (view.members.empty()) return;  // the view is dropped after the tick
  view.composer.hear(*tick);
  if (view.composer.settings().awaits(*tick) && !view.decided) view.decided = tick->decided_at;
  if (!view.composer.due(*tick)) return;
  if (std::optional<WireMessage> m = view.composer.compose(*tick, "")) {
    view.message = toByteBuffer(*m);
    view.frames = view.composer.lastFrames();
    view.skipped = view.composer.lastSkipped();
    view.sent_decided = std::exchange(view.decided, std::nullopt);
  }
}

void TickFanout::sendView(View& view) {
  if (!view.message) return;
  for (Member* member : view.members)
    member->sink->send(*view.message, view.frames, view.skipped, view.sent_decided);
}

void TickFanout::serveAlone(Member& member, const TickPtr& tick) {
  if (!viewable(member.settings)) {
    member.sink->deliver(tick);
    return;
  }
  View* view = viewFor(member, *tick);
  std::optional<WatchComposer> founder;
  if (!member.sink->deliverAndJoin(tick, view ? &view->composer : nullptr, keys_, &founder)) {
    return;
  }
  if (view == nullptr) {
    views_.push_back(std::make_unique<View>(std::move(*founder)));
    view = views_.back().get();
    metrics_->watch_views += 1;
  }
  view->members.push_back(&member);
  member.view = view;
}

void TickFanout::serveAll(const TickPtr& tick) {
  // Who is where as the tick starts (a member leaving its view below is served by it, not
  // again on its own); those awaiting this tick's events first.
  const bool has_events = !tick->events.empty();
  for (auto* list : {&awaited_views_, &view_work_}) list->clear();
  for (auto* list : {&awaited_alone_, &joining_, &member_work_}) list->clear();
  writes_.clear();
  for (const auto& view : views_) {
    const bool awaited = has_events && view->composer.settings().awaits(*tick);
    (awaited ? awaited_views_ : view_work_).push_back(view.get());
  }
  std::vector<std::shared_ptr<WatchSink>> off_strand;
  for (const auto& member : watchers_) {
    if (member->view != nullptr) continue;
    if (member->off_strand) {
      off_strand.push_back(member->sink);
    } else if (has_events && member->settings.awaits(*tick)) {
      awaited_alone_.push_back(member.get());
    } else {
      // Those that can join a view are served on the strand (views change); the others in
      // parallel.
      (viewable(member->settings) ? joining_ : member_work_).push_back(member.get());
    }
  }
  // The watchers that await nothing and share nothing, off the strand.
  if (!off_strand.empty()) serveOffStrand(tick, std::move(off_strand));
  // Interactive first: the views and watchers that await this tick's events, at once.
  for (View* view : awaited_views_) {
    composeView(*view, tick);
    sendView(*view);
  }
  for (Member* member : awaited_alone_) serveAlone(*member, tick);
  // Then the bulk: views compose (each its own), their members are written, and the
  // watchers on their own are served.
  forEach(view_work_.size(), [&](std::size_t i) { composeView(*view_work_[i], tick); });
  for (View* view : view_work_) {
    if (!view->message) continue;
    for (Member* member : view->members) writes_.emplace_back(view, member);
  }
  forEach(writes_.size(), [&](std::size_t i) {
    auto [view, member] = writes_[i];
    member->sink->send(*view->message, view->frames, view->skipped, view->sent_decided);
  });
  forEach(member_work_.size(), [&](std::size_t i) { member_work_[i]->sink->deliver(tick); });
  for (Member* member : joining_) serveAlone(*member, tick);
  dropEmptyViews();
}

void TickFanout::onTick(const StepResult& result) {
  assertOnStrand(strand_);
  // Every distinct set read as it is is serialised here, once, so the tick is final when
  // shared (encodeTick skips the sets it has already; no set is copied).
  watched_sets_.clear();
  TickNeeds needs;
  for (const auto& w : watchers_) {
    if (readsSetFrames(w->settings)) watched_sets_.push_back(&w->settings.characters);
    const TickNeeds own = needsOf(w->settings);
    if (own.keys != nullptr) needs.keys = own.keys;
    needs.frame_entries = needs.frame_entries || own.frame_entries;
  }
  last_tick_ = encodeTick(result, watched_sets_, needs, runner_.get());
  serveAll(last_tick_);
}

void TickFanout::detachAll() {
  for (const auto& view : views_) {
    for (Member* member : view->members) {
      member->sink->detach(view->composer);
      member->view = nullptr;
    }
  }
  metrics_->watch_views -= static_cast<std::int64_t>(views_.size());
  views_.clear();
}

void TickFanout::dropEmptyViews() {
  metrics_->watch_views -= static_cast<std::int64_t>(
      std::erase_if(views_, [](const auto& view) { return view->members.empty(); }));
}

void TickFanout::onClose(const StepResult& last_events, Reason reason) {
  assertOnStrand(strand_);
  closed_ = true;
  const grpc::Status status =
      reason == Reason::kWorldDeleted
          ? grpc::Status(grpc::StatusCode::NOT_FOUND, "world '" + world_id_ + "' was deleted")
          : grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");
  const TickPtr last = closingTick(last_tick_, last_events, keys_);
  detachAll();  // each its own last message
  for (const auto& w : watchers_) {
    const TickPtr own_last = withFramesFor(last, w->settings);
    if (w->off_strand) {  // after the ticks it has still to be served
      boost::asio::post(off_strand_, [sink = w->sink, own_last, status] {
        sink->deliver(own_last);
        sink->end(status);
      });
    } else {
      w->sink->deliver(own_last);
    }
  }
  for (const auto& w : watchers_) {
    if (!w->off_strand) w->sink->end(status);
  }
  metrics_->watchers -= static_cast<std::int64_t>(watchers_.size());
  watchers_.clear();
}

grpc::Status TickFanout::addWatcher(const std::shared_ptr<WatchSink>& sink) {
  assertOnStrand(strand_);
  if (closed_) return {grpc::StatusCode::UNAVAILABLE, "world '" + world_id_ + "' is closed"};
  if (watchers_.size() >= max_watchers_) {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED, "the world has its limit of watchers"};
  }
  const bool off_strand = sink->settings().requesters.empty() && !viewable(sink->settings());
  watchers_.push_back(
      std::make_unique<Member>(Member{sink, sink->settings(), nullptr, off_strand}));
  metrics_->watchers += 1;
  if (last_tick_) {
    // A late joiner starts from the current state, on its own; it joins a view later.
    last_tick_ = withFramesFor(last_tick_, sink->settings());
    last_tick_ = withNeeds(last_tick_, needsOf(sink->settings()));
    sink->deliver(last_tick_);
  }
  return grpc::Status::OK;
}

void TickFanout::removeWatcher(const WatchSink* sink) {
  assertOnStrand(strand_);
  const auto it = std::find_if(watchers_.begin(), watchers_.end(),
                               [&](const auto& w) { return w->sink.get() == sink; });
  if (it == watchers_.end()) return;
  if (View* view = (*it)->view) {
    std::erase(view->members, it->get());
    dropEmptyViews();
  }
  watchers_.erase(it);
  metrics_->watchers -= 1;
}

bool TickFanout::updateWatcher(const std::string& watch_id, const WatchSettings::Change& change) {
  assertOnStrand(strand_);
  for (const auto& w : watchers_) {
    if (w->sink->watchId() != watch_id) continue;
    // An update applies from a tick on: off the strand, from the next one it is served.
    if (View* view = w->view) {  // a changed watcher goes on its own
      w->sink->detach(view->composer);
      std::erase(view->members, w.get());
      w->view = nullptr;
      dropEmptyViews();
    }
    w->settings.apply(change);
    w->sink->update(change);
    return true;
  }
  return false;
}

std::size_t TickFanout::watcherCount() const {
  assertOnStrand(strand_);
  return watchers_.size();
}

}  // namespace gazecast::service
