#pragma once
// GazecastService: the gazecast.v1.Gazecast callback service. Thin handlers: authorize,
// convert the request to a core command, post it to the world's strand, apply it there and
// answer with what the core said. Watch and StreamSnapshots have reactors of their own
// (watch_stream, snapshot_stream); the worlds live in the WorldRegistry.

#include "gazecast/v1/service.grpc.pb.h"
#include "world_registry.hpp"

#include <boost/asio/io_context.hpp>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <variant>

namespace gazecast::service {

struct ServiceOptions {
  std::string admin_token;  ///< empty: anyone may create worlds
  std::size_t max_worlds = 100;
  HostLimits host;
  std::size_t max_event_backlog = 10000;   ///< per watcher, before RESOURCE_EXHAUSTED
  std::size_t max_reply_bytes = 16 << 20;  ///< the largest reply (the server's message limit)
  CheckpointOptions checkpoints;           ///< --checkpoint-dir, --checkpoint-interval-s
  std::map<std::string, Profile> presets;  ///< extra presets by name (from profile files)
  std::shared_ptr<Metrics> metrics = std::make_shared<Metrics>();
};

// Watch is a raw method: its messages are assembled from bytes shared by all watchers.
class GazecastService final
    : public pb::Gazecast::WithRawCallbackMethod_Watch<pb::Gazecast::CallbackService> {
 public:
  GazecastService(boost::asio::io_context& io, ServiceOptions options);

  /// Creates a world directly (the start-up world): its token (`fixed_token`, or a random
  /// one when that is empty) and the world, or an error.
  std::variant<std::pair<std::string, HostedWorld>, grpc::Status> createWorld(
      const pb::CreateWorldRequest& request, const std::string& fixed_token = {});
  WorldRegistry& registry() { return registry_; }
  /// Closes every world and ends every open StreamSnapshots with UNAVAILABLE; blocks.
  void closeAll() { registry_.closeAll(); }
  /// Waits until every call this service started has been answered, or `deadline`.
  bool waitForOpenCalls(std::chrono::steady_clock::time_point deadline) {
    return registry_.openCalls().waitIdle(deadline);
  }

  grpc::ServerUnaryReactor* CreateWorld(grpc::CallbackServerContext*, const pb::CreateWorldRequest*,
                                        pb::CreateWorldResponse*) override;
  grpc::ServerUnaryReactor* DeleteWorld(grpc::CallbackServerContext*, const pb::DeleteWorldRequest*,
                                        pb::DeleteWorldResponse*) override;
  grpc::ServerUnaryReactor* GetWorld(grpc::CallbackServerContext*, const pb::GetWorldRequest*,
                                     pb::GetWorldResponse*) override;
  grpc::ServerUnaryReactor* ListWorlds(grpc::CallbackServerContext*, const pb::ListWorldsRequest*,
                                       pb::ListWorldsResponse*) override;
  grpc::ServerUnaryReactor* ExportWorld(grpc::CallbackServerContext*, const pb::ExportWorldRequest*,
                                        pb::ExportWorldResponse*) override;
  grpc::ServerUnaryReactor* ImportWorld(grpc::CallbackServerContext*, const pb::ImportWorldRequest*,
                                        pb::ImportWorldResponse*) override;
  grpc::ServerUnaryReactor* AddCharacter(grpc::CallbackServerContext*,
                                         const pb::AddCharacterRequest*,
                                         pb::AddCharacterResponse*) override;
  grpc::ServerUnaryReactor* UpdateProfile(grpc::CallbackServerContext*,
                                          const pb::UpdateProfileRequest*,
                                          pb::UpdateProfileResponse*) override;
  grpc::ServerUnaryReactor* SetControllers(grpc::CallbackServerContext*,
                                           const pb::SetControllersRequest*,
                                           pb::SetControllersResponse*) override;
  grpc::ServerUnaryReactor* RemoveCharacter(grpc::CallbackServerContext*,
                                            const pb::RemoveCharacterRequest*,
                                            pb::RemoveCharacterResponse*) override;
  grpc::ServerUnaryReactor* PushSnapshot(grpc::CallbackServerContext*,
                                         const pb::PushSnapshotRequest*,
                                         pb::PushSnapshotResponse*) override;
  grpc::ServerReadReactor<pb::StreamSnapshotsRequest>* StreamSnapshots(
      grpc::CallbackServerContext*, pb::StreamSnapshotsResponse*) override;
  grpc::ServerUnaryReactor* Immediate(grpc::CallbackServerContext*, const pb::ImmediateRequest*,
                                      pb::ImmediateResponse*) override;
  grpc::ServerUnaryReactor* Monitor(grpc::CallbackServerContext*, const pb::MonitorRequest*,
                                    pb::MonitorResponse*) override;
  grpc::ServerUnaryReactor* Purge(grpc::CallbackServerContext*, const pb::PurgeRequest*,
                                  pb::PurgeResponse*) override;
  grpc::ServerUnaryReactor* Step(grpc::CallbackServerContext*, const pb::StepRequest*,
                                 pb::StepResponse*) override;
  grpc::ServerWriteReactor<grpc::ByteBuffer>* Watch(grpc::CallbackServerContext*,
                                                    const grpc::ByteBuffer*) override;

 private:
  std::optional<Profile> preset(const std::string& name) const;
  pb::WorldInfo info(const HostedWorld& world) const;

  /// The shape of every call on a world: authorize, then run `work` on the world's strand
  /// (unless the world is closed or over its call budget) and finish with its status.
  template <typename Work>
  grpc::ServerUnaryReactor* onWorld(grpc::CallbackServerContext* context,
                                    const std::string& world_id, Work work,
                                    bool is_request = false);
  /// A command handler: onWorld, applying `command` (or refusing why it could not be
  /// converted) and handing the core's result to `answer`.
  template <typename C, typename Answer>
  grpc::ServerUnaryReactor* applyCommand(grpc::CallbackServerContext* context,
                                         const std::string& world_id,
                                         std::variant<C, Status> command, Answer answer,
                                         bool is_request = false);

  /// Immediate and Monitor: applyCommand, answering with the request's outcome.
  template <typename Request, typename Response>
  grpc::ServerUnaryReactor* submit(grpc::CallbackServerContext* context, const Request* request,
                                   Response* response);

  ServiceOptions options_;
  WorldRegistry registry_;
};

}  // namespace gazecast::service
