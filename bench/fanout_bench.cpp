// The fan-out's own CPU per Watch message, without gRPC: what a WatchStream does for each
// message of an area watcher (FrameSelector::choose, StreamEncoder::encode, watchMessage,
// FrameSelector::sent), over load_bench's grid world (1,000 standing characters among 200
// objects) and 1,000 watchers, each of its 50 nearest, as scripts/load_bench.sh's second
// configuration asks. load_bench's cpu_us_per_message is this plus gRPC, the kernel, the
// clients and the world's step; this part alone does not move with a shared machine's noise.
//
//   cmake --preset bench && cmake --build --preset bench --target fanout_bench
//   build-bench/bench/fanout_bench --benchmark_counters_tabular=true

#include "compact_frames.hpp"
#include "tick_wire.hpp"
#include "watch_area.hpp"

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

// One area watcher's state, as a WatchStream holds it.
struct Watcher {
  FrameSelector selector{1, 60.0};
  compact::StreamEncoder encoder;
  pb::CompactFrames compact;
  FrameSelector::Choice choice;
  explicit Watcher(const Vec3& centre) {
    AreaOfInterest area;
    area.point = centre;
    area.radius_m = 1e6;
    area.max_characters = 50;
    selector.setArea(area);
  }
};

// Each iteration is one message: watcher (i mod 1,000) at the round's tick; the rounds go
// through the second of ticks again and again, tick numbers rising.
void BM_AreaMessage(benchmark::State& state) {
  const Fixture& f = fixture();
  std::vector<std::unique_ptr<Watcher>> watchers;
  for (const Vec3& c : f.centres) watchers.push_back(std::make_unique<Watcher>(c));
  std::vector<TickPtr> ticks = f.ticks;
  const WireBatch no_entries;
  std::size_t w = 0, round = 0, bytes = 0;
  const auto no_cost = [](std::uint32_t) -> std::size_t { return 0; };
  for (auto _ : state) {
    Watcher& watcher = *watchers[w];
    const TickData& tick = *ticks[round % ticks.size()];
    watcher.selector.choose(tick, nullptr, no_cost, 0, false, watcher.choice);
    compact::StreamEncoder::agesAt(tick.tick, &watcher.compact);
    watcher.encoder.encode(*tick.quantised, watcher.choice.send, watcher.choice.kept,
                           &watcher.compact);
    static const TickData::Frames kNoFrames{std::make_shared<const std::string>(), 0};
    const grpc::ByteBuffer message =
        watchMessage(tick, kNoFrames, no_entries, 0, false, &watcher.compact);
    watcher.selector.sent(tick, watcher.choice, message.Length());
    bytes += message.Length();
    if (++w == watchers.size()) {
      w = 0;
      if (++round % ticks.size() == 0) {
        // The next pass through the second: the same frames, later ticks.
        state.PauseTiming();
        for (TickPtr& t : ticks) {
          auto later = std::make_shared<TickData>(*t);
          later->tick += kTicks;
          t = later;
        }
        state.ResumeTiming();
      }
    }
  }
  state.counters["us_per_message"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["bytes_per_message"] =
      static_cast<double>(bytes) / static_cast<double>(state.iterations());
}

BENCHMARK(BM_AreaMessage)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

}  // namespace
}  // namespace gazecast::service

BENCHMARK_MAIN();
