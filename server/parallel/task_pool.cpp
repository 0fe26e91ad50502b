#include "task_pool.hpp"

#include <algorithm>

namespace gazecast {

TaskPool::TaskPool(int threads) {
  queue_.reserve(64);
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { work(); });
}

TaskPool::~TaskPool() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& worker : workers_) worker.join();
}

std::size_t TaskPool::take(Job& job) {
  const std::size_t task = job.next++;
  if (job.next == job.tasks) queue_.erase(std::find(queue_.begin(), queue_.end(), &job));
  return task;
}

void TaskPool::finish(Job& job) {
  if (++job.done == job.tasks) finished_.notify_all();
}

void TaskPool::run(std::size_t tasks, const TaskFn& work) {
  if (workers_.empty() || tasks < 2) {
    for (std::size_t i = 0; i < tasks; ++i) work(i);
    return;
  }
  Job job{&work, tasks};
  std::unique_lock lock(mutex_);
  queue_.push_back(&job);
  wake_.notify_all();
  while (job.next < job.tasks) {
    const std::size_t task = take(job);
    lock.unlock();
    work(task);
    lock.lock();
    finish(job);
  }
  // The job lives on this stack: return only once every thread that took a task of it has
  // finished with it (they touch it only under the mutex).
  finished_.wait(lock, [&] { return job.done == job.tasks; });
}

void TaskPool::work() {
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;
    Job& job = *queue_.front();
    const std::size_t task = take(job);
    lock.unlock();
    (*job.work)(task);
    lock.lock();
    finish(job);
  }
}

}  // namespace gazecast
