// Rule tests for the attention manager, through the public World API. Each test cites the
// rule of docs/model.md it checks.

#include "perception/spatial_index.hpp"
#include "world_fixture.hpp"

#include <cmath>

namespace gazecast {
namespace {

using namespace gazecast::testing;  // NOLINT: the test helpers

using testing::boxAt;
using testing::locationRequest;
using testing::objectRequest;
using testing::sphereAt;
using testing::terminalCount;

class AttentionManagerTest : public testing::WorldFixture {
 protected:
  AttentionManagerTest() {
    addObject(sphereAt("left", {3, 1.6, 5}));
    addObject(sphereAt("right", {-3, 1.6, 5}));
    addObject(sphereAt("ahead", {0, 1.5, 6}));
    run(5);
  }
};

// R2 Immediate shift: an accepted immediate request shifts attention in the same tick.
TEST_F(AttentionManagerTest, ImmediateShiftsAttentionInTheSameTick) {
  const std::uint64_t seq_before = lastFrame().look_seq;
  EXPECT_EQ(immediate(objectRequest("i1", "left")).kind, EventKind::kAccepted);
  const Frame& f = step().frames[0];
  EXPECT_EQ(f.source, Source::kImmediate);
  EXPECT_EQ(f.focus_object, "left");
  EXPECT_GT(f.look_seq, seq_before);
  EXPECT_EQ(kindsOf("i1"), (std::vector{EventKind::kAccepted, EventKind::kStarted}));
}

// R3 Immediate lock: a second immediate while locked is refused at once naming the holder; nothing
// changes.
TEST_F(AttentionManagerTest, LockBusyNamesHolderAndChangesNothing) {
  immediate(objectRequest("i1", "left"));
  step();
  auto busy = immediate(objectRequest("i2", "right"));
  EXPECT_EQ(busy.kind, EventKind::kLockBusy);
  EXPECT_EQ(busy.holder, "i1");
  EXPECT_EQ(busy.holder_requester, "test");
  const Frame& f = step().frames[0];
  EXPECT_EQ(f.focus_object, "left");
  const auto e = eventsOf("i2");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, EventKind::kLockBusy);
  EXPECT_EQ(e[0].holder, "i1");
}

Request withPriority(Request r, int priority) {
  r.priority = priority;
  return r;
}

// R31 Request priorities: a higher priority takes the lock. The holder in its look ends
// ENDED(PREEMPTED), its one terminal event, and the new request proceeds; equal or lower gets
// LOCK_BUSY.
TEST_F(AttentionManagerTest, AHigherPriorityPreemptsTheHolder) {
  immediate(objectRequest("low", "left", Glance::kGaze));
  step();
  ASSERT_EQ(kindsOf("low"), (std::vector{EventKind::kAccepted, EventKind::kStarted}));
  const auto same = immediate(withPriority(objectRequest("same", "right"), 0));
  EXPECT_EQ(same.kind, EventKind::kLockBusy);
  EXPECT_EQ(same.holder, "low");
  const auto below = immediate(withPriority(objectRequest("below", "right"), -3));
  EXPECT_EQ(below.kind, EventKind::kLockBusy);

  EXPECT_EQ(immediate(withPriority(objectRequest("alarm", "right"), 5)).kind, EventKind::kAccepted);
  EXPECT_EQ(step().frames[0].focus_object, "right");  // events made by calls come with it
  const auto low = eventsOf("low");
  ASSERT_EQ(low.size(), 3u);
  EXPECT_EQ(low.back().kind, EventKind::kEnded);
  EXPECT_EQ(low.back().reason, Reason::kPreempted);
  EXPECT_EQ(terminalCount(low, false), 1);
  EXPECT_EQ(kindsOf("alarm"), (std::vector{EventKind::kAccepted, EventKind::kStarted}));
  // The alarm holds the lock at its priority now.
  EXPECT_EQ(immediate(withPriority(objectRequest("again", "left"), 5)).kind, EventKind::kLockBusy);
  ASSERT_TRUE(runUntilEvent("alarm", EventKind::kArrived, 120));
  EXPECT_EQ(eventsOf("low").size(), 3u);  // nothing after its terminal event
}

// R31 Request priorities: a holder still waiting for its tick (ACCEPTED, not STARTED) is preempted
// too.
TEST_F(AttentionManagerTest, APendingHolderIsPreemptedBeforeItStarts) {
  immediate(objectRequest("first", "left"));
  EXPECT_EQ(immediate(withPriority(objectRequest("urgent", "right"), 1)).kind,
            EventKind::kAccepted);
  step();
  EXPECT_EQ(kindsOf("first"), (std::vector{EventKind::kAccepted, EventKind::kEnded}));
  EXPECT_EQ(eventsOf("first").back().reason, Reason::kPreempted);
  EXPECT_EQ(lastFrame().focus_object, "right");
  run(30);
  EXPECT_EQ(kindsOf("first").size(), 2u);
}

// R3 Immediate lock: the lock is released when eyes and head arrive; a later immediate then cuts
// the first look short (ENDED INTERRUPTED).
TEST_F(AttentionManagerTest, LockReleasedOnArrival) {
  immediate(objectRequest("i1", "left", Glance::kGaze));
  ASSERT_TRUE(runUntilEvent("i1", EventKind::kArrived, 120));
  EXPECT_EQ(lastFrame().phase, Phase::kFixating);
  EXPECT_EQ(immediate(objectRequest("i2", "right")).kind, EventKind::kAccepted);
  step();
  EXPECT_EQ(eventsOf("i1").back().kind, EventKind::kEnded);
  EXPECT_EQ(eventsOf("i1").back().reason, Reason::kInterrupted);
  EXPECT_EQ(lastFrame().focus_object, "right");
  EXPECT_EQ(terminalCount(eventsOf("i1"), false), 1);
}

// R3 (and the edge case): an immediate refused at processing still releases the
// lock and tells the requester.
TEST_F(AttentionManagerTest, ImmediateRejectedAtProcessingReleasesLock) {
  EXPECT_EQ(immediate(objectRequest("i1", "left")).kind, EventKind::kAccepted);
  ASSERT_TRUE(removeObject(world_, "left"));  // gone before the tick processes it
  step();
  const auto e = eventsOf("i1");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[1].kind, EventKind::kRejected);
  EXPECT_EQ(e[1].reason, Reason::kUnknownObject);
  EXPECT_EQ(immediate(objectRequest("i2", "right")).kind, EventKind::kAccepted);
}

