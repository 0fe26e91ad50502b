// Issue 14: a steady-state tick makes no heap allocation. This binary replaces the global
// operator new with one that counts (counting_new.hpp), and counts only inside World::step().
//
// The steady state: a crowd standing round a plaza of objects, some of which a client moves
// round circles every tick (the snapshots are applied between steps, outside the count). The
// characters keep looking: gazes and glances, monitors, undirected looks, captures of what
// moves, looks at each other, blinks. Ids are longer than a std::string holds
// without the heap, so every string the tick writes needs its buffer kept.

#include "counting_new.hpp"
#include "plaza_scene.hpp"
#include "task_pool.hpp"

#include "gazecast/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace gazecast {
namespace {

// What the counted ticks did, so the test shows they were not idle.
struct Activity {
  std::uint64_t allocations = 0;
  std::size_t events = 0, looks = 0, contacts = 0, awareness = 0;
};

Activity runSteady(Plaza& crowd, int warm_up_ticks, int counted_ticks) {
  World& world = crowd.world();
  for (int i = 0; i < warm_up_ticks; ++i) {
    crowd.moveCircling();
    world.step();
  }
  Activity activity;
  std::uint64_t last_seq = 0;
  for (int i = 0; i < counted_ticks; ++i) {
    crowd.moveCircling();
    const std::uint64_t before = counting_new::allocations.load();
    counting_new::on = true;
    const StepResult& r = world.step();
    counting_new::on = false;
    activity.allocations += counting_new::allocations.load() - before;
    activity.events += r.events.size();
    activity.contacts += r.contacts.size();
    activity.awareness += r.awareness.size();
    if (r.frames.front().look_seq != last_seq) ++activity.looks;
    last_seq = r.frames.front().look_seq;
  }
  return activity;
}

TEST(SteadyTickTest, AStandingCrowdAmongMovingObjectsStepsWithoutAllocating) {
  Plaza crowd;
  // Warm-up: 20 s, in which every object within reach is seen and the buffers grow to
  // what the scene needs; then 10 s counted.
  const Activity a = runSteady(crowd, 1200, 600);
  std::printf(
      "600 steady ticks: %llu allocations, %zu events, %zu contact changes, "
      "%zu awareness changes, %zu looks by the first character\n",
      static_cast<unsigned long long>(a.allocations), a.events, a.contacts, a.awareness, a.looks);
  EXPECT_GT(a.events, 600u);  // the crowd keeps looking: started, arrived, ended...
  EXPECT_GT(a.looks, 3u);
  EXPECT_EQ(a.awareness, 0u) << "not yet steady: objects still joining awareness lists";
  EXPECT_EQ(a.allocations, 0u);
}

TEST(SteadyTickTest, OnTwoThreadsTooTheTickAllocatesNothing) {
  Plaza crowd;
  crowd.world().setTaskRunner(std::make_shared<TaskPool>(2));
  const Activity a = runSteady(crowd, 1200, 600);
  std::printf("600 steady ticks on 2 threads: %llu allocations, %zu events\n",
              static_cast<unsigned long long>(a.allocations), a.events);
  EXPECT_GT(a.events, 600u);
  EXPECT_EQ(a.allocations, 0u);
}

}  // namespace
}  // namespace gazecast
