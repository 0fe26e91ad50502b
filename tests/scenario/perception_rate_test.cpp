// R41 Perception rate: what perceiving at human rates changes, and what it must not.
// - Every shipped scene's JSON lines, hashed, as they were before R41: with the `paper`
//   preset (which perceives every tick) and with `perception_hz` at the tick rate, the
//   output is byte for byte what it was.
// - Peripheral capture at 20 Hz comes at most 50 ms plus one tick later than at the tick
//   rate, over many seeded runs.

#include "common/rng.hpp"
#include "output.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "shipped_scenes.hpp"

#include "gazecast/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace gazecast {
namespace {

std::string jsonLines(const Scene& scene, const RunOptions& options) {
  std::ostringstream out;
  JsonLinesWriter writer(out, scene.world.tick_hz);
  RunOptions quiet = options;
  quiet.warn = [](const std::string&) {};  // some shipped scripts are refused on purpose
  EXPECT_FALSE(runScene(scene, quiet, [&](const StepResult& s) { writer.write(s); }));
  return out.str();
}

std::vector<std::string> shippedSceneNames() {
  std::vector<std::string> names;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(GAZECAST_SOURCE_DIR) + "/scenes")) {
    if (entry.path().extension() == ".json") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Every profile of the scene, its characters' and its script's, perceiving at `hz`.
Scene withPerceptionHz(Scene scene, double hz) {
  for (CharacterDef& c : scene.characters) c.profile.perception_hz = hz;
  for (ScriptStep& step : scene.script) {
    if (auto* set = std::get_if<cmd::SetProfile>(&step.command); set && set->base) {
      set->base->perception_hz = hz;
    }
  }
  return scene;
}

struct GoldenHashes {
  std::uint64_t paper = 0;     // with --paper
  std::uint64_t lifelike = 0;  // the scene's own profiles before R41 (perception_hz = tick rate)
};

// Recorded from the build before R41 (commit d78e145), scene by scene, over each scene's
// whole duration; scenes added later, from the build that added them.
const std::map<std::string, GoldenHashes> kBeforeR41 = {
    {"catch-react.json", {0x83c1954bbc6590f4ULL, 0xa06c79afddf04f6aULL}},
    {"catch.json", {0x2cb8557a35c2593aULL, 0x971fb5c68f48789ULL}},
    {"columns-looks-ahead.json", {0x67f85dcb152d6659ULL, 0x3da2cae1b9a1f9dcULL}},
    {"columns.json", {0xa95009dd3f9283eaULL, 0xb8da9976d6ae67dfULL}},
    {"controllers.json", {0x4363c19f120d12aaULL, 0x8dc5fe212932b907ULL}},
    {"conversation.json", {0xad08b4b8241dfc32ULL, 0x76c4e5c0d915ef7bULL}},
    {"corridor.json", {0x85b69e57d86801aaULL, 0xa4f58ba17c786cd8ULL}},
    {"drink.json", {0x2d3c68a7553a106cULL, 0x532808b8a7054b5aULL}},
    {"immediate.json", {0xd7c6800c2b2e0fc6ULL, 0x68069588aab33e24ULL}},
    {"keep-head-still.json", {0x5d255e57b9af0eaaULL, 0xec496c8bb6b78abbULL}},
    {"local-and-location.json", {0xa87f047fe4d06d3bULL, 0xe7d9820531350b51ULL}},
    {"monitor.json", {0x61999829ff4eda1fULL, 0xa96cd86e32c3d002ULL}},
    {"priority.json", {0xc41a7e28a12dc7a1ULL, 0x7fc5bd765cb0a986ULL}},
    {"shelf.json", {0x8207a455785973e0ULL, 0xa2e7f01f015bbb16ULL}},
    {"shy.json", {0x9cba3d544d8bae74ULL, 0x3c254d0a0feff0e2ULL}},
    // Newer scenes: recorded when they were added (R36-R39's people in headsets).
    {"vr-meeting.json", {0xce8f5adfd6ab1201ULL, 0x678c306659132668ULL}},
};

TEST(PerceptionRateTest, ShippedScenesAreUnchangedWhenPerceivingEveryTick) {
  const std::vector<std::string> names = shippedSceneNames();
  ASSERT_GE(names.size(), 15u);
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const Scene scene = testing::loadShippedScene(name);
    RunOptions paper;
    paper.paper = true;
    const std::uint64_t paper_hash = fnv1a64(jsonLines(scene, paper));
    const std::uint64_t lifelike_hash =
        fnv1a64(jsonLines(withPerceptionHz(scene, scene.world.tick_hz), RunOptions()));
    const auto golden = kBeforeR41.find(name);
    if (golden == kBeforeR41.end()) {
      ADD_FAILURE() << "no golden hashes: {\"" << name << "\", {0x" << std::hex << paper_hash
                    << "ULL, 0x" << lifelike_hash << "ULL}},";
      continue;
    }
    EXPECT_EQ(paper_hash, golden->second.paper) << std::hex << "0x" << paper_hash;
    EXPECT_EQ(lifelike_hash, golden->second.lifelike) << std::hex << "0x" << lifelike_hash;
  }
}

