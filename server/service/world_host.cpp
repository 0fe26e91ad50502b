#include "world_host.hpp"

#include "convert.hpp"

namespace gazecast::service {
namespace {

// A REALTIME world that falls behind runs at most this many ticks at once to catch up, so
// one slow moment cannot starve the other worlds of the thread pool.
constexpr int kMaxCatchUpTicks = 4;

WorldDef worldDefOf(const pb::WorldInfo& info) {
  WorldDef def;
  def.seed = info.seed();
  def.tick_hz = info.tick_hz();
  return def;
}

}  // namespace

WorldHost::WorldHost(boost::asio::io_context& io, pb::WorldInfo info, std::string token,
                     HostLimits limits, std::shared_ptr<Metrics> metrics)
    : id_(info.world_id()),
      token_(std::move(token)),
      clock_(info.clock() == pb::CLOCK_MODE_STEPPED ? pb::CLOCK_MODE_STEPPED
                                                    : pb::CLOCK_MODE_REALTIME),
      tick_hz_(info.tick_hz()),
      limits_(limits),
      metrics_(std::move(metrics)),
      strand_(boost::asio::make_strand(io)),
      timer_(strand_),
      period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(1.0 / info.tick_hz()))),
      world_(worldDefOf(info)) {}

void WorldHost::start() {
  if (clock_ != pb::CLOCK_MODE_REALTIME) return;
  post([self = shared_from_this()] {
    self->next_deadline_ = std::chrono::steady_clock::now() + self->period_;
    self->scheduleTick();
  });
}

void WorldHost::scheduleTick() {
  timer_.expires_at(next_deadline_);
  timer_.async_wait([self = shared_from_this()](const boost::system::error_code& error) {
    if (!error) self->onTimer();
  });
}

// Ticks at fixed deadlines (next = previous + period, so no drift accumulates); a late
// timer catches up in bounded steps and counts the ticks that ran late.
void WorldHost::onTimer() {
  if (closed_) return;
  const auto now = std::chrono::steady_clock::now();
  int ran = 0;
  while (next_deadline_ <= now && ran < kMaxCatchUpTicks) {
    runTicks(1, nullptr);
    next_deadline_ += period_;
    ++ran;
  }
  std::uint64_t late = ran > 1 ? static_cast<std::uint64_t>(ran - 1) : 0;
  if (next_deadline_ <= now) {
    // Still behind after the bounded catch-up: drop the backlog rather than spiral.
    const auto behind = (now - next_deadline_) / period_ + 1;
    late += static_cast<std::uint64_t>(behind);
    next_deadline_ += period_ * behind;
  }
  late_ticks_ += late;
  metrics_->late_ticks += late;
  scheduleTick();
}

bool WorldHost::admitRequest() {
  const double rate = limits_.max_requests_per_s;
  if (rate <= 0.0) return true;
  const auto now = std::chrono::steady_clock::now();
  if (tokens_at_ == std::chrono::steady_clock::time_point{})
    request_tokens_ = rate;  // full at first
  request_tokens_ = std::min(
      rate, request_tokens_ + rate * std::chrono::duration<double>(now - tokens_at_).count());
  tokens_at_ = now;
  if (request_tokens_ < 1.0) return false;
  request_tokens_ -= 1.0;
  return true;
}

pb::WorldInfo WorldHost::info() const {
  pb::WorldInfo info;
  info.set_world_id(id_);
  info.set_seed(world_.def().seed);
  info.set_tick_hz(world_.def().tick_hz);
  info.set_clock(clock_);
  info.set_next_tick(world_.nextTick());
  info.set_character_count(static_cast<std::uint32_t>(world_.characterCount()));
  info.set_object_count(static_cast<std::uint32_t>(world_.objectCount()));
  info.set_watcher_count(static_cast<std::uint32_t>(watchers_.size()));
  info.set_late_ticks(late_ticks_);
  return info;
}

TickData::Subset TickData::framesOf(const std::set<std::string>& characters) const {
  std::lock_guard lock(subsets_mutex_);
  auto [it, fresh] = subsets_.try_emplace(characters);
  if (fresh) {
    pb::WorldTick subset;
    for (const auto& f : frames.frames()) {
      if (characters.contains(f.character_id())) *subset.add_frames() = f;
    }
    it->second.count = static_cast<std::size_t>(subset.frames_size());
    it->second.wire = std::make_shared<const std::string>(subset.SerializeAsString());
  }
  return it->second;
}

TickPtr WorldHost::convert(const StepResult& result) const {
  auto data = std::make_shared<TickData>();
  data->tick = result.tick;
  data->t_s = result.t;
  for (const Frame& frame : result.frames) convert::toProto(frame, data->frames.add_frames());
  data->frames_wire = std::make_shared<const std::string>(data->frames.SerializeAsString());
  data->events.resize(result.events.size());
  for (std::size_t i = 0; i < result.events.size(); ++i) {
    convert::toProto(result.events[i], &data->events[i]);
  }
  data->awareness.resize(result.awareness.size());
  for (std::size_t i = 0; i < result.awareness.size(); ++i) {
    convert::toProto(result.awareness[i], &data->awareness[i]);
  }
  return data;
}

void WorldHost::publish(const TickPtr& tick) {
  for (const auto& watcher : watchers_) watcher->deliver(tick);
}

void WorldHost::runTicks(std::uint32_t ticks, std::vector<TickPtr>* out) {
  for (std::uint32_t i = 0; i < ticks && !closed_; ++i) {
    const auto started = std::chrono::steady_clock::now();
    last_tick_ = convert(world_.step());
    publish(last_tick_);
    metrics_->ticks += 1;
    metrics_->tick_nanoseconds +=
        static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                       std::chrono::steady_clock::now() - started)
                                       .count());
    if (out != nullptr) out->push_back(last_tick_);
  }
}

grpc::Status WorldHost::addWatcher(const std::shared_ptr<WatchSink>& sink) {
  if (closed_) return {grpc::StatusCode::UNAVAILABLE, "world '" + id() + "' is closed"};
  if (watchers_.size() >= limits_.max_watchers) {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED, "the world has its limit of watchers"};
  }
  watchers_.push_back(sink);
  metrics_->watchers += 1;
  if (last_tick_) sink->deliver(last_tick_);  // a late joiner starts from the current state
  return grpc::Status::OK;
}

void WorldHost::removeWatcher(const WatchSink* sink) {
  metrics_->watchers -= static_cast<std::int64_t>(
      std::erase_if(watchers_, [&](const auto& w) { return w.get() == sink; }));
}

void WorldHost::close(Reason reason, const grpc::Status& status) {
  if (closed_) return;
  closed_ = true;
  timer_.cancel();
  // R15: every live request gets its terminal event, delivered as a last tick.
  auto last = std::make_shared<TickData>();
  const std::vector<Event> cancelled = world_.cancelAll(reason);
  last->tick = std::max<std::int64_t>(0, world_.nextTick() - 1);
  last->t_s = static_cast<double>(last->tick) / world_.def().tick_hz;
  if (last_tick_) last->frames = last_tick_->frames;
  last->frames_wire = last_tick_ ? last_tick_->frames_wire : std::make_shared<const std::string>();
  last->events.resize(cancelled.size());
  for (std::size_t i = 0; i < cancelled.size(); ++i)
    convert::toProto(cancelled[i], &last->events[i]);
  publish(last);
  for (const auto& watcher : watchers_) watcher->end(status);
  metrics_->watchers -= static_cast<std::int64_t>(watchers_.size());
  watchers_.clear();
}

}  // namespace gazecast::service
