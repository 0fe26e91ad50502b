// R15 as a property: whatever commands arrive, and wherever the world ends (World::end,
// as DeleteWorld and shutdown do), every request's events arrive in tick order and end
// with exactly one terminal event, nothing after it.

#include "command_stream.hpp"
#include "common/rng.hpp"

#include <gtest/gtest.h>

namespace gazecast {
namespace {

using namespace gazecast::testing;  // NOLINT: the test helpers

// The property test's choices: random, a stream of 20-80 commands.
struct RandomChoices {
  RandomChoices(std::uint64_t seed)
      : rng(seed, "terminal-events"), left(20 + static_cast<int>(rng.index(60))) {}
  double uniform() { return rng.uniform(); }
  double uniform(double lo, double hi) { return rng.uniform(lo, hi); }
  std::size_t index(std::size_t n) { return rng.index(n); }
  bool bernoulli(double p) { return rng.bernoulli(p); }
  bool more() { return left-- > 0; }
  Rng rng;
  int left;
};

TEST(TerminalEventsTest, EveryRequestEndsWithExactlyOneTerminalEventWhereverTheWorldEnds) {
  int requests = 0, duplicates = 0, cut_short = 0, actions = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE(seed);
    RandomChoices choices(seed);
    const TerminalEventsCheck check = checkTerminalEvents(playCommandStream(choices, seed));
    EXPECT_FALSE(check.violation) << *check.violation;
    requests += check.requests;
    duplicates += check.duplicate_events;
    cut_short += check.cut_short;
    actions += check.actions;
  }
  // The runs reach what they should: many requests, some duplicates, some cancelled, and
  // actions (R33 Action templates) started, advanced, stopped and ended with the world.
  EXPECT_GT(requests, 3000);
  EXPECT_GT(duplicates, 50);
  EXPECT_GT(cut_short, 100);
  EXPECT_GT(actions, 100);
}

// The case the property found first: a Purge's MONITOR_REMOVED made between ticks still
// arrives when the world ends before the next tick.
TEST(TerminalEventsTest, EventsOfCallsBeforeTheEndArriveWithIt) {
  World world;
  CharacterDef def;
  def.id = "c";
  ASSERT_TRUE(addCharacter(world, def).ok());
  ASSERT_TRUE(putObject(world, sphereAt("ball", {0, 1.5, 5})).ok());
  world.step();
  ASSERT_TRUE(submitMonitor(world, "c", objectRequest("m1", "ball")).status.ok());
  ASSERT_EQ(purge(world, "c", byRequest("m1")), 1);
  const StepResult end = world.end(Reason::kWorldDeleted);
  ASSERT_EQ(end.events.size(), 2u);
  EXPECT_EQ(end.events[0].kind, EventKind::kAccepted);
  EXPECT_EQ(end.events[1].kind, EventKind::kMonitorRemoved);
  EXPECT_EQ(end.events[1].reason, Reason::kPurged);
  EXPECT_EQ(end.tick, 1);  // the tick they were stamped with; nothing goes back
  ASSERT_TRUE(submitMonitor(world, "c", objectRequest("m2", "ball")).status.ok());
  const StepResult again = world.end(Reason::kShutdown);
  ASSERT_EQ(again.events.size(), 2u);
  EXPECT_EQ(again.events[1].kind, EventKind::kCancelled);
  EXPECT_EQ(again.events[1].reason, Reason::kShutdown);
}

}  // namespace
}  // namespace gazecast
