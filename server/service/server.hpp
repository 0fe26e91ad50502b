#pragma once
// Server: the gRPC server, its thread pool and io_context, the service, health and
// reflection. `main` only parses flags and runs one; the service tests run one in-process.

#include "metrics.hpp"
#include "reflection_v1.hpp"
#include "service.hpp"

#include <grpcpp/server.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace gazecast::service {

struct ServerOptions {
  std::string listen = "0.0.0.0:50051";  ///< HOST:PORT; port 0 picks a free port
  std::string metrics_listen;            ///< HOST:PORT serving GET /metrics; empty: none
  int threads = 2;  ///< io_context threads running the worlds, and each world's tick's
  std::string tls_cert_file, tls_key_file;  ///< both empty: plaintext
  std::size_t max_message_bytes = 16 << 20;
  ServiceOptions service;
};

class Server {
 public:
  explicit Server(ServerOptions options);
  ~Server();

  /// What runs once the service exists and before the port accepts a call (restoring
  /// checkpoints, the start-up world): an error message stops the start.
  using BeforeServing = std::function<std::optional<std::string>(GazecastService&)>;

  /// Binds and starts serving; an error message when it cannot.
  std::optional<std::string> start(const BeforeServing& before_serving = {});
  int port() const { return port_; }
  int metricsPort() const { return metrics_ ? metrics_->port() : 0; }
  GazecastService& service() { return *service_; }

  /// Graceful shutdown: health NOT_SERVING, every world closed (every live request
  /// CANCELLED, every watcher a status), then the gRPC server within `deadline`.
  void shutdown(std::chrono::milliseconds deadline = std::chrono::milliseconds(2000));
  /// The first half of shutdown: health NOT_SERVING, every world closed; calls still work.
  void drain();
  void wait();

 private:
  ServerOptions options_;
  boost::asio::io_context io_;
  std::optional<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  std::vector<std::thread> threads_;
  std::unique_ptr<GazecastService> service_;
  std::unique_ptr<ReflectionV1> reflection_v1_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<MetricsHttpServer> metrics_;
  int port_ = 0;
  bool stopped_ = false, drained_ = false;
};

}  // namespace gazecast::service
