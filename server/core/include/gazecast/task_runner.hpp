#pragma once
/// How a world spreads one tick's characters over threads it does not own. The core has
/// no threads: whoever drives a world (the server, the simulator) may hand it a TaskRunner,
/// and World::step then cuts its characters into contiguous ranges, steps each range with
/// its own event buffers, and joins the buffers in character order. The result is the same
/// bit for bit whatever the runner and its thread count (Box2D v3's rule for its workers).

#include <cstddef>

namespace gazecast {

/// A task body by reference, without the allocation a std::function may make: valid while
/// the callable it was made from lives.
class TaskFn {
 public:
  template <typename F>
  explicit TaskFn(const F& f)
      : call_([](const void* callable, std::size_t task) {
          (*static_cast<const F*>(callable))(task);
        }),
        callable_(&f) {}
  void operator()(std::size_t task) const { call_(callable_, task); }

 private:
  void (*call_)(const void*, std::size_t);
  const void* callable_;
};

class TaskRunner {
 public:
  virtual ~TaskRunner() = default;
  /// The threads that may run tasks at once, the caller of run() included.
  virtual int threads() const = 0;
  /// Calls work(0) .. work(tasks - 1), each once, on any threads, and returns when all have
  /// returned. May be called from several threads at once (worlds stepping side by side).
  virtual void run(std::size_t tasks, const TaskFn& work) = 0;
};

}  // namespace gazecast
