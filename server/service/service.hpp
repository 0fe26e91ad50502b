#pragma once
// GazecastService: the gazecast.v1.Gazecast callback service. A thin adapter: it checks
// tokens and shapes, hands the work to the world's strand, and answers from there.

#include "gazecast/v1/service.grpc.pb.h"
#include "world_host.hpp"

#include <boost/asio/io_context.hpp>

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

namespace gazecast::service {

/// Metadata naming the world a call is for. Routers hash on it; StreamSnapshots needs it;
/// on any other call it must agree with the request's world_id.
inline constexpr char kRoutingKey[] = "x-gazecast-world";

struct ServiceOptions {
  std::string admin_token;  ///< empty: anyone may create worlds
  std::size_t max_worlds = 100;
  HostLimits host;
  std::size_t max_event_backlog = 10000;   ///< per watcher, before RESOURCE_EXHAUSTED
  std::map<std::string, Profile> presets;  ///< extra presets by name (from profile files)
  std::shared_ptr<Metrics> metrics = std::make_shared<Metrics>();
};

// Counts this service's open calls, so shutdown can tell when they are all answered.
// gRPC's own Shutdown waits for idle client connections to close until its deadline; the
// server uses the count to hand over with a short one once nothing of ours is open.
class OpenCalls {
 public:
  void enter() {
    std::lock_guard lock(mutex_);
    ++open_;
  }
  void leave() {
    std::lock_guard lock(mutex_);
    if (--open_ == 0) idle_.notify_all();
  }
  /// True when no call was open by `deadline`.
  bool waitIdle(std::chrono::steady_clock::time_point deadline) {
    std::unique_lock lock(mutex_);
    return idle_.wait_until(lock, deadline, [this] { return open_ == 0; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable idle_;
  int open_ = 0;
};

// Streams that wait on their client rather than on a world (StreamSnapshots between two
// messages), so closing the worlds does not end them: closeAll ends them through here.
class ClientStreams {
 public:
  class Stream {
   public:
    virtual ~Stream() = default;
    virtual void end(const grpc::Status& status) = 0;
  };
  void add(const std::shared_ptr<Stream>& stream) {
    std::lock_guard lock(mutex_);
    open_.insert(stream);
  }
  void remove(const Stream* stream) {
    std::lock_guard lock(mutex_);
    std::erase_if(open_, [stream](const auto& s) { return s.get() == stream; });
  }
  /// Ends every open stream with `status` (outside the lock: end() may call remove()).
  void endAll(const grpc::Status& status) {
    std::set<std::shared_ptr<Stream>> open;
    {
      std::lock_guard lock(mutex_);
      open = open_;
    }
    for (const auto& s : open) s->end(status);
  }

 private:
  std::mutex mutex_;
  std::set<std::shared_ptr<Stream>> open_;
};

// Watch is a raw method: its messages are assembled from bytes shared by all watchers.
class GazecastService final
    : public pb::Gazecast::WithRawCallbackMethod_Watch<pb::Gazecast::CallbackService> {
 public:
  GazecastService(boost::asio::io_context& io, ServiceOptions options);

  /// Creates a world directly (the start-up world); returns its token (`fixed_token`, or a
  /// random one when that is empty), or an error.
  std::variant<std::string, grpc::Status> createWorld(const pb::CreateWorldRequest& request,
                                                      const std::string& fixed_token = {});
  std::shared_ptr<WorldHost> findWorld(const std::string& id) const;
  /// Closes every world: CANCELLED for every live request, a status for every watcher;
  /// then ends every open StreamSnapshots with UNAVAILABLE. Blocks until each world's
  /// strand has done it.
  void closeAll();
  /// Waits until every call this service started has been answered, or `deadline`.
  bool waitForOpenCalls(std::chrono::steady_clock::time_point deadline) {
    return open_calls_.waitIdle(deadline);
  }

  grpc::ServerUnaryReactor* CreateWorld(grpc::CallbackServerContext*, const pb::CreateWorldRequest*,
                                        pb::CreateWorldResponse*) override;
  grpc::ServerUnaryReactor* DeleteWorld(grpc::CallbackServerContext*, const pb::DeleteWorldRequest*,
                                        pb::DeleteWorldResponse*) override;
  grpc::ServerUnaryReactor* GetWorld(grpc::CallbackServerContext*, const pb::GetWorldRequest*,
                                     pb::GetWorldResponse*) override;
  grpc::ServerUnaryReactor* ListWorlds(grpc::CallbackServerContext*, const pb::ListWorldsRequest*,
                                       pb::ListWorldsResponse*) override;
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
  /// The world a call names, if its token opens it; else the status to answer with.
  std::variant<std::shared_ptr<WorldHost>, grpc::Status> authorize(
      const grpc::CallbackServerContext* context, const std::string& world_id) const;
  bool isAdmin(const grpc::CallbackServerContext* context) const;
  std::optional<Profile> preset(const std::string& name) const;

  /// The shape of most handlers: authorize, then run `work` on the world's strand and
  /// finish the call with the status it returns.
  template <typename Work>
  grpc::ServerUnaryReactor* onWorld(grpc::CallbackServerContext* context,
                                    const std::string& world_id, Work work,
                                    bool is_request = false);

  boost::asio::io_context& io_;
  ServiceOptions options_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<WorldHost>> worlds_;
  OpenCalls open_calls_;
  ClientStreams client_streams_;
};

}  // namespace gazecast::service
