#pragma once
// WorldHost: one core World on its own strand, with its REALTIME tick timer and its request
// budget. Every access to the World happens on the strand (checked in debug builds); RPC
// handlers post work to it. The host knows nothing of the wire: it hands each tick, and
// the end of the world, to a TickListener (the fan-out to watchers, tick_fanout.hpp).

#include "gazecast/world.hpp"
#include "metrics.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>

#include <cassert>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gazecast::service {

using Strand = boost::asio::strand<boost::asio::io_context::executor_type>;

/// Code that may only run on its world's strand says so; debug builds check it.
inline void assertOnStrand([[maybe_unused]] const Strand& strand) {
  assert(strand.running_in_this_thread() && "world state touched off its strand");
}

enum class ClockMode : std::uint8_t {
  kRealtime,  ///< the host ticks the world at its tick rate
  kStepped,   ///< the world advances only when told (Step)
};

/// What a host tells its listener, on the strand.
class TickListener {
 public:
  virtual ~TickListener() = default;
  virtual void onTick(const StepResult& result) = 0;
  /// The world ended (deleted, or the server shuts down): `last` holds what World::end
  /// returned, the events of the calls since the last tick and then the CANCELLED of every
  /// live request (no frames).
  virtual void onClose(const StepResult& last, Reason reason) = 0;
};

struct HostDef {
  std::string id;
  std::string token;  ///< opens the world (with the admin token)
  WorldDef world;     ///< seed, tick rate, and the limits on characters and objects
  ClockMode clock = ClockMode::kRealtime;
  double max_requests_per_s = 20000;  ///< calls per second (a 1 s burst); 0: no limit
  /// Where the world's checkpoint file lives (empty: no checkpoints), and how often it is
  /// written (seconds of wall time, both clocks).
  std::string checkpoint_dir;
  double checkpoint_interval_s = 1.0;
  /// Threads each tick's characters step on (the server's --threads; null: the strand's).
  std::shared_ptr<TaskRunner> runner;
};

/// A snapshot of the host's counters, for GetWorld and ListWorlds.
struct HostInfo {
  std::int64_t next_tick = 0;
  std::size_t characters = 0, objects = 0;
  std::uint64_t late_ticks = 0;
};

class WorldHost : public std::enable_shared_from_this<WorldHost> {
 public:
  /// `restored`: a world brought back from a checkpoint, else a new one from def.world.
  WorldHost(Strand strand, HostDef def, std::shared_ptr<Metrics> metrics,
            std::shared_ptr<TickListener> listener, std::optional<World> restored = {});

  // Fixed at creation: readable from any thread.
  const std::string& id() const { return def_.id; }
  const std::string& token() const { return def_.token; }
  ClockMode clock() const { return def_.clock; }
  const WorldDef& worldDef() const { return def_.world; }
  Metrics& metrics() const { return *metrics_; }

  template <typename F>
  void post(F&& work) {
    boost::asio::post(strand_, std::forward<F>(work));
  }
  /// Runs `work` on the server's io threads, off the strand (the world's ticks and calls
  /// go on meanwhile).
  template <typename F>
  void postOffStrand(F&& work) {
    boost::asio::post(strand_.get_inner_executor(), std::forward<F>(work));
  }
  /// Starts ticking (REALTIME worlds).
  void start();

  // The rest runs on the strand only.
  World& world();
  HostInfo info() const;
  /// Takes one call from the world's request budget (a token bucket); false when empty.
  bool admitRequest();
  /// True once close() has run: no more ticks, commands or watchers.
  bool closed() const;
  /// Computes up to `ticks` ticks now (none once closed); each goes to the listener, then
  /// to `each` when given.
  void runTicks(std::uint32_t ticks, const std::function<void(const StepResult&)>& each = {});
  /// Computes `ticks` ticks and hands them all to `accept` before anyone else sees them.
  /// When it says yes they go to the listener as runTicks' do; when it says no the world
  /// is put back as it was (World::save/restore), as if the ticks had never run. So a
  /// Step whose reply cannot be sent changes nothing.
  bool tryTicks(std::uint32_t ticks,
                const std::function<bool(const std::vector<StepResult>&)>& accept);
  /// Ends the world (World::end: the calls' pending events, then R15 CANCELLED with the
  /// reason for every live request), tells the listener, and stops the timers. A deleted
  /// world's checkpoint file goes too.
  void close(Reason reason);
  /// The world as a checkpoint (checkpoint.hpp): id, token, clock and World::save.
  std::string checkpoint() const;
  /// Writes the checkpoint file now; an error message when it cannot.
  std::optional<std::string> writeCheckpoint() const;
  /// The server stops but the world is to come back: a last checkpoint, then the watchers
  /// end (UNAVAILABLE); live requests are not cancelled, they carry on when it is restored.
  void suspend();

 private:
  // Metrics of `ticks` ticks begun at `started`, whose World::step calls ended at `stepped`.
  void countTicks(std::uint32_t ticks, std::chrono::steady_clock::time_point started,
                  std::chrono::steady_clock::time_point stepped);
  void scheduleTick();
  void onTimer();
  void scheduleCheckpoint();

  HostDef def_;
  std::shared_ptr<Metrics> metrics_;
  std::shared_ptr<TickListener> listener_;
  Strand strand_;
  boost::asio::steady_timer timer_;
  boost::asio::steady_timer checkpoint_timer_;
  std::chrono::steady_clock::duration period_;
  std::chrono::steady_clock::time_point next_deadline_;
  World world_;
  std::uint64_t late_ticks_ = 0;
  double request_tokens_ = 0.0;
  std::chrono::steady_clock::time_point tokens_at_{};
  bool closed_ = false;
};

}  // namespace gazecast::service