// R1 Channel priority, R4 edge case: a monitor due while an immediate is active waits for that look
// to end.
TEST_F(AttentionManagerTest, MonitorDueDuringImmediateWaits) {
  immediate(objectRequest("i1", "left", Glance::kGaze));
  step();
  monitor(objectRequest("m1", "right"));
  ASSERT_TRUE(runUntilEvent("i1", EventKind::kEnded));
  // The monitor starts in the very tick the immediate look ends, not before.
  for (const auto& e : events_) {
    if (e.request == "m1" && e.kind == EventKind::kStarted) {
      EXPECT_EQ(e.tick, eventsOf("i1").back().tick);
    }
  }
  EXPECT_TRUE(hasEvent("m1", EventKind::kStarted));
  EXPECT_EQ(lastFrame().source, Source::kMonitor);
}

// R4 Monitor scheduling: among due monitors, the one furthest past its interval wins; a new one is
// due at once.
TEST_F(AttentionManagerTest, MonitorFurthestPastIntervalWins) {
  auto a = objectRequest("ma", "left");
  a.interval_s = 0.5;
  auto b = objectRequest("mb", "right");
  b.interval_s = 5.0;
  monitor(a);
  monitor(b);
  // R4 Monitor scheduling: both are due at once but wait for the current (undirected) look to end.
  ASSERT_TRUE(runUntilEvent("ma", EventKind::kStarted));
  EXPECT_FALSE(hasEvent("mb", EventKind::kStarted));  // both new: first in the array wins
  EXPECT_EQ(lastFrame().focus_object, "left");
  ASSERT_TRUE(runUntilEvent("ma", EventKind::kEnded));
  // Next: mb has never been chosen (infinitely overdue).
  EXPECT_EQ(lastFrame().focus_object, "right");
  ASSERT_TRUE(runUntilEvent("mb", EventKind::kEnded));
  // ma is overdue by more than its interval now, mb just chosen: ma comes back.
  const auto started_ma = [&] {
    int n = 0;
    for (const auto& e : eventsOf("ma")) n += e.kind == EventKind::kStarted;
    return n;
  };
  EXPECT_EQ(started_ma(), 2);
}

// R5 Monitor removal: removed after max_times looks.
TEST_F(AttentionManagerTest, MonitorRemovedAfterMaxTimes) {
  auto m = objectRequest("m1", "left", Glance::kGlance);
  m.interval_s = 0.0;
  m.max_times = 2;
  monitor(m);
  ASSERT_TRUE(runUntilEvent("m1", EventKind::kMonitorRemoved));
  const auto e = eventsOf("m1");
  int arrived = 0;
  for (const auto& x : e) arrived += x.kind == EventKind::kArrived;
  EXPECT_EQ(arrived, 2);
  EXPECT_EQ(e.back().reason, Reason::kMaxTimes);
  EXPECT_EQ(e[e.size() - 2].kind, EventKind::kEnded);
  EXPECT_EQ(terminalCount(e, true), 1);
}

