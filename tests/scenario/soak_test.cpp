// Soak (issue 10): an hour of simulated time in a STEPPED world of 100 walking characters
// among moving and still objects, with random commands every half second. Checked all along:
// every request's events in tick order and ending with exactly one terminal event (R15 Request
// events), nothing after it; and the heap flat once the world has warmed up.

#include "commands.hpp"
#include "common/geometry.hpp"
#include "common/rng.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <malloc.h>

#include <cstdio>
#include <set>

namespace gazecast {
namespace {

using namespace gazecast::testing;  // NOLINT: the test helpers

#ifdef GAZECAST_SANITIZED
constexpr double kSimulatedS = 300;  // the sanitizers run ~20 times slower: five minutes
#else
constexpr double kSimulatedS = 3600;
#endif

std::size_t heapInUse() {
  const struct mallinfo2 info = mallinfo2();
  return info.uordblks + info.hblkhd;
}

TEST(SoakTest, AnHourOfRandomCommandsKeepsEveryInvariantAndTheHeapFlat) {
  Rng rng(2026, "soak");
  World world(WorldDef{17, 60.0});
  std::vector<std::string> objects;
  for (int i = 0; i < 300; ++i) {
    ObjectState o = sphereAt(numbered("o", static_cast<std::size_t>(i)),
                             {rng.uniform(-60, 60), rng.uniform(0.3, 3), rng.uniform(-60, 60)}, 0.3,
                             rng.uniform());
    if (rng.bernoulli(0.2)) o.velocity_m_s = {rng.uniform(-1, 1), 0, rng.uniform(-1, 1)};
    if (rng.bernoulli(0.2)) o.tags = {{"ball", 1.0}};
    ASSERT_TRUE(putObject(world, o).ok());
    objects.push_back(o.id);
  }
  const auto walker = [&](std::size_t i) {
    CharacterDef def;
    def.id = numbered("c", i);
    def.body.position_m = {rng.uniform(-50, 50), 0, rng.uniform(-50, 50)};
    def.body.heading_deg = rng.uniform(-180, 180);
    def.body.velocity_m_s = geom::directionOf(def.body.heading_deg, 0) * rng.uniform(0, 1.4);
    def.controllers = defaultControllers();
    def.controllers->push_back({ControllerKind::kTag, "ball", {}});
    return def;
  };
  std::size_t next_character = 0;
  std::vector<std::string> characters;
  for (; next_character < 100; ++next_character) {
    ASSERT_TRUE(addCharacter(world, walker(next_character)).ok());
    characters.push_back(numbered("c", next_character));
  }

  // R15 bookkeeping: requests open now, by (character, id); monitors by their ids.
  std::set<std::pair<std::string, std::string>> open;
  std::set<std::string> monitor_ids;
  std::int64_t last_tick = 0, terminals = 0, events = 0;
  const auto check = [&](const StepResult& r) {
    for (const Event& e : r.events) {
      ++events;
      ASSERT_GE(e.tick, last_tick);
      last_tick = e.tick;
      if (e.duplicate || e.reason == Reason::kUnknownRequest) continue;
      const auto key = std::make_pair(e.character, e.request);
      const bool monitor =
          monitor_ids.contains(e.request) || e.request.find(":monitor:") != std::string::npos;
      if (terminalKind(e.kind, monitor)) {
        ++terminals;
        // A terminal event ends an open request, or is the whole life of a refused one.
        open.erase(key);
        if (monitor) monitor_ids.erase(e.request);  // the test's own books stay bounded too
      } else if (e.kind == EventKind::kAccepted) {
        ASSERT_TRUE(open.insert(key).second) << e.request << " accepted twice while open";
      } else {
        ASSERT_TRUE(open.contains(key))
            << e.request << ": " << toString(e.kind) << " after its end";
      }
    }
  };

  const auto ticks = static_cast<std::int64_t>(kSimulatedS * 60);
  std::size_t heap_warm = 0;
  std::uint64_t request = 0;
  for (std::int64_t tick = 0; tick < ticks; ++tick) {
    if (tick % 30 == 0) {  // a few commands every half second
      for (int n = 0; n < 3; ++n) {
        const std::string& c = characters[rng.index(characters.size())];
        const std::string& o = objects[rng.index(objects.size())];
        const double pick = rng.uniform();
        if (pick < 0.35) {
          (void)submitImmediate(world, c, objectRequest(numbered("i", request++), o));
        } else if (pick < 0.65) {
          Request m = objectRequest(numbered("m", request++), o);
          m.max_times = 1 + static_cast<int>(rng.index(3));
          monitor_ids.insert(m.id);
          (void)submitMonitor(world, c, m);
        } else if (pick < 0.8) {
          (void)purge(world, c, byTarget(Target::object(o)));
        } else if (pick < 0.9) {
          PosePatch turn;
          turn.character = c;
          turn.heading_deg = rng.uniform(-180, 180);
          turn.velocity_m_s = geom::directionOf(*turn.heading_deg, 0) * rng.uniform(0, 1.4);
          ASSERT_TRUE(world.apply(cmd::Snapshot::posing(turn)).status.ok());
        } else {
          // A character leaves and another arrives, so the population turns over.
          ASSERT_TRUE(world.apply(cmd::RemoveCharacter{c}).status.ok());
          std::erase(characters, c);
          ASSERT_TRUE(addCharacter(world, walker(next_character)).ok());
          characters.push_back(numbered("c", next_character++));
        }
      }
    }
    check(world.step());
    if (tick == ticks / 6) heap_warm = heapInUse();
  }
  check(world.end(Reason::kShutdown));
  EXPECT_TRUE(open.empty()) << open.size() << " requests never ended";
  EXPECT_GT(terminals, static_cast<std::int64_t>(kSimulatedS));  // it did real work
  const std::size_t heap_end = heapInUse();
  std::printf(
      "soak: %.0f s simulated, %lld events, %lld terminal; heap %zu bytes after warm-up, %zu at "
      "the end\n",
      kSimulatedS, static_cast<long long>(events), static_cast<long long>(terminals), heap_warm,
      heap_end);
  // Flat: after the first sixth, the heap may wander by what a few allocations hold, not grow
  // with time (events, awareness lists and monitors are all bounded by the world's size).
  EXPECT_LT(heap_end, heap_warm + heap_warm / 5 + (1u << 20))
      << "heap " << heap_warm << " bytes after warm-up, " << heap_end << " at the end; " << events
      << " events";
}

}  // namespace
}  // namespace gazecast
