#pragma once
// A fixed set of worker threads that runs the core's tasks (gazecast/task_runner.hpp) for
// the simulator's and the server's --threads. The thread calling run() works through the
// tasks too, and waits only for tasks other threads have already taken, so worlds stepping
// on several threads at once share the workers without ever waiting on each other.

#include "gazecast/task_runner.hpp"

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

namespace gazecast {

class TaskPool final : public TaskRunner {
 public:
  /// `threads` in all, the callers of run() included: threads - 1 workers (none for 1).
  explicit TaskPool(int threads);
  ~TaskPool() override;
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  int threads() const override { return static_cast<int>(workers_.size()) + 1; }
  void run(std::size_t tasks, const TaskFn& work) override;

 private:
  struct Job {
    const TaskFn* work;
    std::size_t tasks;
    std::size_t next = 0;  // the first task no thread has taken
    std::size_t done = 0;
  };
  // Takes the next task of the oldest job (under mutex_); removes a job once all of its
  // tasks are taken.
  std::size_t take(Job& job);
  void finish(Job& job);  // under mutex_
  void work();

  std::mutex mutex_;
  std::condition_variable wake_;      // a job came, or the pool stops
  std::condition_variable finished_;  // a job's last task returned
  std::vector<Job*> queue_;           // jobs with tasks left to take, oldest first
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace gazecast
