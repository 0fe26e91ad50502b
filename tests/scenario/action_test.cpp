// R33-R34 actions: the paper's Figures 9-11 as shipped scenes (drink, shelf, catch-react),
// one terminal event for every action and every request it makes wherever it ends, and
// strict refusals of bad templates and bindings.

#include "commands.hpp"
#include "runner.hpp"
#include "shipped_scenes.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <vector>

namespace gazecast {
namespace {

using namespace gazecast::testing;

struct Recorded {
  std::vector<Event> events;
  std::map<std::int64_t, std::vector<Frame>> frames;  // by tick
};

Recorded record(const Scene& scene, std::uint64_t seed) {
  Recorded out;
  RunOptions options;
  options.seed = seed;
  EXPECT_FALSE(runScene(scene, options, [&](const StepResult& r) {
    out.events.insert(out.events.end(), r.events.begin(), r.events.end());
    out.frames[r.tick] = r.frames;
  }));
  return out;
}

const Frame& frameOf(const Recorded& r, std::int64_t tick, const std::string& character) {
  const auto& frames = r.frames.at(tick);
  return *std::find_if(frames.begin(), frames.end(),
                       [&](const Frame& f) { return f.character == character; });
}

std::vector<const Event*> actionEvents(const Recorded& r, const std::string& character) {
  std::vector<const Event*> list;
  for (const Event& e : r.events) {
    if (!e.action.empty() && e.character == character) list.push_back(&e);
  }
  return list;
}

double pitchDeg(const Vec3& d) {
  return std::atan2(d.y, std::hypot(d.x, d.z)) * 180.0 / std::numbers::pi;
}

// Figure 10: the events in order; while sipping the head holds (under 1 deg) and the eyes
// stay downcast; the last glance at the companion comes without a head turn.
TEST(ActionTest, DrinkKeepsTheHeadStillWithTheEyesDowncastAndGlancesWithoutAHeadTurn) {
  const Scene scene = loadShippedScene("drink.json");
  const double preferred_pitch = scene.characters[0].profile.preferred_pitch_deg;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Recorded r = record(scene, seed);
    const auto events = actionEvents(r, "drinker");
    std::vector<std::string> seen;
    for (const Event* e : events) {
      seen.push_back(std::string(toString(e->kind)) + (e->period.empty() ? "" : " " + e->period));
      EXPECT_EQ(e->requester, "avatar");
    }
    ASSERT_EQ(seen, (std::vector<std::string>{"ACTION_STARTED", "PERIOD_STARTED reach",
                                              "PERIOD_STARTED lift", "PERIOD_STARTED sip",
                                              "PERIOD_STARTED lower", "ACTION_ENDED"}));
    const std::int64_t sip = events[3]->tick, lower = events[4]->tick, end = events[5]->tick;
    const Frame& at_sip = frameOf(r, sip, "drinker");
    for (std::int64_t t = sip; t < lower; ++t) {
      const Frame& f = frameOf(r, t, "drinker");
      EXPECT_LT(std::abs(f.head_yaw_deg - at_sip.head_yaw_deg), 1.0) << "tick " << t;
      EXPECT_LT(std::abs(f.head_pitch_deg - at_sip.head_pitch_deg), 1.0) << "tick " << t;
      EXPECT_LT(std::abs(f.shoulder_yaw_deg - at_sip.shoulder_yaw_deg), 1.0) << "tick " << t;
      EXPECT_LT(pitchDeg(f.gaze_dir), preferred_pitch) << "tick " << t;
      EXPECT_EQ(f.focus_object, "can") << "tick " << t;
    }
    // The glance: started, on the companion, with the head where the sip left it.
    bool arrived = false;
    for (const Event& e : r.events) {
      arrived = arrived ||
                (e.requester == "action:drink" && e.kind == EventKind::kArrived && e.tick > lower);
    }
    EXPECT_TRUE(arrived);
    const Frame& at_lower = frameOf(r, lower, "drinker");
    for (std::int64_t t = lower; t <= end; ++t) {
      const Frame& f = frameOf(r, t, "drinker");
      EXPECT_LT(std::abs(f.head_yaw_deg - at_lower.head_yaw_deg), 1.0) << "tick " << t;
      EXPECT_LT(std::abs(f.head_pitch_deg - at_lower.head_pitch_deg), 1.0) << "tick " << t;
    }
    EXPECT_EQ(frameOf(r, lower + 6, "drinker").focus_character, "friend");
  }
}

// Figure 11: the catcher looks around, becomes aware of the ball, watches it; the action
// starts once, when the ball is within within_m on a collision course, the ball bound. The
// stray ball, tagged alike but passing by, never starts it.
TEST(ActionTest, CatchStartsOnceWhenTheBallIsNearOnACollisionCourse) {
  const Scene scene = loadShippedScene("catch-react.json");
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Recorded r = record(scene, seed);
    std::vector<const Event*> started;
    for (const Event* e : actionEvents(r, "catcher"))
      if (e->kind == EventKind::kActionStarted) started.push_back(e);
    ASSERT_EQ(started.size(), 1u);
    EXPECT_EQ(started[0]->requester, "react:ball");
    const Frame& at_start = frameOf(r, started[0]->tick, "catcher");
    const auto course = std::find_if(at_start.collisions.begin(), at_start.collisions.end(),
                                     [](const CollisionCourse& c) { return c.object == "ball"; });
    EXPECT_NE(course, at_start.collisions.end());
    // Before it: looked around (some undirected look) and watched the ball (a monitor look).
    bool looked_around = false, watched = false;
    for (const auto& [tick, frames] : r.frames) {
      if (tick >= started[0]->tick) break;
      for (const Frame& f : frames) {
        looked_around = looked_around || f.source == Source::kUndirected;
        watched = watched || (f.focus_object == "ball" && f.source != Source::kUndirected);
      }
    }
    EXPECT_TRUE(looked_around);
    EXPECT_TRUE(watched);
    // The ball is bound: the action's first look is at it.
    const Frame& after = frameOf(r, started[0]->tick + 2, "catcher");
    EXPECT_EQ(after.focus_object, "ball");
  }
  // Without the approaching ball only the stray one is left: nothing starts.
  Scene stray_only = scene;
  std::erase_if(stray_only.objects, [](const ObjectState& o) { return o.id == "ball"; });
  std::erase_if(stray_only.script, [](const ScriptStep&) { return true; });
  const Recorded r = record(stray_only, 1);
  EXPECT_TRUE(actionEvents(r, "catcher").empty());
  bool aware_of_stray = false;
  for (const auto& [tick, frames] : r.frames)
    for (const Frame& f : frames) aware_of_stray = aware_of_stray || f.focus_object == "stray";
  EXPECT_TRUE(aware_of_stray);  // seen and watched, but not on a collision course
}

