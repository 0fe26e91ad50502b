#pragma once
// The shared shape of GazecastService's handlers (service.cpp, service_worlds.cpp,
// service_requests.cpp, service_watch.cpp): onWorld and applyCommand, and the refusals.

#include "convert.hpp"
#include "service.hpp"

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <variant>

namespace gazecast::service {

inline grpc::Status invalid(const std::string& message) {
  return {grpc::StatusCode::INVALID_ARGUMENT, message};
}

/// A streaming call refused before it starts.
template <typename Reactor>
struct Refused final : Reactor {
  explicit Refused(const grpc::Status& status) { this->Finish(status); }
  void OnDone() override { delete this; }
};

template <typename Work>
void GazecastService::onWorld(UnaryCall& call, const std::string& world_id, Work work,
                              bool is_request) {
  auto found = registry_.authorize(call.context(), world_id);
  if (auto* status = std::get_if<grpc::Status>(&found)) {
    call.finish(*status);
    return;
  }
  auto world = std::get<HostedWorld>(std::move(found));
  auto open = std::make_shared<OpenCalls::Scope>(registry_.openCalls());
  const auto arrived = std::chrono::steady_clock::now();
  world.host->post([this, world, &call, is_request, work = std::move(work), open,
                    arrived]() mutable {
    WorldHost& host = *world.host;
    host.metrics().world_call_wait.record(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - arrived).count());
    grpc::Status status;
    if (host.closed()) {
      status = grpc::Status(grpc::StatusCode::UNAVAILABLE, "world '" + host.id() + "' is closed");
    } else if (!host.admitRequest()) {
      status =
          grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                       "world '" + host.id() + "' is over its limit of " +
                           std::to_string(static_cast<long>(options_.host.max_requests_per_s)) +
                           " calls per second");
    } else {
      status = work(world);
      if (is_request && !status.ok()) host.metrics().requests_invalid += 1;
    }
    call.finish(status);
    open->leave();
  });
}

template <typename C, typename Answer>
void GazecastService::applyCommand(UnaryCall& call, const std::string& world_id,
                                   std::variant<C, gazecast::Status> command, Answer answer,
                                   bool is_request) {
  onWorld(
      call, world_id,
      [command = std::move(command), answer = std::move(answer)](const HostedWorld& world) {
        if (const auto* refused = std::get_if<gazecast::Status>(&command))
          return convert::toGrpc(*refused);
        const CommandResult result = world.host->world().apply(std::get<C>(command));
        if (!result.status.ok()) return convert::toGrpc(result.status);
        answer(result, *world.host);
        return grpc::Status::OK;
      },
      is_request);
}

}  // namespace gazecast::service
