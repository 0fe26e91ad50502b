#include "metrics.hpp"

#include <boost/asio/read_until.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/asio/write.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace gazecast::service {
namespace {

void counter(std::ostringstream& out, const char* name, const char* help, std::uint64_t value,
             const char* labels = "") {
  out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << " counter\n"
      << name << labels << ' ' << value << '\n';
}

void gauge(std::ostringstream& out, const char* name, const char* help, std::int64_t value) {
  out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << " gauge\n"
      << name << ' ' << value << '\n';
}

}  // namespace

void LatencyHistogram::record(double seconds) {
  std::size_t b = 0;
  while (b < kBounds.size() && seconds > kBounds[b]) ++b;
  buckets_[b] += 1;
  count_ += 1;
  sum_ns_ += static_cast<std::uint64_t>(std::max(0.0, seconds) * 1e9);
}

LatencyHistogram::Counts LatencyHistogram::counts() const {
  Counts out{};
  for (std::size_t b = 0; b < buckets_.size(); ++b) out[b] = buckets_[b].load();
  return out;
}

double LatencyHistogram::quantileBound(const Counts& counts, double p) {
  double total = 0;
  for (const std::uint64_t c : counts) total += static_cast<double>(c);
  if (total == 0) return 0.0;
  double below = 0;
  for (std::size_t b = 0; b < counts.size(); ++b) {
    below += static_cast<double>(counts[b]);
    if (below >= p * total) return b < kBounds.size() ? kBounds[b] : INFINITY;
  }
  return INFINITY;
}

void LatencyHistogram::render(std::ostringstream& out, const char* name, const char* help) const {
  out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << " histogram\n";
  std::uint64_t cumulative = 0;
  for (std::size_t b = 0; b < buckets_.size(); ++b) {
    cumulative += buckets_[b].load();
    out << name << "_bucket{le=\"";
    if (b < kBounds.size()) {
      out << kBounds[b];
    } else {
      out << "+Inf";
    }
    out << "\"} " << cumulative << '\n';
  }
  out << name << "_sum " << static_cast<double>(sum_ns_.load()) * 1e-9 << '\n'
      << name << "_count " << count_.load() << '\n';
}

std::string Metrics::render() const {
  std::ostringstream out;
  gauge(out, "gazecast_worlds", "Worlds hosted.", worlds.load());
  counter(out, "gazecast_ticks_total", "World ticks computed.", ticks.load());
  out << "# HELP gazecast_tick_seconds_total Time spent computing ticks.\n"
      << "# TYPE gazecast_tick_seconds_total counter\n"
      << "gazecast_tick_seconds_total " << static_cast<double>(tick_nanoseconds.load()) * 1e-9
      << '\n';
  out << "# HELP gazecast_step_seconds_total Of that time, in the model's step alone (the rest "
         "is conversion and fan-out).\n"
      << "# TYPE gazecast_step_seconds_total counter\n"
      << "gazecast_step_seconds_total " << static_cast<double>(step_nanoseconds.load()) * 1e-9
      << '\n';
  out << "# HELP gazecast_fanout_off_strand_seconds_total Time spent serving watchers off the "
         "worlds' strands (those with an area or a budget and no requesters), after their "
         "ticks.\n"
      << "# TYPE gazecast_fanout_off_strand_seconds_total counter\n"
      << "gazecast_fanout_off_strand_seconds_total "
      << static_cast<double>(off_strand_nanoseconds.load()) * 1e-9 << '\n';
  counter(out, "gazecast_late_ticks_total", "REALTIME ticks that ran late.", late_ticks.load());
  gauge(out, "gazecast_watchers", "Open Watch streams.", watchers.load());
  counter(out, "gazecast_frames_sent_total", "Character frames written to watchers.",
          frames_sent.load());
  counter(out, "gazecast_frames_skipped_total", "Ticks slow watchers skipped (latest-wins).",
          frames_skipped.load());
  gauge(out, "gazecast_watch_views",
        "Views: watchers of one set, encoding, rate and requesters sharing each message.",
        watch_views.load());
  counter(out, "gazecast_watchers_stalled_total",
          "Watchers ended because their clients took no message (stopped reading).",
          watchers_stalled.load());
  event_written.render(out, "gazecast_event_written_seconds",
                       "From the tick deciding a request's event to its message written, per "
                       "watcher awaiting it.");
  world_call_wait.render(out, "gazecast_world_call_wait_seconds",
                         "From a call on a world arriving to its turn on the world's strand.");
  out << "# HELP gazecast_requests_total Immediate and Monitor requests by outcome.\n"
      << "# TYPE gazecast_requests_total counter\n"
      << "gazecast_requests_total{outcome=\"accepted\"} " << requests_accepted.load() << '\n'
      << "gazecast_requests_total{outcome=\"lock_busy\"} " << requests_lock_busy.load() << '\n'
      << "gazecast_requests_total{outcome=\"rejected\"} " << requests_rejected.load() << '\n'
      << "gazecast_requests_total{outcome=\"invalid\"} " << requests_invalid.load() << '\n';
  return out.str();
}

