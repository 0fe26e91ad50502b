// The fan-out's own CPU per Watch message, without gRPC: what a WatchStream does for each
// message of an area watcher (its WatchComposer: FrameSelector::choose,
// StreamEncoder::encode, watchMessage, FrameSelector::sent), over load_bench's grid world
// (1,000 standing characters among 200 objects) and 1,000 watchers, each of its 50
// nearest, as scripts/load_bench.sh's second configuration asks; and a tick of 100 compact
// watchers of the whole world, each composing its own messages or sharing one view's. load_bench's
// cpu_us_per_message is this plus gRPC, the kernel, the clients and the world's step; this part
// alone does not move with a shared machine's noise.
//
//   cmake --preset bench && cmake --build --preset bench --target fanout_bench
//   build-bench/bench/fanout_bench --benchmark_counters_tabular=true

#include "compact_frames.hpp"
#include "frame_selector.hpp"
#include "tick_wire.hpp"
#include "watch_composer.hpp"

#include "gazecast/world.hpp"

#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

namespace gazecast::service {
namespace {

constexpr int kCharacters = 1000;
constexpr int kWatchers = 1000;
constexpr int kTicks = 60;  // a second of ticks, encoded beforehand and replayed in turn

struct Fixture {
  compact::Keys keys;
  std::vector<TickPtr> ticks;
  std::vector<Vec3> centres;  // watcher w's area centre

  Fixture() {
    World world({7, 60.0});
    for (int i = 0; i < 200; ++i) {
      ObjectState o;
      o.id = "o" + std::to_string(i);
      o.position_m = {(i % 20) * 5.0, 1.0, (i / 20) * 5.0 + 3.0};
      o.interest = 0.5;
      (void)world.apply(cmd::Snapshot::upserting(o));
    }
    for (int i = 0; i < kCharacters; ++i) {
      CharacterDef def;
      def.id = "c" + std::to_string(i);
      def.body.position_m = {(i % 50) * 2.0, 0.0, (i / 50) * 2.0};
      (void)world.apply(cmd::AddCharacter{def, {}, {}});
    }
    for (int i = 0; i < 120; ++i) world.step();  // steady state: everyone has looked around
    const TickNeeds needs{&keys, false};
    for (int i = 0; i < kTicks; ++i) ticks.push_back(encodeTick(world.step(), {}, needs));
    for (int w = 0; w < kWatchers; ++w) {
      // Off the grid's nodes, as load_bench's --nearest centres are.
      const Vec3& p = ticks[0]->positions[static_cast<std::size_t>(w) * 7919 % kCharacters];
      centres.push_back({p.x + 0.37, 0.0, p.z + 0.61});
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

WatchSettings areaSettings(const Vec3& centre) {
  WatchSettings settings;
  settings.compact = true;
  AreaOfInterest area;
  area.point = centre;
  area.radius_m = 1e6;
  area.max_characters = 50;
  settings.area = area;
  return settings;
}

// The next pass through the second of ticks: the same frames, later ticks (untimed).
void nextPass(benchmark::State& state, std::vector<TickPtr>& ticks) {
  state.PauseTiming();
  for (TickPtr& t : ticks) {
    auto later = std::make_shared<TickData>(*t);
    later->tick += kTicks;
    t = later;
  }
  state.ResumeTiming();
}

// Each iteration is one message: watcher (i mod 1,000) at the round's tick; the rounds go
// through the second of ticks again and again, tick numbers rising.
void BM_AreaMessage(benchmark::State& state) {
  const Fixture& f = fixture();
  std::vector<std::unique_ptr<WatchComposer>> watchers;
  for (const Vec3& c : f.centres)
    watchers.push_back(std::make_unique<WatchComposer>(areaSettings(c), 60.0));
  std::vector<TickPtr> ticks = f.ticks;
  std::size_t w = 0, round = 0, bytes = 0;
  for (auto _ : state) {
    WatchComposer& watcher = *watchers[w];
    const TickData& tick = *ticks[round % ticks.size()];
    watcher.hear(tick);
    const grpc::ByteBuffer message = toByteBuffer(*watcher.compose(tick, ""));
    bytes += message.Length();
    if (++w == watchers.size()) {
      w = 0;
      if (++round % ticks.size() == 0) nextPass(state, ticks);
    }
  }
  state.counters["us_per_message"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["bytes_per_message"] =
      static_cast<double>(bytes) / static_cast<double>(state.iterations());
}

// 100 compact watchers of the whole world, one tick's messages per iteration: each its own
// composer (arg 0), or one view's composer and 100 copies of its buffer (arg 1).
void BM_WholeWorldTick(benchmark::State& state) {
  constexpr int kWholeWorldWatchers = 100;
  const bool shared = state.range(0) == 1;
  const Fixture& f = fixture();
  WatchSettings settings;
  settings.compact = true;
  std::vector<std::unique_ptr<WatchComposer>> composers;
  for (int i = 0; i < (shared ? 1 : kWholeWorldWatchers); ++i)
    composers.push_back(std::make_unique<WatchComposer>(settings, 60.0));
  std::vector<TickPtr> ticks = f.ticks;
  std::size_t round = 0;
  std::vector<grpc::ByteBuffer> written(kWholeWorldWatchers);
  for (auto _ : state) {
    const TickData& tick = *ticks[round % ticks.size()];
    for (int w = 0; w < kWholeWorldWatchers; ++w) {
      if (shared && w > 0) {
        written[static_cast<std::size_t>(w)] = written[0];  // the slices, shared
        continue;
      }
      WatchComposer& composer = *composers[static_cast<std::size_t>(w)];
      composer.hear(tick);
      written[static_cast<std::size_t>(w)] = toByteBuffer(*composer.compose(tick, ""));
    }
    if (++round % ticks.size() == 0) nextPass(state, ticks);
  }
  state.counters["us_per_tick"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_AreaMessage)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_WholeWorldTick)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

}  // namespace
}  // namespace gazecast::service

BENCHMARK_MAIN();
