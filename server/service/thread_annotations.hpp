#pragma once
// Clang's thread-safety analysis (-Wthread-safety) for the places where threads meet: a
// mutex that declares itself a capability, a scoped lock, and the attributes that say which
// data a mutex guards. Other compilers see plain std::mutex code.

#include <mutex>

#if defined(__clang__)
#define GAZECAST_TSA(x) __attribute__((x))
#else
#define GAZECAST_TSA(x)
#endif

#define GAZECAST_CAPABILITY(name) GAZECAST_TSA(capability(name))
#define GAZECAST_SCOPED_CAPABILITY GAZECAST_TSA(scoped_lockable)
#define GAZECAST_GUARDED_BY(m) GAZECAST_TSA(guarded_by(m))
#define GAZECAST_REQUIRES(m) GAZECAST_TSA(requires_capability(m))
#define GAZECAST_EXCLUDES(m) GAZECAST_TSA(locks_excluded(m))
#define GAZECAST_ACQUIRE(...) GAZECAST_TSA(acquire_capability(__VA_ARGS__))
#define GAZECAST_RELEASE(...) GAZECAST_TSA(release_capability(__VA_ARGS__))

namespace gazecast::service {

class GAZECAST_CAPABILITY("mutex") Mutex {
 public:
  void lock() GAZECAST_ACQUIRE() { mutex_.lock(); }
  void unlock() GAZECAST_RELEASE() { mutex_.unlock(); }

 private:
  std::mutex mutex_;
};

class GAZECAST_SCOPED_CAPABILITY MutexLock {
 public:
  explicit MutexLock(Mutex& mutex) GAZECAST_ACQUIRE(mutex) : mutex_(mutex) { mutex_.lock(); }
  ~MutexLock() GAZECAST_RELEASE() { mutex_.unlock(); }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

 private:
  Mutex& mutex_;
};

}  // namespace gazecast::service
