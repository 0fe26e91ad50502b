#pragma once
// GazecastService: the gazecast.v1.Gazecast callback service. Thin handlers: authorize,
// convert the request to a core command, post it to the world's strand, apply it there and
// answer with what the core said. Watch and StreamSnapshots have reactors of their own
// (watch_stream, snapshot_stream); the worlds live in the WorldRegistry.

#include "gazecast/v1/service.grpc.pb.h"
#include "raw_calls.hpp"
#include "world_registry.hpp"

#include <boost/asio/io_context.hpp>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace gazecast::service {

struct ServiceOptions {
  std::string admin_token;  ///< empty: anyone may create worlds
  std::size_t max_worlds = 100;
  HostLimits host;
  /// Watchers: entries (events, awareness changes, contacts) a watcher may be behind by,
  /// and how long its client may take no message while it is that far behind, before it is
  /// ended with RESOURCE_EXHAUSTED. A client that keeps reading, however slowly, is never
  /// ended below 16 times the backlog (--watch-stall-s).
  WatchLimits watch;
  std::size_t max_reply_bytes = 16 << 20;   ///< the largest reply (the server's message limit)
  CheckpointOptions checkpoints;            ///< --checkpoint-dir, --checkpoint-interval-s
  std::map<std::string, Profile> presets;   ///< extra presets by name (from profile files)
  std::vector<ActionTemplate> actions;      ///< R33: defined in every new world (--actions-dir)
  std::shared_ptr<TaskRunner> step_runner;  ///< each world's tick on these threads (--threads)
  std::shared_ptr<Metrics> metrics = std::make_shared<Metrics>();
};

// Every method is raw (raw_calls.hpp): the service parses each request itself, so bytes
// that are not the request get INVALID_ARGUMENT with a reason, and Watch's messages are
// assembled from bytes shared by all watchers.
class GazecastService final : public pb::Gazecast::Service {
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

 private:
  // The unary handlers, each called with its request parsed (named apart from the
  // generated synchronous methods, which they would hide).
  void handleCreateWorld(Call<pb::CreateWorldRequest, pb::CreateWorldResponse>& call);
  void handleDeleteWorld(Call<pb::DeleteWorldRequest, pb::DeleteWorldResponse>& call);
  void handleGetWorld(Call<pb::GetWorldRequest, pb::GetWorldResponse>& call);
  void handleListWorlds(Call<pb::ListWorldsRequest, pb::ListWorldsResponse>& call);
  void handleExportWorld(Call<pb::ExportWorldRequest, pb::ExportWorldResponse>& call);
  void handleImportWorld(Call<pb::ImportWorldRequest, pb::ImportWorldResponse>& call);
  void handleAddCharacter(Call<pb::AddCharacterRequest, pb::AddCharacterResponse>& call);
  void handleUpdateProfile(Call<pb::UpdateProfileRequest, pb::UpdateProfileResponse>& call);
  void handleSetControllers(Call<pb::SetControllersRequest, pb::SetControllersResponse>& call);
  void handleRemoveCharacter(Call<pb::RemoveCharacterRequest, pb::RemoveCharacterResponse>& call);
  void handlePushSnapshot(Call<pb::PushSnapshotRequest, pb::PushSnapshotResponse>& call);
  void handleImmediate(Call<pb::ImmediateRequest, pb::ImmediateResponse>& call);
  void handleMonitor(Call<pb::MonitorRequest, pb::MonitorResponse>& call);
  void handlePurge(Call<pb::PurgeRequest, pb::PurgeResponse>& call);
  /// Calls answered with the tick they apply in (conversations R29, actions R33).
  template <typename Request, typename Response>
  void tickCall(Call<Request, Response>& call);
  void handleStartConversation(
      Call<pb::StartConversationRequest, pb::StartConversationResponse>& call);
  void handleSetSpeaker(Call<pb::SetSpeakerRequest, pb::SetSpeakerResponse>& call);
  void handleEndConversation(Call<pb::EndConversationRequest, pb::EndConversationResponse>& call);
  // R33: actions.
  void handleDefineAction(Call<pb::DefineActionRequest, pb::DefineActionResponse>& call);
  void handleStartAction(Call<pb::StartActionRequest, pb::StartActionResponse>& call);
  void handleAdvanceAction(Call<pb::AdvanceActionRequest, pb::AdvanceActionResponse>& call);
  void handleStopAction(Call<pb::StopActionRequest, pb::StopActionResponse>& call);
  void handleStep(Call<pb::StepRequest, pb::StepResponse>& call);
  void handleUpdateWatch(Call<pb::UpdateWatchRequest, pb::UpdateWatchResponse>& call);
  // The streaming ones, whose reactors parse each message they read.
  grpc::ServerReadReactor<grpc::ByteBuffer>* handleStreamSnapshots(
      grpc::CallbackServerContext* context, grpc::ByteBuffer* reply);
  grpc::ServerWriteReactor<grpc::ByteBuffer>* handleWatch(grpc::CallbackServerContext* context,
                                                          const grpc::ByteBuffer* request);

  /// Registers `handler` as the raw handler of the method taking `Request`.
  template <typename Request, typename Response>
  void serve(void (GazecastService::*handler)(Call<Request, Response>&));
  /// The index of the method taking `request_type` in gazecast.v1.Gazecast.
  int methodIndex(const google::protobuf::Descriptor* request_type);

  std::optional<Profile> preset(const std::string& name) const;
  pb::WorldInfo info(const HostedWorld& world) const;

  /// The shape of every call on a world: authorize, then run `work` on the world's strand
  /// (unless the world is closed or over its call budget) and finish with its status.
  template <typename Work>
  void onWorld(UnaryCall& call, const std::string& world_id, Work work, bool is_request = false);
  /// A command handler: onWorld, applying `command` (or refusing why it could not be
  /// converted) and handing the core's result to `answer`.
  template <typename C, typename Answer>
  void applyCommand(UnaryCall& call, const std::string& world_id, std::variant<C, Status> command,
                    Answer answer, bool is_request = false);

  /// Immediate and Monitor: applyCommand, answering with the request's outcome.
  template <typename Request, typename Response>
  void submit(Call<Request, Response>& call);

  ServiceOptions options_;
  WorldRegistry registry_;
  int served_ = 0;  ///< unary methods registered by serve()
};

}  // namespace gazecast::service