// A world with a drinker, a friend and a can, the drink action defined.
class ActionWorld : public ::testing::Test {
 protected:
  void SetUp() override {
    const Scene scene = loadShippedScene("drink.json");
    ASSERT_TRUE(world_.apply(cmd::DefineAction{scene.actions[0]}).status.ok());
    ASSERT_TRUE(world_.apply(cmd::Snapshot::upserting(scene.objects[1])).status.ok());
    for (const CharacterDef& def : scene.characters) ASSERT_TRUE(addCharacter(world_, def).ok());
    // A monitor of the action's on the friend, so every ending has one to remove.
    ActionTemplate watcher;
    watcher.name = "watch";
    watcher.targets = {"who"};
    ActionPeriod look;
    look.name = "look";
    look.at_s = 0.0;
    ActionRequest monitor;
    monitor.kind = ActionRequest::Kind::kMonitor;
    monitor.target = "who";
    look.requests = {monitor};
    ActionPeriod hold;
    hold.name = "hold";  // client-driven
    hold.keep_head_still = true;
    watcher.periods = {look, hold};
    ASSERT_TRUE(world_.apply(cmd::DefineAction{watcher}).status.ok());
  }
  Status start(const std::string& action = "drink") {
    cmd::StartAction c{"drinker", action, "me", {}};
    if (action == "drink") {
      c.bindings = {{"cup", Target::object("can")}, {"companion", Target::character("friend")}};
    } else {
      c.bindings = {{"who", Target::character("friend")}};
    }
    return world_.apply(c).status;
  }
  void run(int ticks) {
    for (int i = 0; i < ticks; ++i) take(world_.step());
  }
  void take(const StepResult& r) {
    events_.insert(events_.end(), r.events.begin(), r.events.end());
  }
  // Every action and every request it made ended exactly once.
  void expectAllEndedOnce(Reason action_reason) {
    std::map<std::string, std::vector<Event>> by_request;
    std::map<std::string, std::vector<EventKind>> by_action;
    for (const Event& e : events_) {
      if (!e.action.empty()) {
        by_action[e.action].push_back(e.kind);
        if (e.kind == EventKind::kActionCancelled) {
          EXPECT_EQ(e.reason, action_reason);
        }
      } else if (e.requester.starts_with("action:")) {
        by_request[e.request].push_back(e);
      }
    }
    EXPECT_FALSE(by_action.empty());
    for (const auto& [name, kinds] : by_action) {
      EXPECT_EQ(kinds.front(), EventKind::kActionStarted) << name;
      EXPECT_EQ(std::count_if(kinds.begin(), kinds.end(),
                              [](EventKind k) {
                                return k == EventKind::kActionEnded ||
                                       k == EventKind::kActionCancelled;
                              }),
                1)
          << name;
    }
    for (const auto& [id, events] : by_request) {
      const bool monitor =
          std::any_of(events.begin(), events.end(),
                      [](const Event& e) { return e.kind == EventKind::kMonitorRemoved; }) ||
          id.starts_with("action:watch");
      EXPECT_EQ(terminalCount(events, monitor), 1) << id;
      EXPECT_TRUE(terminalKind(events.back().kind, monitor)) << id;
    }
  }

