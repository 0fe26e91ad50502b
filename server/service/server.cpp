#include "server.hpp"

#include "log.hpp"
#include "task_pool.hpp"

#include <absl/synchronization/mutex.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>
#include <boost/asio/executor_work_guard.hpp>

#include <fstream>
#include <sstream>

namespace gazecast::service {
namespace {

// Time given to gRPC to send the last replies once none of our calls is open.
constexpr std::chrono::milliseconds kFlushGrace{100};

std::optional<std::string> readFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

Server::Server(ServerOptions options) : options_(std::move(options)) {}

Server::~Server() { shutdown(std::chrono::milliseconds(500)); }

std::optional<std::string> Server::start(const BeforeServing& before_serving) {
  // Debian's Abseil is built with its Mutex deadlock detector on, which gRPC's locks then
  // pay for on every acquisition (a graph of lock orders: some 6 % of a busy fan-out's CPU).
  // The server's own locks are std::mutex, checked by the thread-safety analysis and TSan.
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  if (!options_.tls_cert_file.empty() || !options_.tls_key_file.empty()) {
    const auto cert = readFile(options_.tls_cert_file);
    const auto key = readFile(options_.tls_key_file);
    if (!cert) return "cannot read TLS certificate '" + options_.tls_cert_file + "'";
    if (!key) return "cannot read TLS key '" + options_.tls_key_file + "'";
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({*key, *cert});
    credentials = grpc::SslServerCredentials(ssl);
  }
  work_.emplace(boost::asio::make_work_guard(io_));
  for (int i = 0; i < std::max(1, options_.threads); ++i) {
    threads_.emplace_back([this] { io_.run(); });
  }
  ServiceOptions service = options_.service;
  // The io threads step the worlds; each world's tick spreads its characters over as many
  // (the stepping thread and threads - 1 workers shared by all worlds).
  if (options_.threads > 1) service.step_runner = std::make_shared<TaskPool>(options_.threads);
  service.max_reply_bytes = options_.max_message_bytes;  // a Step reply must fit in one message
  service_ = std::make_unique<GazecastService>(io_, service);
  // Before any call can arrive: a CreateWorld racing a checkpoint's restore would win and
  // the checkpoint would be refused (then overwritten).
  if (before_serving) {
    if (auto e = before_serving(*service_)) {
      shutdown();
      return e;
    }
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(options_.listen, credentials, &port_);
  builder.SetMaxReceiveMessageSize(static_cast<int>(options_.max_message_bytes));
  builder.SetMaxSendMessageSize(static_cast<int>(options_.max_message_bytes));
  builder.RegisterService(service_.get());
  reflection_v1_ = std::make_unique<ReflectionV1>(std::vector<std::string>{
      pb::Gazecast::service_full_name(), "grpc.health.v1.Health",
      "grpc.reflection.v1.ServerReflection", "grpc.reflection.v1alpha.ServerReflection"});
  builder.RegisterService(reflection_v1_.get());
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) {
    shutdown();
    return "cannot listen on '" + options_.listen + "'";
  }
  if (!options_.metrics_listen.empty()) {
    metrics_ = std::make_unique<MetricsHttpServer>(options_.service.metrics);
    if (auto e = metrics_->start(options_.metrics_listen)) {
      shutdown();
      return e;
    }
  }
  // "" is the server as a whole; clients and routers may also ask by service name.
  server_->GetHealthCheckService()->SetServingStatus(true);
  server_->GetHealthCheckService()->SetServingStatus(pb::Gazecast::service_full_name(), true);
  return std::nullopt;
}

void Server::shutdown(std::chrono::milliseconds deadline) {
  if (stopped_) return;
  stopped_ = true;
  if (server_) {
    // Our calls end at once in drain (R15 terminal events, stream statuses); what is left
    // of the deadline then only waits for clients to hang up, so hand gRPC a short grace to
    // flush the last replies and let it close idle connections itself.
    const auto until = std::chrono::steady_clock::now() + deadline;
    drain();
    service_->waitForOpenCalls(until);
    using Duration = std::chrono::steady_clock::duration;
    const Duration left = std::max(Duration::zero(), until - std::chrono::steady_clock::now());
    const Duration grace = std::min<Duration>(kFlushGrace, left);
    server_->Shutdown(std::chrono::system_clock::now() + grace);
  }
  if (metrics_) metrics_->stop();
  work_.reset();
  io_.stop();
  for (auto& t : threads_) t.join();
  threads_.clear();
}

void Server::drain() {
  if (drained_ || !server_) return;
  drained_ = true;
  log::info("draining", {{"port", std::to_string(port_)}});
  server_->GetHealthCheckService()->SetServingStatus(false);
  server_->GetHealthCheckService()->SetServingStatus(pb::Gazecast::service_full_name(), false);
  service_->closeAll();
}

void Server::wait() {
  if (server_) server_->Wait();
}

}  // namespace gazecast::service
