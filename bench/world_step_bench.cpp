// World::step() cost per character-tick, for crowds among many objects. Reports
// `s_per_char_tick` (seconds per character per tick; read as microseconds with
// --benchmark_counters_tabular=true) and char_ticks_per_s.
//
//   cmake -S . -B build-bench -DGAZECAST_BUILD_BENCH=ON -DCMAKE_BUILD_TYPE=Release
//   cmake --build build-bench -j2 --target gazecast_bench
//   build-bench/bench/gazecast_bench --benchmark_format=json

#include "gazecast/world.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

namespace gazecast {
namespace {

// A deterministic street-like world: objects scattered over a square, a tenth of them box
// occluders, a fifth moving; characters walking in random directions among them.
World makeWorld(int characters, int objects, std::uint64_t seed = 11) {
  World world({seed, 60.0});
  std::uint64_t state = seed;
  const auto next = [&state] {  // LCG in [0, 1): the bench needs no statistical quality
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  const double side = 100.0;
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
    if (i % 5 == 0) o.velocity_m_s = {next() * 2 - 1, 0, next() * 2 - 1};
    o.interest = next();
    (void)world.upsertObject(o);
  }
  for (int i = 0; i < characters; ++i) {
    CharacterDef def;
    def.id = "char-" + std::to_string(i);
    def.body.position_m = {next() * side, 0.0, next() * side};
    def.body.heading_deg = next() * 360.0 - 180.0;
    const double h = def.body.heading_deg * 3.14159265358979 / 180.0;
    def.body.velocity_m_s = {1.2 * std::sin(h), 0.0, 1.2 * std::cos(h)};
    (void)world.addCharacter(def);
  }
  return world;
}

void BM_WorldStep(benchmark::State& state) {
  const int characters = static_cast<int>(state.range(0));
  const int objects = static_cast<int>(state.range(1));
  World world = makeWorld(characters, objects);
  for (int i = 0; i < 120; ++i) world.step();  // steady state: awareness lists filled
  for (auto _ : state) {
    const StepResult& r = world.step();
    benchmark::DoNotOptimize(r.frames.data());
  }
  state.counters["s_per_char_tick"] = benchmark::Counter(
      static_cast<double>(characters),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["char_ticks_per_s"] = benchmark::Counter(
      static_cast<double>(characters), benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(BM_WorldStep)
    ->ArgNames({"characters", "objects"})
    ->Args({1, 1000})
    ->Args({100, 1000})
    ->Args({1000, 1000})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gazecast

BENCHMARK_MAIN();
