// R35 Frame player: what gazecast::client::FramePlayer costs a render loop. 1,000 characters whose
// frames arrive at 30 Hz with 0-40 ms of jitter, every one sampled at each 120 Hz display frame;
// the time is per character-sample, the pushes included (one push per character per tick).
//   frame_player_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
#include <gazecast/client/frame_player.hpp>

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace {

namespace pb = gazecast::v1;
using gazecast::client::FramePlayer;

constexpr int kCharacters = 1000;
constexpr double kTickHz = 30.0, kDisplayHz = 120.0;

// A frame as the server sends it: angles, lids, the gaze, a focus on an object, a few
// who-looks-at-whom strings.
pb::CharacterFrame frameOf(const std::string& id, double t) {
  pb::CharacterFrame f;
  f.set_character_id(id);
  f.set_look_seq(static_cast<std::uint64_t>(t));
  f.mutable_focus()->set_kind(pb::FOCUS_KIND_OBJECT);
  f.mutable_focus()->set_object_id("column-" + std::to_string(static_cast<int>(t) % 16));
  f.set_source(pb::SOURCE_UNDIRECTED);
  f.set_phase(pb::PHASE_FIXATING);
  f.mutable_left_eye()->set_yaw_deg(10.0 * std::sin(t));
  f.mutable_left_eye()->set_pitch_deg(5.0 * std::cos(t));
  f.mutable_right_eye()->set_yaw_deg(11.0 * std::sin(t));
  f.mutable_right_eye()->set_pitch_deg(5.0 * std::cos(t));
  f.mutable_head()->set_yaw_deg(20.0 * std::sin(0.5 * t));
  f.mutable_head()->set_pitch_deg(-3.0);
  f.set_shoulder_yaw_deg(6.0 * std::sin(0.5 * t));
  f.mutable_gaze_dir()->set_z(1.0);
  f.mutable_fixation_m()->set_z(3.0);
  f.set_has_lids(true);
  f.set_left_lid_closure(0.1);
  f.set_right_lid_closure(0.1);
  f.set_looking_at("bob");
  return f;
}

struct Scenario {
  std::vector<std::string> ids;
  std::vector<std::vector<pb::CharacterFrame>> ticks;  // ticks x characters
  std::vector<double> arrivals;
  explicit Scenario(int seconds) {
    std::mt19937 rng(35);
    std::uniform_real_distribution<double> jitter(0.0, 0.04);
    for (int c = 0; c < kCharacters; ++c) ids.push_back("character-" + std::to_string(c));
    double last = 0.0;
    for (int k = 0; k < seconds * kTickHz; ++k) {
      const double t = k / kTickHz;
      auto& frames = ticks.emplace_back();
      for (const auto& id : ids)
        frames.push_back(frameOf(id, t + static_cast<double>(frames.size())));
      last = std::max(last, t + 0.05 + jitter(rng));
      arrivals.push_back(last);
    }
  }
};

// state.range(0): 0 samples with sample() (a new frame each), 1 with sampleInto() (into the
// caller's frames, reused), 2 with sampleView() (the player's own frame, no copy). The time is the
// samples' alone (manual time); the pushes, one per character per tick, are timed apart as push_ns.
void BM_SampleAt120Hz(benchmark::State& state) {
  static const Scenario scenario(10);
  const auto mode = state.range(0);
  using Clock = std::chrono::steady_clock;
  std::int64_t samples = 0, pushes = 0;
  Clock::duration push_time{};
  double total_sample_ns = 0.0;
  std::vector<pb::CharacterFrame> shown(kCharacters);
  for (auto _ : state) {
    FramePlayer player;
    std::size_t next = 0;
    Clock::duration sample_time{};
    const double end = scenario.arrivals.back();
    for (double now = scenario.arrivals.front(); now < end; now += 1.0 / kDisplayHz) {
      const auto push_start = Clock::now();
      for (; next < scenario.ticks.size() && scenario.arrivals[next] <= now; ++next) {
        for (const auto& f : scenario.ticks[next]) {
          player.push(f, static_cast<double>(next) / kTickHz, scenario.arrivals[next]);
          ++pushes;
        }
      }
      const auto sample_start = Clock::now();
      push_time += sample_start - push_start;
      for (int c = 0; c < kCharacters; ++c) {
        if (mode == 1) {
          benchmark::DoNotOptimize(player.sampleInto(scenario.ids[c], now, shown[c]));
        } else if (mode == 2) {
          benchmark::DoNotOptimize(player.sampleView(scenario.ids[c], now));
        } else {
          auto f = player.sample(scenario.ids[c], now);
          benchmark::DoNotOptimize(f);
        }
      }
      sample_time += Clock::now() - sample_start;
      samples += kCharacters;
    }
    state.SetIterationTime(std::chrono::duration<double>(sample_time).count());
    total_sample_ns += std::chrono::duration<double, std::nano>(sample_time).count();
  }
  state.counters["sample_ns"] = total_sample_ns / static_cast<double>(samples);
  state.counters["push_ns"] =
      std::chrono::duration<double, std::nano>(push_time).count() / static_cast<double>(pushes);
}
BENCHMARK(BM_SampleAt120Hz)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