// Ticks from an object's first tick in the world to the tick the character became aware of
// it (R19 Awareness list), or -1 if not within 2 s. The object moves across the character's
// periphery, far from any collision, so that only the sweep lane can capture it (R16-R18).
std::int64_t captureTicks(double perception_hz, int trial) {
  World world(WorldDef{static_cast<std::uint64_t>(1000 + trial), 60.0});
  CharacterDef def;
  def.id = "watcher-" + std::to_string(trial);  // a phase of its own (R41 Perception rate)
  def.profile.perception_hz = perception_hz;
  def.profile.p_look_around = 0.0;  // looks ahead (R6), so the ball stays in the periphery
  if (!world.apply(cmd::AddCharacter{def, {}, {}}).status.ok()) return -2;
  // Deterministic spread of positions and start ticks across trials.
  const double u = std::fmod(trial * 0.6180339887498949, 1.0);
  const double v = std::fmod(trial * 0.7548776662466927, 1.0);
  const std::int64_t start = trial % 60;
  for (std::int64_t i = 0; i < start; ++i) world.step();
  const double bearing = (u - 0.5) * 1.2;  // within about 34 deg of straight ahead
  const double range_m = 6.0 + 18.0 * v;
  ObjectState ball;
  ball.id = "ball";
  ball.position_m = {range_m * std::sin(bearing), 1.2, range_m * std::cos(bearing)};
  ball.velocity_m_s = {std::cos(bearing), 0.0, -std::sin(bearing)};  // across the line of sight
  ball.shape = Sphere{0.2};
  ball.interest = 0.8;
  if (!world.apply(cmd::Snapshot::upserting(ball)).status.ok()) return -2;
  for (std::int64_t n = 0; n < 120; ++n) {
    const StepResult& r = world.step();
    for (const AwarenessChange& a : r.awareness) {
      if (a.object == "ball" && a.aware) return n;
    }
  }
  return -1;
}

// R41 Perception rate: perceiving at 20 Hz in 60 Hz ticks (one tick in three) adds at most 50 ms
// plus one tick to peripheral capture. Each trial pairs the same world at both rates: no pair is
// further apart than that, and the mean extra, plus four standard errors, is within it.
// (A perception sweeps the phases of the ticks since the last, so it is at most k - 1 = 2
// ticks later, and earlier when one of those phases was the object's before it came.)
TEST(PerceptionRateTest, CaptureAt20HzComesAtMost50MsPlusOneTickLater) {
  constexpr int kTrials = 400;
  constexpr double kTickS = 1.0 / 60.0;
  double sum = 0.0, sum2 = 0.0, sum_every = 0.0, sum_20 = 0.0;
  int worst = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const std::int64_t every_tick = captureTicks(0.0, trial);
    const std::int64_t at_20 = captureTicks(20.0, trial);
    ASSERT_GE(every_tick, 0) << "trial " << trial;
    ASSERT_GE(at_20, 0) << "trial " << trial;
    const double extra = static_cast<double>(at_20 - every_tick);
    sum += extra;
    sum2 += extra * extra;
    sum_every += static_cast<double>(every_tick);
    sum_20 += static_cast<double>(at_20);
    worst = std::max(worst, static_cast<int>(at_20 - every_tick));
  }
  const double mean = sum / kTrials;
  const double sd = std::sqrt(std::max(0.0, sum2 / kTrials - mean * mean));
  const double standard_error = sd / std::sqrt(static_cast<double>(kTrials));
  std::printf("capture: %.2f ticks every tick, %.2f at 20 Hz; extra %.2f +- %.2f ticks, worst %d\n",
              sum_every / kTrials, sum_20 / kTrials, mean, standard_error, worst);
  EXPECT_LE((mean + 4.0 * standard_error) * kTickS, 0.050 + kTickS);
  EXPECT_LE(worst * kTickS, 0.050 + kTickS + 1e-9);
}

}  // namespace
}  // namespace gazecast
