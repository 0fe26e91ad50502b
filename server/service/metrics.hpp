#pragma once
// Server metrics, counted with atomics from any thread and rendered in the Prometheus text
// exposition format; MetricsHttpServer serves them at GET /metrics.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

namespace gazecast::service {

struct Metrics {
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<std::uint64_t> tick_nanoseconds{0};  // summed over ticks
  std::atomic<std::uint64_t> step_nanoseconds{0};  // of that, in World::step alone
  std::atomic<std::uint64_t> late_ticks{0};
  std::atomic<std::int64_t> watchers{0};
  std::atomic<std::uint64_t> frames_sent{0};     // character frames written to watchers
  std::atomic<std::uint64_t> frames_skipped{0};  // ticks a slow watcher did not get (latest-wins)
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