// R5 edge case: a monitor whose object leaves the world is removed with OBJECT_REMOVED.
TEST_F(AttentionManagerTest, MonitorRemovedWhenObjectLeaves) {
  monitor(objectRequest("m1", "right"));
  step();
  ASSERT_TRUE(removeObject(world_, "right"));
  step();
  const auto e = eventsOf("m1");
  EXPECT_EQ(e.back().kind, EventKind::kMonitorRemoved);
  EXPECT_EQ(e.back().reason, Reason::kObjectRemoved);
  EXPECT_EQ(terminalCount(e, true), 1);
  EXPECT_NE(lastFrame().focus_object, "right");
}

// R5 Monitor removal: removed when the target is nearer than min distance, checked every tick.
TEST_F(AttentionManagerTest, MonitorRemovedWhenTooClose) {
  auto m = objectRequest("m1", "ahead");
  m.min_distance_m = 2.0;
  monitor(m);
  step();
  BodyPose walk;
  walk.velocity_m_s = {0, 0, 2.0};  // reaches z = 4 (2 m before the object) after 2 s
  ASSERT_TRUE(setBody(world_, "c", walk).ok());
  ASSERT_TRUE(runUntilEvent("m1", EventKind::kMonitorRemoved, 300));
  EXPECT_EQ(eventsOf("m1").back().reason, Reason::kTooClose);
  // Removed in the first tick whose pose is nearer than 2 m (findBody shows the next tick).
  EXPECT_NEAR(world_.findBody("c")->position_m.z - 2.0 / 60.0, 4.0, 2.0 / 60.0 + 1e-9);
}

// R5 Monitor removal: Purge by request, by requester, by target; an unknown id is harmless and
// reported.
TEST_F(AttentionManagerTest, PurgeByRequestRequesterAndTarget) {
  auto m1 = objectRequest("m1", "left");
  auto m2 = objectRequest("m2", "right");
  m2.requester = "nav";
  auto m3 = objectRequest("m3", "ahead");
  auto m4 = objectRequest("m4", "ahead");
  for (const auto& m : {m1, m2, m3, m4}) monitor(m);
  step();
  EXPECT_EQ(purge(world_, "c", byRequest("m1", "test")), 1);
  EXPECT_EQ(purge(world_, "c", byRequester("nav")), 1);
  EXPECT_EQ(purge(world_, "c", byTarget(Target::object("ahead"))), 2);
  EXPECT_EQ(purge(world_, "c", byRequest("nope", "test")), 0);
  step();
  for (const char* id : {"m1", "m2", "m3", "m4"}) {
    EXPECT_EQ(eventsOf(id).back().kind, EventKind::kMonitorRemoved) << id;
    EXPECT_EQ(eventsOf(id).back().reason, Reason::kPurged) << id;
    EXPECT_EQ(terminalCount(eventsOf(id), true), 1) << id;
  }
  const auto unknown = eventsOf("nope");
  ASSERT_EQ(unknown.size(), 1u);
  EXPECT_EQ(unknown[0].reason, Reason::kUnknownRequest);
  EXPECT_EQ(unknown[0].requester, "test");
  EXPECT_EQ(lastFrame().source, Source::kUndirected);
}

// R9 Request rejection: each rejection reason, in the rule's order.
TEST_F(AttentionManagerTest, RejectionReasons) {
  EXPECT_EQ(immediate(objectRequest("r1", "ghost")).reason, Reason::kUnknownObject);
  EXPECT_EQ(immediate(locationRequest("r2", {0, 1.6, -3})).reason, Reason::kTooClose);
  addObject(boxAt("wall", {0, 1.5, 3}, {2, 2, 0.1}));
  EXPECT_EQ(immediate(objectRequest("r3", "ahead")).reason, Reason::kOccluded);
  // The occluder itself is not hidden by itself.
  auto wall = objectRequest("r4", "wall");
  EXPECT_EQ(immediate(wall).kind, EventKind::kAccepted);
  step();
  ASSERT_TRUE(runUntilEvent("r4", EventKind::kEnded));
  auto behind_head = locationRequest("r5", {5, 1.6, 1});  // ~75 deg to the left
  behind_head.keep_head_still = true;
  EXPECT_EQ(immediate(behind_head).reason, Reason::kHeadMustStayStill);
  // Too close wins over occluded when both hold (order of R9).
  auto close_and_hidden = locationRequest("r6", {0, 1.6, 3.2});
  close_and_hidden.min_distance_m = 4.0;
  EXPECT_EQ(immediate(close_and_hidden).reason, Reason::kTooClose);
  step();  // submission events come out with the next tick
  for (const char* id : {"r1", "r2", "r3", "r5", "r6"}) {
    EXPECT_EQ(terminalCount(eventsOf(id), false), 1) << id;
  }
}