  World world_{WorldDef{7, 60.0}};
  std::vector<Event> events_;
};

TEST_F(ActionWorld, StopActionEndsTheActionAndItsRequestsOnce) {
  ASSERT_TRUE(start().ok());
  ASSERT_TRUE(start("watch").ok());
  run(150);  // drink in its lift, watch holding the head
  EXPECT_EQ(world_.actions().size(), 2u);
  ASSERT_TRUE(world_.apply(cmd::StopAction{"drinker", "drink"}).status.ok());
  ASSERT_TRUE(world_.apply(cmd::StopAction{"drinker", "watch"}).status.ok());
  run(5);
  EXPECT_TRUE(world_.actions().empty());
  expectAllEndedOnce(Reason::kActionStopped);
  EXPECT_EQ(world_.apply(cmd::StopAction{"drinker", "drink"}).status.code(), StatusCode::kNotFound);
}

TEST_F(ActionWorld, RemovingTheCharacterCancelsItsActions) {
  ASSERT_TRUE(start().ok());
  ASSERT_TRUE(start("watch").ok());
  run(100);
  ASSERT_TRUE(world_.apply(cmd::RemoveCharacter{"drinker"}).status.ok());
  run(3);
  EXPECT_TRUE(world_.actions().empty());
  expectAllEndedOnce(Reason::kCharacterRemoved);
}

TEST_F(ActionWorld, EndingTheWorldCancelsItsActions) {
  ASSERT_TRUE(start().ok());
  ASSERT_TRUE(start("watch").ok());
  run(100);
  take(world_.end(Reason::kWorldDeleted));
  EXPECT_TRUE(world_.actions().empty());
  expectAllEndedOnce(Reason::kWorldDeleted);
}

