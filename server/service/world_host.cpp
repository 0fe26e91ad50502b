#include "world_host.hpp"

#include "checkpoint.hpp"
#include "log.hpp"

namespace gazecast::service {
namespace {

// A REALTIME world that falls behind runs at most this many ticks at once to catch up, so
// one slow moment cannot starve the other worlds of the thread pool.
constexpr int kMaxCatchUpTicks = 4;

}  // namespace

WorldHost::WorldHost(Strand strand, HostDef def, std::shared_ptr<Metrics> metrics,
                     std::shared_ptr<TickListener> listener, std::optional<World> restored)
    : def_(std::move(def)),
      metrics_(std::move(metrics)),
      listener_(std::move(listener)),
      strand_(std::move(strand)),
      timer_(strand_),
      checkpoint_timer_(strand_),
      period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(1.0 / def_.world.tick_hz))),
      world_(restored ? std::move(*restored) : World(def_.world)) {
  world_.setTaskRunner(def_.runner);
}

void WorldHost::start() {
  post([self = shared_from_this()] {
    if (!self->def_.checkpoint_dir.empty()) self->scheduleCheckpoint();
    if (self->def_.clock != ClockMode::kRealtime) return;
    self->next_deadline_ = std::chrono::steady_clock::now() + self->period_;
    self->scheduleTick();
  });
}

void WorldHost::scheduleCheckpoint() {
  checkpoint_timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(def_.checkpoint_interval_s)));
  checkpoint_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& e) {
    if (e || self->closed_) return;
    if (auto error = self->writeCheckpoint()) log::warn("checkpoint failed", {{"error", *error}});
    self->scheduleCheckpoint();
  });
}

std::string WorldHost::checkpoint() const {
  assertOnStrand(strand_);
  return encodeCheckpoint({def_.id, def_.token, def_.clock, world_.save()});
}

std::optional<std::string> WorldHost::writeCheckpoint() const {
  return writeAtomically(checkpointPath(def_.checkpoint_dir, def_.id), checkpoint());
}

void WorldHost::suspend() {
  assertOnStrand(strand_);
  if (closed_) return;
  if (auto error = writeCheckpoint()) {
    log::warn("final checkpoint failed", {{"world", def_.id}, {"error", *error}});
  }
  closed_ = true;
  timer_.cancel();
  checkpoint_timer_.cancel();
  StepResult none;  // nothing ends: the world's requests carry on where it is restored
  none.tick = std::max<std::int64_t>(0, world_.nextTick() - 1);
  none.t = static_cast<double>(none.tick) / def_.world.tick_hz;
  listener_->onClose(none, Reason::kShutdown);
}

World& WorldHost::world() {
  assertOnStrand(strand_);
  return world_;
}

bool WorldHost::closed() const {
  assertOnStrand(strand_);
  return closed_;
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
    runTicks(1);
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
  assertOnStrand(strand_);
  const double rate = def_.max_requests_per_s;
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

HostInfo WorldHost::info() const {
  assertOnStrand(strand_);
  return {world_.nextTick(), world_.characterCount(), world_.objectCount(), late_ticks_};
}

void WorldHost::runTicks(std::uint32_t ticks, const std::function<void(const StepResult&)>& each) {
  assertOnStrand(strand_);
  for (std::uint32_t i = 0; i < ticks && !closed_; ++i) {
    const auto started = std::chrono::steady_clock::now();
    const StepResult& result = world_.step();
    const auto stepped = std::chrono::steady_clock::now();
    listener_->onTick(result);
    countTicks(1, started, stepped);
    if (each) each(result);
  }
}

bool WorldHost::tryTicks(std::uint32_t ticks,
                         const std::function<bool(const std::vector<StepResult>&)>& accept) {
  assertOnStrand(strand_);
  if (closed_) return accept({});
  const std::string before = world_.save();
  std::vector<StepResult> results;
  results.reserve(ticks);
  const auto started = std::chrono::steady_clock::now();
  for (std::uint32_t i = 0; i < ticks; ++i) results.push_back(world_.step());
  const auto stepped = std::chrono::steady_clock::now();
  if (!accept(results)) {
    world_ = std::get<World>(World::restore(before));
    world_.setTaskRunner(def_.runner);
    return false;
  }
  for (const StepResult& result : results) listener_->onTick(result);
  countTicks(ticks, started, stepped);
  return true;
}

void WorldHost::countTicks(std::uint32_t ticks, std::chrono::steady_clock::time_point started,
                           std::chrono::steady_clock::time_point stepped) {
  const auto nanoseconds = [](auto d) {
    return static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(d).count());
  };
  metrics_->ticks += ticks;
  metrics_->step_nanoseconds += nanoseconds(stepped - started);
  metrics_->tick_nanoseconds += nanoseconds(std::chrono::steady_clock::now() - started);
}

void WorldHost::close(Reason reason) {
  assertOnStrand(strand_);
  if (closed_) return;
  closed_ = true;
  timer_.cancel();
  checkpoint_timer_.cancel();
  if (!def_.checkpoint_dir.empty() && reason == Reason::kWorldDeleted) {
    std::error_code ignored;  // a world never checkpointed has no file
    std::filesystem::remove(checkpointPath(def_.checkpoint_dir, def_.id), ignored);
  }
  // R15: every live request gets its terminal event, delivered as a last tick.
  listener_->onClose(world_.end(reason), reason);
}

}  // namespace gazecast::service
