// World::step() cost per character-tick, for crowds among many objects. Reports
// `s_per_char_tick` (seconds per character per tick; read as microseconds with
// --benchmark_counters_tabular=true) and char_ticks_per_s.
//
//   cmake -S . -B build-bench -DGAZECAST_BUILD_BENCH=ON -DCMAKE_BUILD_TYPE=Release
//   cmake --build build-bench -j2 --target gazecast_bench
//   build-bench/bench/gazecast_bench --benchmark_format=json

#include "counting_new.hpp"
#include "plaza_scene.hpp"
#include "task_pool.hpp"

#include "gazecast/world.hpp"

#include <benchmark/benchmark.h>

#include <malloc.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

namespace gazecast {
namespace {

// Heap in use: small chunks plus the large ones malloc maps directly.
// Steps `world` once per benchmark iteration and reports the time per character-tick.
void stepAndReport(benchmark::State& state, World& world, int characters) {
  counting_new::on = true;
  const std::uint64_t allocations_before = counting_new::allocations.load();
  for (auto _ : state) {
    const StepResult& r = world.step();
    benchmark::DoNotOptimize(r.frames.data());
  }
  state.counters["allocs_per_tick"] =
      static_cast<double>(counting_new::allocations.load() - allocations_before) /
      static_cast<double>(state.iterations());
  state.counters["s_per_char_tick"] = benchmark::Counter(
      static_cast<double>(characters),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["char_ticks_per_s"] = benchmark::Counter(
      static_cast<double>(characters), benchmark::Counter::kIsIterationInvariantRate);
}

std::size_t heapInUse() {
  const struct mallinfo2 info = mallinfo2();
  return info.uordblks + info.hblkhd;
}

struct Layout {
  double side_m = 100.0;  // objects and characters spread over a square this wide
  int moving_every = 5;   // every n-th object moves (0: none)
  SpatialIndexKind index = SpatialIndexKind::kGrid;
};

// A deterministic street-like world: objects scattered over a square, a tenth of them box
// occluders, some moving; characters walking in random directions among them.
World makeWorld(int characters, int objects, const Layout& layout = {}, std::uint64_t seed = 11,
                std::size_t* heap_after_objects = nullptr) {
  World world({seed, 60.0, layout.index});
  std::uint64_t state = seed;
  const auto next = [&state] {  // LCG in [0, 1): the bench needs no statistical quality
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  const double side = layout.side_m;
  for (int i = 0; i < objects; ++i) {
    ObjectState o;
    o.id = "obj-" + std::to_string(i);
    o.position_m = {next() * side, 1.0, next() * side};
    if (i % 10 == 0) {
      o.shape = Box{{0.3, 1.5, 0.3}};
      o.occluder = true;
    } else {
      o.shape = Sphere{0.2};
    }
    if (layout.moving_every > 0 && i % layout.moving_every == 0) {
      o.velocity_m_s = {next() * 2 - 1, 0, next() * 2 - 1};
    }
    o.interest = next();
    (void)world.apply(gazecast::cmd::Snapshot::upserting(o));
  }
  if (heap_after_objects != nullptr) {
    world.step();  // builds the spatial indices, which belong to the objects' cost
    *heap_after_objects = heapInUse();
  }
  for (int i = 0; i < characters; ++i) {
    CharacterDef def;
    def.id = "char-" + std::to_string(i);
    def.body.position_m = {next() * side, 0.0, next() * side};
    def.body.heading_deg = next() * 360.0 - 180.0;
    const double h = def.body.heading_deg * 3.14159265358979 / 180.0;
    def.body.velocity_m_s = {1.2 * std::sin(h), 0.0, 1.2 * std::cos(h)};
    (void)world.apply(gazecast::cmd::AddCharacter{def, {}, {}});
  }
  return world;
}

void BM_WorldStep(benchmark::State& state) {
  const int characters = static_cast<int>(state.range(0));
  const int objects = static_cast<int>(state.range(1));
  World world = makeWorld(characters, objects);
  for (int i = 0; i < 120; ++i) world.step();  // steady state: awareness lists filled
  stepAndReport(state, world, characters);
}

BENCHMARK(BM_WorldStep)
    ->ArgNames({"characters", "objects"})
    ->Args({1, 1000})
    ->Args({100, 1000})
    ->Args({1000, 1000})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gazecast

namespace gazecast {
namespace {

// Issue 14's worlds: crowds among 10,000 objects on a 500 m square (0.04 objects per square
// metre, about 110 within the 30 m perception range), all still or one in five moving, and
// the dense world (1,000 among 1,000 on 100 m, one in five moving); each with the grid index
// and with the brute-force reference, so their ratio comes from one run. Steady state after
// two full periphery sweeps. Also the heap held per object and per character then.
// scripts/bench_summary.py prints them as the table.
void BM_Crowd(benchmark::State& state) {
  const int characters = static_cast<int>(state.range(0));
  const int objects = static_cast<int>(state.range(1));
  Layout layout;
  layout.side_m = static_cast<double>(state.range(2));
  layout.moving_every = state.range(3) != 0 ? 5 : 0;
  layout.index = state.range(4) != 0 ? SpatialIndexKind::kBruteForce : SpatialIndexKind::kGrid;
  const std::size_t heap_before = heapInUse();
  std::size_t heap_objects = 0;
  World world = makeWorld(characters, objects, layout, 11, &heap_objects);
  for (int i = 0; i < 32; ++i) world.step();
  const std::size_t heap_steady = heapInUse();
  stepAndReport(state, world, characters);
  state.counters["bytes_per_object"] =
      static_cast<double>(heap_objects - heap_before) / static_cast<double>(objects);
  state.counters["bytes_per_character"] =
      static_cast<double>(heap_steady - heap_objects) / static_cast<double>(characters);
}

void crowdArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"characters", "objects", "side_m", "moving", "brute_force"});
  for (const int moving : {0, 1}) {
    b->Args({1000, 10000, 500, moving, 0});
    b->Args({1000, 10000, 500, moving, 1});
    b->Args({10000, 10000, 500, moving, 0});
  }
  b->Args({1000, 1000, 100, 1, 0});
  b->Args({1000, 1000, 100, 1, 1});
}

// The brute force among 10,000 characters takes about four minutes a run (its 32 warm-up
// ticks above all), so it runs once, whatever --benchmark_repetitions says.
void slowCrowdArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"characters", "objects", "side_m", "moving", "brute_force"});
  for (const int moving : {0, 1}) b->Args({10000, 10000, 500, moving, 1});
}

