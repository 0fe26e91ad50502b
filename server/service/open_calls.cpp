#include "open_calls.hpp"

namespace gazecast::service {

void OpenCalls::enter() {
  MutexLock lock(mutex_);
  ++open_;
}

void OpenCalls::leave() {
  MutexLock lock(mutex_);
  if (--open_ == 0) idle_.notify_all();
}

bool OpenCalls::waitIdle(std::chrono::steady_clock::time_point deadline) {
  MutexLock lock(mutex_);
  return idle_.wait_until(mutex_, deadline,
                          [this]() GAZECAST_REQUIRES(mutex_) { return open_ == 0; });
}

void ClientStreams::add(const std::shared_ptr<Stream>& stream) {
  MutexLock lock(mutex_);
  std::erase_if(open_, [](const auto& s) { return s.expired(); });
  open_.push_back(stream);
}

void ClientStreams::endAll(const grpc::Status& status) {
  std::vector<std::shared_ptr<Stream>> open;
  {
    MutexLock lock(mutex_);
    for (const auto& s : open_) {
      if (auto stream = s.lock()) open.push_back(std::move(stream));
    }
    open_.clear();
  }
  for (const auto& s : open) s->end(status);
}

}  // namespace gazecast::service
