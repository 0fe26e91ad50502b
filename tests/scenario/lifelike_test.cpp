// Lifelike eyes (docs/model.md): R20 blinks and lids, R24 no looking back at what was
// passed; and the `paper` preset, which switches them off. Statistical checks use fixed
// seeds; their tolerances are stated next to each.

#include "common/geometry.hpp"
#include "measures.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "shipped_scenes.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <vector>

namespace gazecast {
namespace {

using namespace gazecast::testing;  // NOLINT: the test helpers

constexpr double kHz = 60.0;  // fidelity::idleRun's rate

using fidelity::Blink;
using fidelity::idleRun;
std::vector<Blink> blinksOf(const std::vector<Frame>& frames, const Profile& p) {
  return fidelity::blinksOf(frames, p, 1.0 / kHz);
}

// R20 Blinks and lids: 12-22 blinks a minute at the default rate of 17, each 0.15-0.4 s, no gap
// over 10 s, for a character at rest (gazing ahead: Bentivoglio's rest rate; large gaze shifts add
// their own blinks, tested below).
// A minute holds about 17 intervals of coefficient of variation 0.6: the count's standard
// deviation is about 2.5, so [12, 22] is two of them either side; every one of 20 seeds must
// fall inside, and their mean within 1.5 of 17 (three standard errors of 0.55).
TEST(BlinkTest, SpontaneousBlinksComeAtAHumanRateAndLength) {
  const Profile p;
  double total = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    const std::vector<Frame> frames = idleRun(seed, 60.0, "default", 0.0);
    ASSERT_TRUE(frames.front().has_lids);
    const std::vector<Blink> blinks = blinksOf(frames, p);
    EXPECT_GE(blinks.size(), 12u);
    EXPECT_LE(blinks.size(), 22u);
    total += static_cast<double>(blinks.size());
    double last_s = 0.0;
    for (const Blink& b : blinks) {
      EXPECT_GE(b.duration_s, 0.15) << "at " << b.start_s;
      EXPECT_LE(b.duration_s, 0.4) << "at " << b.start_s;
      EXPECT_LE(b.start_s - last_s, 10.0) << "gap before " << b.start_s;
      last_s = b.start_s;
    }
    EXPECT_LE(frames.back().t - last_s, 10.0);
  }
  EXPECT_NEAR(total / 20.0, 17.0, 1.5);
}

// R20 Blinks and lids: a gaze shift over 30 deg brings a blink starting within 50 ms with
// probability 0.9; at least half must (with a hundred such shifts, 0.9 is many standard errors from
// 0.5). A blink is seen from the first frame after it starts, so one frame more is allowed.
TEST(BlinkTest, LargeGazeShiftsBringABlink) {
  const Profile p;
  int large = 0, with_blink = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const auto evoked = fidelity::evokedBlinks(idleRun(seed, 60.0, "default", 0.9), p, 1.0 / kHz);
    large += evoked.large_shifts;  // many large shifts
    with_blink += evoked.with_blink;
  }
  EXPECT_GE(large, 100);
  EXPECT_GE(2 * with_blink, large) << with_blink << " of " << large;
}

// The paper's eyes have no lids: no closure, no lid channel.
TEST(BlinkTest, ThePaperPresetHasNoLids) {
  for (const Frame& f : idleRun(3, 20.0, "paper")) {
    EXPECT_FALSE(f.has_lids);
    EXPECT_EQ(f.left_lid_closure, 0.0);
    EXPECT_EQ(f.right_lid_closure, 0.0);
  }
}

Scene loadScene(const std::string& name) { return testing::loadShippedScene(name); }

// Frames of undirected looks at an object less than 0.3 m ahead of the eyes along the
// walking direction (R24 Passed objects), over a columns walk with seeds 1-10.
int looksBackAtPassedObjects(const Scene& scene) {
  int behind = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) behind += fidelity::walk(scene, seed).behind;
  return behind;
}

// R24 Passed objects: walking characters never keep an undirected look on what they have passed;
// with the paper's eyes (whose undirected looks check the distance only when they start) they do.
TEST(PassedObjectsTest, AnUndirectedLookEndsWhenItsObjectFallsBehind) {
  const Scene scene = loadScene("columns.json");
  EXPECT_EQ(looksBackAtPassedObjects(scene), 0);
  EXPECT_GT(looksBackAtPassedObjects(withPaperEyes(scene)), 0);
}

// The columns walk with three walkers abreast, `x_m` apart, the middle one looks-around and
// the outer two one of each preset (the demo's walkers; its old lanes were 0.4 m apart).
Scene threeAbreast(double x_m) {
  std::ifstream in(std::string(GAZECAST_SOURCE_DIR) + "/scenes/columns.json");
  auto json = nlohmann::json::parse(in);
  json["characters"] = nlohmann::json::array();
  const std::tuple<const char*, const char*, double> walkers[] = {{"walker", "looks-around", 0.0},
                                                                  {"left", "looks-around", -x_m},
                                                                  {"right", "looks-ahead", x_m}};
  for (const auto& [id, preset, x] : walkers) {
    json["characters"].push_back({{"id", id},
                                  {"preset", preset},
                                  {"position", {x, 0.0, 0.0}},
                                  {"heading_deg", 0.0},
                                  {"velocity", {0.0, 0.0, 1.2}}});
  }
  auto parsed = parseScene(json.dump(), "three abreast");
  if (const auto* error = std::get_if<std::string>(&parsed)) ADD_FAILURE() << *error;
  return std::get<Scene>(std::move(parsed));
}

// R24 Passed objects: walkers do not look back over the shoulder. No undirected look turns head and
// shoulders more than 90 deg from the walking direction (it did, by up to 98 deg, when a
// look's eye-head split, set from the look before, had the head lead a passing column).
TEST(PassedObjectsTest, NoUndirectedLookTurnsTheHeadBeyond90Deg) {
  int undirected = 0;
  double widest = 0.0;
  for (const double lane_m : {0.4, 1.0}) {
    const Scene scene = threeAbreast(lane_m);
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      RunOptions options;
      options.seed = seed;
      const auto error = runScene(scene, options, [&](const StepResult& step) {
        for (const Frame& f : step.frames) {
          if (!f.has_focus || f.source != Source::kUndirected) continue;
          ++undirected;
          const double head_in_body = f.shoulder_yaw_deg + f.head_yaw_deg;
          widest = std::max(widest, std::abs(head_in_body));
          EXPECT_LE(std::abs(head_in_body), 90.0 + 1e-9)
              << f.character << " seed " << seed << " at " << f.t << " s";
        }
      });
      ASSERT_FALSE(error) << *error;
    }
  }
  EXPECT_GT(undirected, 10000);
  EXPECT_GT(widest, 80.0) << "the walk must turn heads far for the check to mean anything";
}

}  // namespace
}  // namespace gazecast
