#pragma once
// WorldHost: one core World on its own strand, its REALTIME tick timer, and its watchers.
// Every access to the World happens on the strand; RPC handlers post work to it.

#include "gazecast/v1/service.pb.h"
#include "gazecast/world.hpp"
#include "metrics.hpp"

#include <grpcpp/support/status.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace gazecast::service {

namespace pb = ::gazecast::v1;

/// What one tick produced, converted once and shared (read-only) by every watcher.
struct TickData {
  std::int64_t tick = 0;
  double t_s = 0.0;
  /// Every character's frame, in character order (only WorldTick.frames is set).
  pb::WorldTick frames;
  /// `frames` on the wire (repeated WorldTick field 3): serialised once per tick and shared
  /// by every watcher that watches all characters.
  std::shared_ptr<const std::string> frames_wire;
  std::vector<pb::RequestEvent> events;
  std::vector<pb::AwarenessChange> awareness;

  /// The frames of some characters only, on the wire like `frames_wire`, with their count.
  /// The first watcher of a set of characters to send this tick serialises them; every
  /// other watcher of the same set shares those bytes.
  struct Subset {
    std::shared_ptr<const std::string> wire;
    std::size_t count = 0;
  };
  Subset framesOf(const std::set<std::string>& characters) const;

 private:
  mutable std::mutex subsets_mutex_;
  mutable std::map<std::set<std::string>, Subset> subsets_;
};
using TickPtr = std::shared_ptr<const TickData>;

/// The host's side of a Watch stream. deliver() and end() are called on the world's strand.
class WatchSink {
 public:
  virtual ~WatchSink() = default;
  virtual void deliver(const TickPtr& tick) = 0;
  /// The world is going away (deleted, shutdown): send what is queued, then this status.
  virtual void end(grpc::Status status) = 0;
};

struct HostLimits {
  std::size_t max_characters = 10000;
  std::size_t max_objects = 100000;
  std::size_t max_watchers = 1000;
  double max_requests_per_s = 20000;  ///< calls on the world per second (a 1 s burst); 0: no limit
};

class WorldHost : public std::enable_shared_from_this<WorldHost> {
 public:
  WorldHost(boost::asio::io_context& io, pb::WorldInfo info, std::string token, HostLimits limits,
            std::shared_ptr<Metrics> metrics);

  const std::string& id() const { return id_; }
  const std::string& token() const { return token_; }
  pb::ClockMode clock() const { return clock_; }
  double tickHz() const { return tick_hz_; }  // fixed at creation, readable from any thread
  Metrics& metrics() const { return *metrics_; }

  template <typename F>
  void post(F&& work) {
    boost::asio::post(strand_, std::forward<F>(work));
  }

  /// Starts ticking (REALTIME worlds).
  void start();

  // The rest runs on the strand only.
  World& world() { return world_; }
  const HostLimits& limits() const { return limits_; }
  pb::WorldInfo info() const;
  /// Takes one call from the world's request budget (a token bucket); false when empty.
  bool admitRequest();
  /// True once close() has run: no more ticks, watchers or snapshots. On the strand.
  bool closed() const { return closed_; }
  /// Computes `ticks` ticks now, handing each to the watchers; appends them to `out`.
  void runTicks(std::uint32_t ticks, std::vector<TickPtr>* out);
  /// Adds a watcher, which first gets the last tick, if any, as the current state; else
  /// why not (UNAVAILABLE once closed, RESOURCE_EXHAUSTED at the watcher limit).
  grpc::Status addWatcher(const std::shared_ptr<WatchSink>& sink);
  void removeWatcher(const WatchSink* sink);
  /// Cancels every live request (R15 CANCELLED with the reason), delivers those events,
  /// ends every watcher with `status` and stops the timer.
  void close(Reason reason, const grpc::Status& status);

 private:
  void scheduleTick();
  void onTimer();
  TickPtr convert(const StepResult& result) const;
  void publish(const TickPtr& tick);

  std::string id_, token_;
  pb::ClockMode clock_;
  double tick_hz_;
  HostLimits limits_;
  std::shared_ptr<Metrics> metrics_;
  boost::asio::strand<boost::asio::io_context::executor_type> strand_;
  boost::asio::steady_timer timer_;
  std::chrono::steady_clock::duration period_;
  std::chrono::steady_clock::time_point next_deadline_;
  World world_;
  std::uint64_t late_ticks_ = 0;
  double request_tokens_ = 0.0;
  std::chrono::steady_clock::time_point tokens_at_{};
  bool closed_ = false;
  TickPtr last_tick_;
  std::vector<std::shared_ptr<WatchSink>> watchers_;
};

}  // namespace gazecast::service
