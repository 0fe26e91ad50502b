// R15 as a property: whatever commands arrive, and wherever the world ends (World::end,
// as DeleteWorld and shutdown do), every request's events arrive in tick order and end
// with exactly one terminal event, nothing after it.

#include "commands.hpp"
#include "rng.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>

namespace gazecast {
namespace {

using namespace gazecast::testing;  // NOLINT: the test helpers

struct RandomRun {
  std::vector<Event> events;
  std::set<std::string> monitors;  // request ids of monitors (ours and the controllers')
  int duplicates_refused = 0;      // submissions answered REJECTED DUPLICATE_ID
};

void keep(RandomRun& run, const StepResult& r) {
  run.events.insert(run.events.end(), r.events.begin(), r.events.end());
}

// Random commands among a few characters and objects, random steps in between, and the
// world ended at a random point.
RandomRun randomRun(std::uint64_t seed) {
  Rng rng(seed, "terminal-events");
  World world(WorldDef{seed, 60.0});
  RandomRun run;
  std::vector<std::string> objects, characters;
  for (int i = 0; i < 6; ++i) {
    ObjectState o = sphereAt(numbered("o", static_cast<std::size_t>(i)),
                             {rng.uniform(-6, 6), rng.uniform(0.5, 2.5), rng.uniform(1, 12)});
    if (rng.bernoulli(0.3)) o.velocity_m_s = {rng.uniform(-2, 2), 0, rng.uniform(-3, 0)};
    if (rng.bernoulli(0.4)) o.tags = {{"ball", 1.0}};
    EXPECT_TRUE(putObject(world, o).ok());
    objects.push_back(o.id);
  }
  for (int i = 0; i < 3; ++i) {
    CharacterDef def;
    def.id = numbered("c", static_cast<std::size_t>(i));
    def.body.position_m = {rng.uniform(-2, 2), 0, 0};
    def.controllers = defaultControllers();
    def.controllers->push_back({ControllerKind::kTag, "ball", {{"p_monitor_peripheral", 1}}});
    EXPECT_TRUE(addCharacter(world, def).ok());
    characters.push_back(def.id);
  }
  // Every id submitted, by kind: for duplicates (an id is reused by its own kind only) and
  // purges.
  std::vector<std::string> ids, immediate_ids, monitor_ids;
  const int commands = 20 + static_cast<int>(rng.index(60));
  for (int n = 0; n < commands; ++n) {
    const std::string& character = characters[rng.index(characters.size())];
    const std::string& object = objects[rng.index(objects.size())];
    const double pick = rng.uniform();
    if (pick < 0.5) {
      const bool monitor = pick >= 0.25;
      std::vector<std::string>& same_kind = monitor ? monitor_ids : immediate_ids;
      const std::string id = !same_kind.empty() && rng.bernoulli(0.15)
                                 ? same_kind[rng.index(same_kind.size())]  // may be live
                                 : numbered(monitor ? "m" : "i", ids.size());
      same_kind.push_back(id);
      Request r = rng.bernoulli(0.8) ? objectRequest(id, object)
                                     : locationRequest(id, {rng.uniform(-5, 5), 1.5, 8});
      r.requester = rng.bernoulli(0.5) ? "nav" : "look";
      if (monitor && rng.bernoulli(0.5)) r.max_times = 1 + static_cast<int>(rng.index(3));
      if (monitor) r.interval_s = rng.uniform(0, 2);
      const CommandResult c =
          monitor ? submitMonitor(world, character, r) : submitImmediate(world, character, r);
      if (c.status.ok()) {
        const auto& outcome = std::get<SubmitOutcome>(c.value);
        if (outcome.kind == EventKind::kRejected && outcome.reason == Reason::kDuplicateId) {
          ++run.duplicates_refused;
        } else if (monitor) {
          run.monitors.insert(id);
        }
      }
      ids.push_back(id);
    } else if (pick < 0.6 && !ids.empty()) {
      const double how = rng.uniform();
      PurgeFilter filter = how < 0.4   ? byRequest(ids[rng.index(ids.size())], "look")
                           : how < 0.7 ? byRequester(rng.bernoulli(0.5) ? "nav" : "look")
                                       : byTarget(Target::object(object));
      (void)purge(world, character, filter);
    } else if (pick < 0.65) {
      (void)removeObject(world, object);
    } else if (pick < 0.68 && characters.size() > 1) {
      EXPECT_TRUE(world.apply(cmd::RemoveCharacter{character}).status.ok());
      std::erase(characters, character);
    }
    if (rng.bernoulli(0.5)) {
      const int ticks = static_cast<int>(rng.index(40));
      for (int t = 0; t < ticks; ++t) keep(run, world.step());
    }
  }
  keep(run, world.end(rng.bernoulli(0.5) ? Reason::kWorldDeleted : Reason::kShutdown));
  return run;
}

bool isMonitor(const RandomRun& run, const Event& e) {
  return run.monitors.contains(e.request) || e.request.find(":monitor:") != std::string::npos;
}

TEST(TerminalEventsTest, EveryRequestEndsWithExactlyOneTerminalEventWhereverTheWorldEnds) {
  int requests = 0, duplicates = 0, cut_short = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE(seed);
    const RandomRun run = randomRun(seed);
    // (character, request id) -> its events, in the order they came.
    std::map<std::pair<std::string, std::string>, std::vector<const Event*>> by_request;
    std::int64_t last_tick = 0;
    int duplicate_events = 0;
    for (const Event& e : run.events) {
      ASSERT_GE(e.tick, last_tick) << "events out of tick order";
      last_tick = e.tick;
      if (e.reason == Reason::kUnknownRequest) continue;  // a Purge's answer, not a request
      ASSERT_EQ(e.duplicate, e.reason == Reason::kDuplicateId);
      if (e.duplicate) {  // the refused twin's own terminal event
        ++duplicate_events;
        continue;
      }
      by_request[{e.character, e.request}].push_back(&e);
    }
    EXPECT_EQ(duplicate_events, run.duplicates_refused);
    duplicates += duplicate_events;
    for (const auto& [key, events] : by_request) {
      const bool monitor = isMonitor(run, *events.front());
      // Ids are reused only after a request has ended: split into submissions at each
      // terminal event; each must end with one.
      bool open = false;
      for (const Event* e : events) {
        if (!open) ++requests;
        open = !terminalKind(e->kind, monitor);
        cut_short += e->kind == EventKind::kCancelled;
      }
      EXPECT_FALSE(open) << key.first << " " << key.second << ": no terminal event";
    }
  }
  // The runs reach what they should: many requests, some duplicates, some cancelled.
  EXPECT_GT(requests, 3000);
  EXPECT_GT(duplicates, 50);
  EXPECT_GT(cut_short, 100);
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
