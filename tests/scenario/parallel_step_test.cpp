// A world stepped on 1, 2 and 4 threads (World::setTaskRunner) computes the same ticks bit
// for bit: the same events and awareness changes in the same order every tick, the same
// frames and state hash every tenth tick and at the end.

#include "commands.hpp"
#include "world_fixture.hpp"

#include "output.hpp"
#include "task_pool.hpp"

#include "gazecast/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace gazecast {
namespace {

using namespace gazecast::testing;

#if defined(GAZECAST_SANITIZED) || !defined(NDEBUG)
constexpr int kTicks = 120;  // sanitizers and -O0 cost tenfold; the optimised builds run 600
#else
constexpr int kTicks = 600;
#endif
constexpr int kCharacters = 1000;

// 1,000 characters walking among 1,000 objects on 120 m (one in five moving, a tenth
// occluding, some tagged), perceiving each other (R27 Characters perceive characters), with
// requests and monitors coming in along the way, so every kind of event crosses the ranges'
// borders.
World crowd() {
  World world({23, 60.0});
  std::uint64_t state = 23;
  const auto next = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  for (int i = 0; i < 1000; ++i) {
    ObjectState o = sphereAt(numbered("o", i), {next() * 120, 1.0, next() * 120});
    if (i % 10 == 0) {
      o.shape = Box{{0.3, 1.5, 0.3}};
      o.occluder = true;
    }
    if (i % 5 == 0) o.velocity_m_s = {next() * 2 - 1, 0, next() * 2 - 1};
    if (i % 7 == 0) o.tags = {{"ball", 1.0}};
    o.interest = next();
    EXPECT_TRUE(putObject(world, o).ok());
  }
  for (int i = 0; i < kCharacters; ++i) {
    CharacterDef def;
    def.id = numbered("c", i);
    def.body.position_m = {next() * 120, 0.0, next() * 120};
    def.body.heading_deg = next() * 360.0 - 180.0;
    const double h = def.body.heading_deg * 3.14159265358979 / 180.0;
    def.body.velocity_m_s = {1.2 * std::sin(h), 0.0, 1.2 * std::cos(h)};
    def.profile.perceive_characters = i % 3 == 0 ? 1.0 : 0.0;
    EXPECT_TRUE(addCharacter(world, def).ok());
  }
  return world;
}

// What a tick gave, as text: every event, awareness change and contact change, and every
// frame on every tenth tick (the state hash covers what the frames are made of).
std::string tickText(const StepResult& r) {
  std::string text = std::to_string(r.tick);
  for (const Event& e : r.events) text += eventToJson(e, 60.0).dump();
  for (const AwarenessChange& a : r.awareness) text += awarenessToJson(a, 60.0).dump();
  for (const ContactChange& c : r.contacts) text += contactToJson(c, 60.0).dump();
  if (r.tick % 10 == 0)
    for (const Frame& f : r.frames) text += frameToJson(f, 60.0).dump();
  return text;
}

struct Ticks {
  std::vector<std::uint64_t> hashes;  // after every tenth tick and the last
  std::vector<std::uint64_t> ticks;   // checksum64 of every tick's text
  std::size_t events = 0;
};

Ticks run(int threads) {
  World world = crowd();
  if (threads > 1) world.setTaskRunner(std::make_shared<TaskPool>(threads));
  Ticks r;
  for (int tick = 0; tick < kTicks; ++tick) {
    if (tick % 50 == 25) {  // requests and monitors on a spread of characters
      for (int i = tick % 7; i < kCharacters; i += 37) {
        const std::string id = numbered("r", static_cast<std::size_t>(tick * kCharacters + i));
        const std::string object = numbered("o", static_cast<std::size_t>((i * 13 + tick) % 1000));
        const std::string character = numbered("c", static_cast<std::size_t>(i));
        if (i % 2 == 0) {
          (void)submitImmediate(world, character, objectRequest(id, object));
        } else {
          Request monitor = objectRequest(id, object);
          monitor.interval_s = 0.5;
          (void)submitMonitor(world, character, monitor);
        }
      }
    }
    const StepResult& result = world.step();
    r.events += result.events.size();
    r.ticks.push_back(checksum64(tickText(result)));
    if (tick % 10 == 0 || tick == kTicks - 1) r.hashes.push_back(world.stateHash());
  }
  return r;
}

TEST(ParallelStepTest, OneTwoAndFourThreadsComputeTheSameTicks) {
  const Ticks one = run(1);
  EXPECT_GT(one.events, 1000u);  // the ranges' buffers carry real traffic
  // Golden: the first 120 ticks (every build runs them) and their state hashes, folded, as
  // stepping the characters one after another in their order gave them. However the core
  // orders or splits its work, a tick's output stays this. Update only for intended changes.
  std::uint64_t folded = 0xCBF29CE484222325ULL;
  for (std::size_t t = 0; t < 120; ++t) folded = (folded ^ one.ticks[t]) * 0x100000001B3ULL;
  for (std::size_t h = 0; h < 12; ++h) folded = (folded ^ one.hashes[h]) * 0x100000001B3ULL;
  EXPECT_EQ(folded, 0x422a6eb94417d26eULL) << std::hex << "0x" << folded;
  for (const int threads : {2, 4}) {
    const Ticks many = run(threads);
    for (std::size_t t = 0; t < one.ticks.size(); ++t)
      ASSERT_EQ(many.ticks[t], one.ticks[t]) << threads << " threads, tick " << t;
    EXPECT_EQ(many.hashes, one.hashes) << threads << " threads";
  }
}

// The pool runs every task once, from several callers at once (worlds stepping side by
// side share one pool).
TEST(ParallelStepTest, TaskPoolRunsEveryTaskOnceForConcurrentCallers) {
  TaskPool pool(3);
  EXPECT_EQ(pool.threads(), 3);
  constexpr std::size_t kTasks = 97;
  std::vector<std::vector<int>> counts(4, std::vector<int>(kTasks, 0));
  std::vector<std::thread> callers;
  for (std::size_t c = 0; c < counts.size(); ++c) {
    callers.emplace_back([&, c] {
      for (int round = 0; round < 200; ++round) {
        const auto count = [&](std::size_t task) { ++counts[c][task]; };
        pool.run(kTasks, TaskFn(count));
      }
    });
  }
  for (auto& caller : callers) caller.join();
  for (const auto& per_caller : counts)
    for (const int n : per_caller) ASSERT_EQ(n, 200);
}

}  // namespace
}  // namespace gazecast