BENCHMARK(BM_Crowd)->Apply(crowdArgs)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Crowd)
    ->Apply(slowCrowdArgs)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->Repetitions(1);

// Issue 14's steady state (tests/support/plaza_scene.hpp): a crowd standing round a plaza
// of objects, some moved round circles by the client every tick, after a 20 s warm-up. The
// allocations counted are the step's alone (SteadyTickTest holds them at zero).
void BM_Plaza(benchmark::State& state) {
  const std::size_t heap_before = heapInUse();
  Plaza plaza;
  World& world = plaza.world();
  for (int i = 0; i < 1200; ++i) {
    plaza.moveCircling();
    world.step();
  }
  // The whole world's heap (its 120 objects too) per character, after the warm-up.
  state.counters["bytes_per_character"] =
      static_cast<double>(heapInUse() - heap_before) / Plaza::kCharacters;
  counting_new::on = true;
  std::uint64_t step_allocations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    plaza.moveCircling();
    const std::uint64_t before = counting_new::allocations.load();
    state.ResumeTiming();
    benchmark::DoNotOptimize(world.step().frames.data());
    step_allocations += counting_new::allocations.load() - before;
  }
  state.counters["allocs_per_tick"] =
      static_cast<double>(step_allocations) / static_cast<double>(state.iterations());
  state.counters["s_per_char_tick"] =
      benchmark::Counter(Plaza::kCharacters, benchmark::Counter::kIsIterationInvariantRate |
                                                 benchmark::Counter::kInvert);
}

BENCHMARK(BM_Plaza)->Unit(benchmark::kMicrosecond)->Iterations(600);

// One world stepped on 1 and 2 threads (World::setTaskRunner, the simulator's and the
// server's --threads), by the wall clock: the speed-up of deterministic parallel stepping,
// for the dense world and the street.
void BM_Threads(benchmark::State& state) {
  const int characters = static_cast<int>(state.range(0));
  Layout layout;
  layout.side_m = static_cast<double>(state.range(2));
  World world = makeWorld(characters, static_cast<int>(state.range(1)), layout);
  if (state.range(3) > 1)
    world.setTaskRunner(std::make_shared<TaskPool>(static_cast<int>(state.range(3))));
  for (int i = 0; i < 32; ++i) world.step();
  stepAndReport(state, world, characters);
}

BENCHMARK(BM_Threads)
    ->ArgNames({"characters", "objects", "side_m", "threads"})
    ->Args({1000, 1000, 100, 1})
    ->Args({1000, 1000, 100, 2})
    ->Args({10000, 10000, 500, 1})
    ->Args({10000, 10000, 500, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10);

// The physical bound beside the worlds above: how fast this machine streams memory that is
// not in any cache (a 512 MiB buffer read and summed, 8 bytes at a time). A character-tick
// that touches B bytes of memory outside the caches costs at least B / this rate.
void BM_MemoryRead(benchmark::State& state) {
  std::vector<std::uint64_t> buffer(std::size_t{64} << 20, 1);  // 512 MiB
  std::uint64_t sum = 0;
  for (auto _ : state) {
    for (const std::uint64_t v : buffer) sum += v;
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(buffer.size() * sizeof(std::uint64_t)));
}

BENCHMARK(BM_MemoryRead)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
}  // namespace gazecast

BENCHMARK_MAIN();
