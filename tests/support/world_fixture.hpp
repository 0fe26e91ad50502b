#pragma once
// Helpers shared by the core's tests: build small worlds, run them, and pick events and
// frames out of the results.

#include "commands.hpp"
#include "gazecast/world.hpp"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <functional>
#include <string>
#include <variant>
#include <vector>

namespace gazecast::testing {

inline ObjectState sphereAt(std::string id, Vec3 position, double radius = 0.2,
                            double interest = 0.0) {
  ObjectState o;
  o.id = std::move(id);
  o.position_m = position;
  o.shape = Sphere{radius};
  o.interest = interest;
  return o;
}

inline ObjectState boxAt(std::string id, Vec3 position, Vec3 half_extents, bool occluder = true,
                         double interest = 0.0) {
  ObjectState o;
  o.id = std::move(id);
  o.position_m = position;
  o.shape = Box{half_extents};
  o.occluder = occluder;
  o.interest = interest;
  return o;
}

inline Request objectRequest(std::string id, std::string object,
                             Glance glance = Glance::kDontCare) {
  Request r;
  r.id = std::move(id);
  r.requester = "test";
  r.target = Target::object(std::move(object));
  r.glance = glance;
  return r;
}

inline Request locationRequest(std::string id, Vec3 point, Glance glance = Glance::kDontCare) {
  Request r;
  r.id = std::move(id);
  r.requester = "test";
  r.target = Target::location(point);
  r.glance = glance;
  return r;
}

/// A world with one character standing at the origin facing +Z, and a record of
/// everything its steps produced.
class WorldFixture : public ::testing::Test {
 protected:
  explicit WorldFixture(Profile profile = Profile{}, std::uint64_t seed = 42)
      : world_({seed, 60.0}) {
    CharacterDef def;
    def.id = "c";
    def.profile = profile;
    EXPECT_TRUE(addCharacter(world_, def).ok());
  }

  void addObject(const ObjectState& o) { ASSERT_TRUE(putObject(world_, o).ok()); }

  SubmitOutcome immediate(const Request& r) {
    const CommandResult outcome = submitImmediate(world_, "c", r);
    EXPECT_TRUE(outcome.status.ok()) << outcome.status.message();
    return outcome.status.ok() ? std::get<SubmitOutcome>(outcome.value) : SubmitOutcome{};
  }
  SubmitOutcome monitor(const Request& r) {
    const CommandResult outcome = submitMonitor(world_, "c", r);
    EXPECT_TRUE(outcome.status.ok()) << outcome.status.message();
    return outcome.status.ok() ? std::get<SubmitOutcome>(outcome.value) : SubmitOutcome{};
  }

  /// Steps once and records the result.
  const StepResult& step() {
    const StepResult& r = world_.step();
    for (const auto& e : r.events) events_.push_back(e);
    for (const auto& a : r.awareness) awareness_.push_back(a);
    frames_.push_back(r.frames.at(0));
    return r;
  }
  void run(int ticks) {
    for (int i = 0; i < ticks; ++i) step();
  }
  /// Steps until the predicate holds on the last frame, at most max_ticks; true if it held.
  bool runUntil(const std::function<bool(const Frame&)>& done, int max_ticks = 6000) {
    for (int i = 0; i < max_ticks; ++i) {
      if (done(step().frames.at(0))) return true;
    }
    return false;
  }
  bool runUntilEvent(const std::string& request, EventKind kind, int max_ticks = 6000) {
    for (int i = 0; i < max_ticks; ++i) {
      step();
      if (hasEvent(request, kind)) return true;
    }
    return false;
  }

  std::vector<Event> eventsOf(const std::string& request) const {
    std::vector<Event> out;
    for (const auto& e : events_) {
      if (e.request == request) out.push_back(e);
    }
    return out;
  }
  std::vector<EventKind> kindsOf(const std::string& request) const {
    std::vector<EventKind> out;
    for (const auto& e : eventsOf(request)) out.push_back(e.kind);
    return out;
  }
  bool hasEvent(const std::string& request, EventKind kind) const {
    for (const auto& e : events_) {
      if (e.request == request && e.kind == kind) return true;
    }
    return false;
  }
  const Frame& lastFrame() const { return frames_.back(); }

  World world_;
  std::vector<Event> events_;
  std::vector<AwarenessChange> awareness_;
  std::vector<Frame> frames_;
};

/// R15 Request events: for an accepted immediate exactly one of LOCK_BUSY, REJECTED, ENDED,
/// CANCELLED; for a monitor exactly one of REJECTED, MONITOR_REMOVED, CANCELLED.
inline bool terminalKind(EventKind kind, bool is_monitor) {
  return kind == EventKind::kCancelled || kind == EventKind::kRejected ||
         (!is_monitor && (kind == EventKind::kLockBusy || kind == EventKind::kEnded)) ||
         (is_monitor && kind == EventKind::kMonitorRemoved);
}

inline int terminalCount(const std::vector<Event>& events, bool is_monitor) {
  int n = 0;
  for (const auto& e : events) n += terminalKind(e.kind, is_monitor);
  return n;
}

}  // namespace gazecast::testing