TEST_F(ActionWorld, AnActionsMonitorsAreGoneWhenItEnds) {
  ASSERT_TRUE(start("watch").ok());
  run(30);
  // Client-driven: the hold period waits for AdvanceAction, then a second one ends it.
  EXPECT_EQ(world_.actions().at(0).period, "look");
  ASSERT_TRUE(world_.apply(cmd::AdvanceAction{"drinker", "watch"}).status.ok());
  run(1);
  EXPECT_EQ(world_.actions().at(0).period, "hold");
  ASSERT_TRUE(world_.apply(cmd::AdvanceAction{"drinker", "watch"}).status.ok());
  EXPECT_EQ(world_.apply(cmd::AdvanceAction{"drinker", "watch"}).status.code(),
            StatusCode::kInvalid);  // already ending
  run(1);
  EXPECT_TRUE(world_.actions().empty());
  bool removed = false;
  for (const Event& e : events_)
    removed = removed || (e.kind == EventKind::kMonitorRemoved && e.reason == Reason::kActionEnded);
  EXPECT_TRUE(removed);
  expectAllEndedOnce(Reason::kNone);
}

// R9 with R33: a keep-head-still period refuses a look that needs the head.
TEST_F(ActionWorld, AKeepHeadStillPeriodRefusesHeadTurningLooks) {
  ASSERT_TRUE(start("watch").ok());
  ASSERT_TRUE(world_.apply(cmd::AdvanceAction{"drinker", "watch"}).status.ok());
  run(3);
  ASSERT_EQ(world_.actions().at(0).period, "hold");
  const auto r = world_.apply(cmd::Immediate{"drinker", locationRequest("aside", {3, 1.6, 1})});
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(std::get<SubmitOutcome>(r.value).kind, EventKind::kRejected)
      << std::get<SubmitOutcome>(r.value).holder;
  EXPECT_EQ(std::get<SubmitOutcome>(r.value).reason, Reason::kHeadMustStayStill);
}

// The model's lock applies to an action's immediate requests: LOCK_BUSY, to "action:NAME".
TEST_F(ActionWorld, AnActionsImmediateCanFindTheLockBusy) {
  ASSERT_TRUE(
      world_.apply(cmd::Immediate{"drinker", locationRequest("far", {8, 1.6, 6})}).status.ok());
  ASSERT_TRUE(start().ok());
  run(1);
  const auto busy = std::find_if(events_.begin(), events_.end(), [](const Event& e) {
    return e.requester == "action:drink" && e.kind == EventKind::kLockBusy;
  });
  ASSERT_NE(busy, events_.end());
  EXPECT_EQ(busy->holder, "far");
}