// R9 for monitors: a due look that is refused is SKIPPED and the monitor stays.
TEST_F(AttentionManagerTest, RefusedMonitorLookIsSkippedAndStays) {
  addObject(boxAt("screen", {0, 1.5, 3}, {2, 2, 0.1}, false));
  auto m = objectRequest("m1", "ahead");
  m.interval_s = 1.0;
  monitor(m);
  ObjectState screen = *world_.findObject("screen");
  screen.occluder = true;  // hides "ahead" from now on
  ASSERT_TRUE(putObject(world_, screen).ok());
  run(600);
  int skipped = 0;
  for (const auto& e : eventsOf("m1")) {
    skipped += e.kind == EventKind::kSkipped;
    if (e.kind == EventKind::kSkipped) {
      EXPECT_EQ(e.reason, Reason::kOccluded);
    }
  }
  EXPECT_GE(skipped, 2);   // retried when due at a look's end, not every tick
  EXPECT_LE(skipped, 11);  // at most once per interval over 10 s
  EXPECT_EQ(terminalCount(eventsOf("m1"), true), 0);
}

// R10 Look length: a look's length counts from arrival, so every uninterrupted look arrives first.
TEST_F(AttentionManagerTest, EveryLookArrivesBeforeItEnds) {
  run(60 * 60);
  std::uint64_t seq = 0;
  bool fixated = true;
  for (const auto& f : frames_) {
    if (f.look_seq != seq) {
      EXPECT_TRUE(fixated) << "look " << seq << " ended before arriving";
      seq = f.look_seq;
      fixated = false;
    }
    fixated = fixated || f.phase == Phase::kFixating;
  }
}

// R14 Target tracking: the fixation point follows a moving object every tick.
TEST_F(AttentionManagerTest, TracksMovingObject) {
  ObjectState ball = sphereAt("ball", {-4, 1.6, 6}, 0.1);
  ball.velocity_m_s = {2, 0, 0};
  addObject(ball);
  immediate(objectRequest("i1", "ball", Glance::kGaze));
  ASSERT_TRUE(runUntilEvent("i1", EventKind::kArrived, 120));
  int tracked = 0;
  while (!hasEvent("i1", EventKind::kEnded)) {
    const Vec3 ball_now = world_.findObject("ball")->position_m;  // as the next tick sees it
    const Frame& f = step().frames[0];
    if (f.source != Source::kImmediate) break;
    EXPECT_EQ(f.focus_object, "ball");
    EXPECT_NEAR(f.focus_point.x, ball_now.x, 1e-9);
    EXPECT_LT(glm::length(f.fixation - f.focus_point), 0.1);  // the eyes keep up
    ++tracked;
  }
  EXPECT_GT(tracked, 5);
}

// Conventions: between pose updates the body moves by its velocity.
TEST_F(AttentionManagerTest, BodyMovesByDeadReckoning) {
  BodyPose walk;
  walk.velocity_m_s = {0, 0, 1.2};
  ASSERT_TRUE(setBody(world_, "c", walk).ok());
  run(60);
  EXPECT_NEAR(world_.findBody("c")->position_m.z, 1.2, 1e-9);
}

// R15 Request events: each accepted request gets exactly one terminal event, even at shutdown.
TEST_F(AttentionManagerTest, ExactlyOneTerminalEventIncludingShutdown) {
  immediate(objectRequest("i1", "left", Glance::kGaze));
  monitor(objectRequest("m1", "right"));
  run(3);
  for (const auto& e : world_.end().events) events_.push_back(e);
  EXPECT_EQ(eventsOf("i1").back().kind, EventKind::kCancelled);
  EXPECT_EQ(eventsOf("m1").back().kind, EventKind::kCancelled);
  EXPECT_EQ(terminalCount(eventsOf("i1"), false), 1);
  EXPECT_EQ(terminalCount(eventsOf("m1"), true), 1);
}

TEST_F(AttentionManagerTest, DuplicateLiveIdIsRejected) {
  monitor(objectRequest("x", "left"));
  EXPECT_EQ(immediate(objectRequest("x", "right")).reason, Reason::kDuplicateId);
  EXPECT_EQ(monitor(objectRequest("x", "right")).reason, Reason::kDuplicateId);
}

