#pragma once
// Server metrics, counted with atomics from any thread and rendered in the Prometheus text
// exposition format; MetricsHttpServer serves them at GET /metrics.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

namespace gazecast::service {

/// Seconds in fixed buckets (a Prometheus histogram), counted from any thread.
class LatencyHistogram {
 public:
  /// Upper bounds, seconds: 0.25 ms to 256 ms, doubling; then +Inf.
  static constexpr std::array<double, 11> kBounds = {0.00025, 0.0005, 0.001, 0.002, 0.004, 0.008,
                                                     0.016,   0.032,  0.064, 0.128, 0.256};
  using Counts = std::array<std::uint64_t, kBounds.size() + 1>;
  void record(double seconds);
  std::uint64_t count() const { return count_.load(); }
  /// Each bucket's count (not cumulative), the last beyond kBounds.
  Counts counts() const;
  /// The upper bound of the bucket the p-quantile of `counts` falls in (+Inf: beyond the
  /// last), 0 without samples: e.g. of the difference of two counts() for a window.
  static double quantileBound(const Counts& counts, double p);
  void render(std::ostringstream& out, const char* name, const char* help) const;

 private:
  std::array<std::atomic<std::uint64_t>, kBounds.size() + 1> buckets_{};  // not cumulative
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> sum_ns_{0};
};

struct Metrics {
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<std::uint64_t> tick_nanoseconds{0};  // summed over ticks
  std::atomic<std::uint64_t> step_nanoseconds{0};  // of that, in World::step alone
  // Serving watchers off the world's strand (tick_fanout's off_strand_), after their ticks.
  std::atomic<std::uint64_t> off_strand_nanoseconds{0};
  std::atomic<std::uint64_t> late_ticks{0};
  std::atomic<std::int64_t> watchers{0};
  std::atomic<std::uint64_t> frames_sent{0};       // character frames written to watchers
  std::atomic<std::uint64_t> frames_skipped{0};    // ticks a slow watcher did not get (latest-wins)
  std::atomic<std::int64_t> watch_views{0};        // views watchers share (tick_fanout)
  std::atomic<std::uint64_t> watchers_stalled{0};  // ended: their clients stopped reading
  /// From the tick that decided a request's event (ACCEPTED's STARTED, ARRIVED...) to the
  /// message carrying it handed over by gRPC, for each watcher awaiting it.
  LatencyHistogram event_written;
  /// From a call on a world arriving to its turn on the world's strand: how long requests
  /// wait behind the world's ticks and other calls.
  LatencyHistogram world_call_wait;
  std::atomic<std::uint64_t> requests_accepted{0};
  std::atomic<std::uint64_t> requests_lock_busy{0};
  std::atomic<std::uint64_t> requests_rejected{0};
  std::atomic<std::uint64_t> requests_invalid{0};  // refused with a gRPC error status
  std::atomic<std::int64_t> worlds{0};

  std::string render() const;
};

/// A minimal HTTP/1.1 endpoint for scrapers: GET /metrics, 404 otherwise, one request per
/// connection. Runs on its own thread.
class MetricsHttpServer {
 public:
  MetricsHttpServer(std::shared_ptr<const Metrics> metrics);
  ~MetricsHttpServer();
  /// Binds HOST:PORT (port 0: any free port); an error message when it cannot.
  std::optional<std::string> start(const std::string& listen);
  int port() const { return port_; }
  void stop();

 private:
  void accept();

  std::shared_ptr<const Metrics> metrics_;
  boost::asio::io_context io_;
  std::optional<boost::asio::ip::tcp::acceptor> acceptor_;
  std::thread thread_;
  int port_ = 0;
};

}  // namespace gazecast::service