TEST_F(ActionWorld, BadTemplatesAndBindingsAreRefusedWithWhatAndWhere) {
  const auto refused = [&](const Command& c) { return world_.apply(c).status; };
  ActionTemplate bad = *world_.findActionTemplate("drink");
  bad.name = "bad";
  bad.periods[1].requests[0].target = "mug";
  Status s = refused(cmd::DefineAction{bad});
  EXPECT_EQ(s.code(), StatusCode::kInvalid);
  EXPECT_NE(s.message().find("periods[1] 'lift': requests[0]: unknown target 'mug'"),
            std::string::npos)
      << s.message();
  bad = *world_.findActionTemplate("drink");
  bad.name = "bad";
  bad.periods[2].at_s = 0.5;
  s = refused(cmd::DefineAction{bad});
  EXPECT_NE(s.message().find("periods[2] 'sip': at_s"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("before the period before it"), std::string::npos);
  EXPECT_EQ(world_.actionNames(),
            (std::vector<std::string>{"drink", "watch"}));  // nothing half-defined

  const auto start_with = [&](std::vector<std::pair<std::string, Target>> bindings,
                              const std::string& action = "drink") {
    return refused(cmd::StartAction{"drinker", action, "me", std::move(bindings)});
  };
  s = start_with({{"cup", Target::object("can")}});
  EXPECT_EQ(s.message(),
            "character 'drinker': action 'drink': bindings: target 'companion' is not bound");
  s = start_with({{"cup", Target::object("can")},
                  {"companion", Target::character("friend")},
                  {"saucer", Target::object("can")}});
  EXPECT_NE(s.message().find("'saucer': not a target of the action (its targets: cup, companion)"),
            std::string::npos)
      << s.message();
  s = start_with({{"cup", Target::object("mug")}, {"companion", Target::character("friend")}});
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("object 'mug' is not in the world"), std::string::npos);
  s = start_with({{"cup", Target::object("can")}, {"companion", Target::character("drinker")}});
  EXPECT_NE(s.message().find("cannot look at itself"), std::string::npos);
  EXPECT_EQ(start_with({}, "dance").code(), StatusCode::kNotFound);
  EXPECT_TRUE(world_.actions().empty());
  ASSERT_TRUE(start().ok());
  EXPECT_EQ(start().code(), StatusCode::kAlreadyExists);
  run(1);
  const auto started = std::count_if(events_.begin(), events_.end(), [](const Event& e) {
    return e.kind == EventKind::kActionStarted;
  });
  EXPECT_EQ(started, 1);  // the refused starts left no trace
  // A react controller must name a defined action with a target.
  ControllerSpec react(ControllerKind::kReact, "ball");
  react.action = "juggle";
  s = refused(cmd::SetControllers{"friend", {react}});
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("action 'juggle' is not defined"), std::string::npos) << s.message();
}

// A look that outlives its action (one ended by duration_s) keeps its id; running the action
// again on the character numbers its look past it instead of colliding (DUPLICATE_ID). Found
// by the sequence fuzzer (tests/fuzz/regressions/sequence_fuzzer).
TEST_F(ActionWorld, ARestartedActionsLooksDoNotCollideWithTheLastRunsLiveLook) {
  ActionTemplate point;
  point.name = "point";
  point.targets = {"at"};
  point.duration_s = 0.1;
  ActionPeriod now;
  now.name = "now";
  now.at_s = 0.0;
  ActionRequest look;
  look.target = "at";
  look.length_s = 5.0;  // far longer than the action
  now.requests = {look};
  point.periods = {now};
  ASSERT_TRUE(world_.apply(cmd::DefineAction{point}).status.ok());
  const auto start_point = [&] {
    return world_
        .apply(cmd::StartAction{"drinker", "point", "me", {{"at", Target::location({3, 1.6, 2})}}})
        .status;
  };
  ASSERT_TRUE(start_point().ok());
  run(12);
  ASSERT_TRUE(world_.actions().empty());  // ended by its duration, its look still live
  ASSERT_TRUE(start_point().ok());
  run(1);
  std::map<std::string, std::vector<Event>> by_request;
  for (const Event& e : events_)
    if (e.requester == "action:point") by_request[e.request].push_back(e);
  ASSERT_EQ(by_request.size(), 2u);
  EXPECT_EQ(by_request["action:point:immediate:1"].front().kind, EventKind::kAccepted);
  // The model's own answer to a look under the first one's lock (R3 Immediate lock), not REJECTED.
  const std::vector<Event>& second = by_request["action:point:immediate:2"];
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].kind, EventKind::kLockBusy);
  EXPECT_EQ(second[0].holder, "action:point:immediate:1");
}

// A world saved in the middle of an action computes the same future.
TEST_F(ActionWorld, AWorldSavedMidActionCarriesOnIdentically) {
  ASSERT_TRUE(start().ok());
  ASSERT_TRUE(start("watch").ok());
  run(170);
  auto restored = World::restore(world_.save());
  ASSERT_TRUE(std::holds_alternative<World>(restored)) << std::get<Status>(restored).message();
  World& twin = std::get<World>(restored);
  for (int i = 0; i < 300; ++i) {
    world_.step();
    twin.step();
    ASSERT_EQ(world_.stateHash(), twin.stateHash()) << "tick " << i;
  }
}

}  // namespace
}  // namespace gazecast
