#pragma once
// What shutdown waits for: the calls this service has not answered yet (OpenCalls), and the
// streams that wait on their client rather than on a world (ClientStreams), which closing
// the worlds alone would not end.

#include "thread_annotations.hpp"

#include <grpcpp/support/status.h>

#include <chrono>
#include <condition_variable>
#include <memory>
#include <utility>
#include <vector>

namespace gazecast::service {

// gRPC's own Shutdown waits for idle client connections to close until its deadline; the
// server uses this count to hand over with a short one once nothing of ours is open.
class OpenCalls {
 public:
  /// One open call, from construction until leave() (or destruction).
  class Scope {
   public:
    explicit Scope(OpenCalls& calls) : calls_(&calls) { calls_->enter(); }
    ~Scope() { leave(); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;
    void leave() {
      if (calls_ != nullptr) std::exchange(calls_, nullptr)->leave();
    }

   private:
    OpenCalls* calls_;
  };

  /// True when no call was open by `deadline`.
  bool waitIdle(std::chrono::steady_clock::time_point deadline) GAZECAST_EXCLUDES(mutex_);

 private:
  void enter() GAZECAST_EXCLUDES(mutex_);
  void leave() GAZECAST_EXCLUDES(mutex_);

  Mutex mutex_;
  std::condition_variable_any idle_;
  int open_ GAZECAST_GUARDED_BY(mutex_) = 0;
};

class ClientStreams {
 public:
  class Stream {
   public:
    virtual ~Stream() = default;
    virtual void end(const grpc::Status& status) = 0;
  };
  void add(const std::shared_ptr<Stream>& stream) GAZECAST_EXCLUDES(mutex_);
  /// Ends every stream still open with `status` (outside the lock: end() may re-enter).
  void endAll(const grpc::Status& status) GAZECAST_EXCLUDES(mutex_);

 private:
  Mutex mutex_;
  // Streams own themselves until OnDone; a finished one simply expires here.
  std::vector<std::weak_ptr<Stream>> open_ GAZECAST_GUARDED_BY(mutex_);
};

}  // namespace gazecast::service
