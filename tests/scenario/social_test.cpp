// Social gaze (beyond-the-paper.md R26-R32) over whole scenes.

#include "runner.hpp"
#include "scene.hpp"
#include "shipped_scenes.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

namespace gazecast {
namespace {

Scene loadScene(const std::string& name) { return testing::loadShippedScene(name); }

std::map<std::string, std::vector<Event>> eventsByRequest(const Scene& scene) {
  std::map<std::string, std::vector<Event>> by_request;
  RunOptions options;
  options.warn = [](const std::string& w) { ADD_FAILURE() << w; };
  EXPECT_FALSE(runScene(scene, options, [&](const StepResult& r) {
    for (const Event& e : r.events) by_request[e.request].push_back(e);
  }));
  return by_request;
}

// R31, the alarm scene: the tour's look at the painting (priority 1) is taken by the alarm
// (priority 10), ending ENDED(PREEMPTED) as its one terminal event; a second tour request
// and a second alarm of the same priority get LOCK_BUSY naming the holder of the moment.
TEST(PriorityTest, TheAlarmTakesTheLockFromTheTour) {
  auto events = eventsByRequest(loadScene("priority.json"));
  const auto kinds = [&](const std::string& id) {
    std::vector<EventKind> out;
    for (const Event& e : events[id]) out.push_back(e.kind);
    return out;
  };
  EXPECT_EQ(kinds("admire"),
            (std::vector{EventKind::kAccepted, EventKind::kStarted, EventKind::kEnded}));
  EXPECT_EQ(events["admire"].back().reason, Reason::kPreempted);
  EXPECT_EQ(kinds("window-peek"), std::vector{EventKind::kLockBusy});
  EXPECT_EQ(events["window-peek"][0].holder, "admire");
  EXPECT_EQ(kinds("alarm-ring"), (std::vector{EventKind::kAccepted, EventKind::kStarted,
                                              EventKind::kArrived, EventKind::kEnded}));
  EXPECT_EQ(events["alarm-ring"].back().reason, Reason::kNone);
  EXPECT_EQ(kinds("alarm-again"), std::vector{EventKind::kLockBusy});
  EXPECT_EQ(events["alarm-again"][0].holder, "alarm-ring");
  EXPECT_EQ(events["back-to-it"].back().kind, EventKind::kEnded);
}

}  // namespace
}  // namespace gazecast