// R19 Awareness list: awareness from attention, from the interest controller, and leaving with the
// object.
TEST_F(AttentionManagerTest, AwarenessJoinsAndLeaves) {
  immediate(objectRequest("i1", "left"));
  step();
  auto list = world_.awareness("c");
  EXPECT_NE(std::find(list.begin(), list.end(), "left"), list.end());
  addObject(sphereAt("statue", {0, 1.6, 8}, 0.5, 0.9));  // interesting, ahead, in view
  run(kSweepPhases);  // the periphery sweep covers everything in kSweepPhases ticks
  list = world_.awareness("c");
  EXPECT_NE(std::find(list.begin(), list.end(), "statue"), list.end());
  addObject(sphereAt("dull", {0.5, 1.6, 8}, 0.5, 0.0));   // interest 0: never added
  addObject(sphereAt("behind", {0, 1.6, -8}, 0.5, 0.9));  // outside the periphery
  run(3);
  list = world_.awareness("c");
  EXPECT_EQ(std::find(list.begin(), list.end(), "dull"), list.end());
  EXPECT_EQ(std::find(list.begin(), list.end(), "behind"), list.end());
  removeObject(world_, "statue");
  step();
  list = world_.awareness("c");
  EXPECT_EQ(std::find(list.begin(), list.end(), "statue"), list.end());
  ASSERT_FALSE(awareness_.empty());
  EXPECT_EQ(awareness_.back().object, "statue");
  EXPECT_FALSE(awareness_.back().aware);
}

// Bad input is refused with a message and changes nothing.
TEST_F(AttentionManagerTest, MalformedCallsAreRefusedAndChangeNothing) {
  auto bad = locationRequest("b", {0, std::nan(""), 1});
  const CommandResult r = submitImmediate(world_, "c", bad);
  ASSERT_EQ(r.status.code(), StatusCode::kInvalid);
  EXPECT_NE(r.status.message().find("'b'"), std::string::npos);
  EXPECT_EQ(submitMonitor(world_, "nobody", objectRequest("m", "left")).status.code(),
            StatusCode::kNotFound);
  auto zero_local = locationRequest("z", {0, 0, 0});
  zero_local.target = Target::local({0, 0, 0});
  EXPECT_EQ(submitImmediate(world_, "c", zero_local).status.code(), StatusCode::kInvalid);
  ObjectState nan_object = sphereAt("n", {0, 0, 0});
  nan_object.interest = 2.0;
  EXPECT_EQ(putObject(world_, nan_object).code(), StatusCode::kInvalid);
  EXPECT_EQ(world_.findObject("n"), nullptr);
  BodyPose bad_body;
  bad_body.heading_deg = std::numeric_limits<double>::infinity();
  EXPECT_EQ(setBody(world_, "c", bad_body).code(), StatusCode::kInvalid);
  EXPECT_EQ(world_.findBody("c")->heading_deg, 0.0);
  step();
  EXPECT_TRUE(eventsOf("b").empty());
  EXPECT_EQ(immediate(objectRequest("ok", "left")).kind, EventKind::kAccepted);
}

Profile alwaysDefaultDirection() {
  Profile p;
  p.p_look_around = 0.0;
  return p;
}

class DefaultDirectionTest : public testing::WorldFixture {
 protected:
  DefaultDirectionTest() : WorldFixture(alwaysDefaultDirection()) {}
};

// R6 Undirected attention: without requests, undirected attention; with p_look_around = 0 every
// look is a Local request in the default direction (forward, pitched by the preferred angle), no
// variation.
TEST_F(DefaultDirectionTest, UndirectedDefaultDirectionHasNoVariation) {
  addObject(sphereAt("statue", {0, 1.6, 8}, 0.5, 1.0));
  run(60 * 30);
  const Vec3 expected = glm::normalize(Vec3(0.0, std::sin(-10.0 * std::acos(-1.0) / 180.0),
                                            std::cos(-10.0 * std::acos(-1.0) / 180.0)));
  const Vec3 eye(0.0, 1.65, 0.0);
  std::uint64_t looks = 0;
  for (const auto& f : frames_) {
    ASSERT_EQ(f.source, Source::kUndirected);
    ASSERT_EQ(f.focus_kind, TargetKind::kLocal);
    ASSERT_NEAR(glm::length(glm::normalize(f.focus_point - eye) - expected), 0.0, 1e-12);
    looks = f.look_seq;
  }
  EXPECT_GT(looks, 10u);         // many looks, all alike
  EXPECT_TRUE(events_.empty());  // requests made inside the model need no events (R15)
}

}  // namespace
}  // namespace gazecast
