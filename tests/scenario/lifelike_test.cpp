// Lifelike eyes (beyond-the-paper.md): R20 blinks and lids, R24 no looking back at what was
// passed; and the `paper` preset, which switches them off. Statistical checks use fixed
// seeds; their tolerances are stated next to each.

#include "geometry.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

namespace gazecast {
namespace {

using namespace gazecast::testing;  // NOLINT: the test helpers

constexpr double kHz = 60.0;

// A character standing among a few objects of interest, looking about for `seconds`: its
// frames.
std::vector<Frame> idleRun(std::uint64_t seed, double seconds, const char* preset = "default",
                           double p_look_around = 0.5) {
  World world(WorldDef{seed, kHz});
  for (int i = 0; i < 8; ++i) {
    const double a = geom::toRad(-80.0 + 20.0 * i);
    EXPECT_TRUE(putObject(world, sphereAt(numbered("o", static_cast<std::size_t>(i)),
                                          {4 * std::sin(a), 1.2 + 0.2 * (i % 3), 4 * std::cos(a)},
                                          0.2, 0.8))
                    .ok());
  }
  CharacterDef def;
  def.id = "c";
  def.profile = *presetProfile(preset);
  def.profile.p_look_around = p_look_around;
  def.controllers = defaultControllers();
  EXPECT_TRUE(addCharacter(world, def).ok());
  std::vector<Frame> frames;
  const auto ticks = static_cast<int>(seconds * kHz);
  for (int t = 0; t <= ticks; ++t) frames.push_back(world.step().frames.at(0));
  return frames;
}

// The closure a blink adds above what the lids show for the eyes' pitch alone (R20).
double blinkPart(const Frame& f, const Profile& p) {
  const double follow =
      std::clamp(p.lid_pitch_follow * std::max(0.0, -f.left_eye.pitch_deg), 0.0, 1.0);
  return follow >= 1.0 ? 0.0 : (f.left_lid_closure - follow) / (1.0 - follow);
}

struct Blink {
  double start_s, duration_s;
};

std::vector<Blink> blinksOf(const std::vector<Frame>& frames, const Profile& p) {
  std::vector<Blink> blinks;
  bool in = false;
  for (const Frame& f : frames) {
    const bool closed = blinkPart(f, p) > 1e-9;
    if (closed && !in) blinks.push_back({f.t, 0.0});
    if (closed) blinks.back().duration_s = f.t - blinks.back().start_s + 1.0 / kHz;
    in = closed;
  }
  // One still under way when the run ends has no length yet.
  if (in) blinks.pop_back();
  return blinks;
}

// R20: 12-22 blinks a minute at the default rate of 17, each 0.15-0.4 s, no gap over 10 s,
// for a character at rest (gazing ahead: Bentivoglio's rest rate; large gaze shifts add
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

// R20: a gaze shift over 30 deg brings a blink starting within 50 ms with probability 0.9;
// at least half must (with a hundred such shifts, 0.9 is many standard errors from 0.5).
// A blink is seen from the first frame after it starts, so one frame more is allowed.
TEST(BlinkTest, LargeGazeShiftsBringABlink) {
  const Profile p;
  const Vec3 eye{0.0, BodyPose{}.eye_height_m, 0.0};  // idleRun's character stands still
  int large = 0, with_blink = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const std::vector<Frame> frames = idleRun(seed, 60.0, "default", 0.9);  // many large shifts
    const std::vector<Blink> blinks = blinksOf(frames, p);
    for (std::size_t i = 1; i < frames.size(); ++i) {
      const Frame& f = frames[i];
      if (f.look_seq == frames[i - 1].look_seq || !f.has_focus) continue;
      if (geom::angleBetweenDeg(f.gaze_dir, f.focus_point - eye) <= p.gaze_evoked_blink_deg) {
        continue;
      }
      ++large;
      with_blink += std::any_of(blinks.begin(), blinks.end(), [&](const Blink& b) {
        return b.start_s >= f.t && b.start_s <= f.t + 0.05 + 1.0 / kHz;
      });
    }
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

Scene loadScene(const std::string& name) {
  auto loaded = loadSceneFile(std::string(GAZECAST_SOURCE_DIR) + "/scenes/" + name);
  EXPECT_TRUE(std::holds_alternative<Scene>(loaded));
  return std::get<Scene>(std::move(loaded));
}

// Frames of undirected looks at an object less than 0.3 m ahead of the eyes along the
// walking direction (R24), over a columns walk with seeds 1-10.
int looksBackAtPassedObjects(const Scene& scene) {
  int behind = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    RunOptions options;
    options.seed = seed;
    std::vector<Frame> frames;
    std::map<std::string, BodyPose> bodies;  // at each frame's tick
    options.inspect = [&](const World& world) {
      for (const Frame& f : frames) {
        if (f.source != Source::kUndirected || !f.has_focus || f.focus_kind != TargetKind::kObject)
          continue;
        BodyPose body = *world.findBody(f.character);
        body.position_m -= body.velocity_m_s / scene.world.tick_hz;  // back to the frame's tick
        const Vec3 eye = body.position_m + Vec3(0, body.eye_height_m, 0);
        const double ahead = glm::dot(f.focus_point - eye, geom::directionOf(body.heading_deg, 0));
        behind += ahead < 0.3 - 1e-9;
      }
      frames.clear();
    };
    EXPECT_FALSE(runScene(scene, options, [&](const StepResult& r) {
      frames.insert(frames.end(), r.frames.begin(), r.frames.end());
    }));
  }
  return behind;
}

// R24: walking characters never keep an undirected look on what they have passed; with the
// paper's eyes (whose undirected looks check the distance only when they start) they do.
TEST(PassedObjectsTest, AnUndirectedLookEndsWhenItsObjectFallsBehind) {
  const Scene scene = loadScene("columns.json");
  EXPECT_EQ(looksBackAtPassedObjects(scene), 0);
  EXPECT_GT(looksBackAtPassedObjects(withPaperEyes(scene)), 0);
}

}  // namespace
}  // namespace gazecast
