// gazecast-health-probe: asks a server's grpc.health.v1 service whether it serves, for
// container health checks and scripts. Exit 0 when SERVING; 1 when it answers otherwise
// (NOT_SERVING while it drains); 2 when it cannot be reached in time.
//
//   gazecast-health-probe [--address 127.0.0.1:50051] [--service NAME] [--timeout-ms 2000]

#include "grpc/health/v1/health.grpc.pb.h"

#include <grpcpp/grpcpp.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <iostream>

int main(int argc, char** argv) {
  std::string address = "127.0.0.1:50051", service;
  int timeout_ms = 2000;
  CLI::App cli{"gazecast-health-probe: is a gazecast server serving?"};
  // A flag given twice takes its last value, so flags typed after an image's defaults
  // (`podman run gazecast-server --listen ...`) override them.
  cli.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  cli.add_option("--address", address, "HOST:PORT")->capture_default_str();
  cli.add_option("--service", service, "service name (\"\": the whole server)");
  cli.add_option("--timeout-ms", timeout_ms)->check(CLI::Range(1, 600000))->capture_default_str();
  CLI11_PARSE(cli, argc, argv);

  auto stub = grpc::health::v1::Health::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(timeout_ms));
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);
  if (!status.ok()) {
    std::cout << address << ": " << status.error_message() << "\n";
    return 2;
  }
  std::cout << address << ": "
            << grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status()) << "\n";
  return response.status() == grpc::health::v1::HealthCheckResponse::SERVING ? 0 : 1;
}