MetricsHttpServer::MetricsHttpServer(std::shared_ptr<const Metrics> metrics)
    : metrics_(std::move(metrics)) {}

MetricsHttpServer::~MetricsHttpServer() { stop(); }

std::optional<std::string> MetricsHttpServer::start(const std::string& listen) {
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos) return "metrics address '" + listen + "' is not HOST:PORT";
  boost::system::error_code error;
  const auto address = boost::asio::ip::make_address(listen.substr(0, colon), error);
  if (error) return "metrics address '" + listen + "': " + error.message();
  int port = 0;
  try {
    port = std::stoi(listen.substr(colon + 1));
  } catch (...) {
    return "metrics address '" + listen + "': bad port";
  }
  if (port < 0 || port > 65535) return "metrics address '" + listen + "': bad port";
  acceptor_.emplace(io_);
  const boost::asio::ip::tcp::endpoint endpoint(address, static_cast<unsigned short>(port));
  acceptor_->open(endpoint.protocol(), error);
  if (!error) acceptor_->set_option(boost::asio::socket_base::reuse_address(true), error);
  if (!error) acceptor_->bind(endpoint, error);
  if (!error) acceptor_->listen(boost::asio::socket_base::max_listen_connections, error);
  if (error) return "metrics address '" + listen + "': " + error.message();
  port_ = acceptor_->local_endpoint().port();
  accept();
  thread_ = std::thread([this] { io_.run(); });
  return std::nullopt;
}

void MetricsHttpServer::accept() {
  acceptor_->async_accept([this](boost::system::error_code error,
                                 boost::asio::ip::tcp::socket socket) {
    if (error) return;  // stopped
    auto peer = std::make_shared<boost::asio::ip::tcp::socket>(std::move(socket));
    auto buffer = std::make_shared<boost::asio::streambuf>(8192);
    boost::asio::async_read_until(
        *peer, *buffer, "\r\n\r\n", [this, peer, buffer](boost::system::error_code e, std::size_t) {
          if (e) return;
          std::istream request(buffer.get());
          std::string method, target;
          request >> method >> target;
          const bool found =
              method == "GET" && (target == "/metrics" || target.rfind("/metrics?", 0) == 0);
          const std::string body = found ? metrics_->render() : "not found\n";
          auto response = std::make_shared<std::string>(
              std::string(found ? "HTTP/1.1 200 OK\r\n" : "HTTP/1.1 404 Not Found\r\n") +
              "Content-Type: text/plain; version=0.0.4\r\nContent-Length: " +
              std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body);
          boost::asio::async_write(*peer, boost::asio::buffer(*response),
                                   [peer, response](boost::system::error_code, std::size_t) {
                                     boost::system::error_code ignored;
                                     peer->shutdown(boost::asio::ip::tcp::socket::shutdown_both,
                                                    ignored);
                                   });
        });
    accept();
  });
}

void MetricsHttpServer::stop() {
  if (!thread_.joinable()) return;
  boost::asio::post(io_, [this] {
    boost::system::error_code ignored;
    acceptor_->close(ignored);
  });
  io_.stop();
  thread_.join();
}

}  // namespace gazecast::service
