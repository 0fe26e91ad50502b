// Perception scenarios (R16-R19): what captures attention, when, and what never does; the
// paper's catching example; and the whole world giving the same frames with the grid index
// as with the brute-force reference.

#include "perception/perception.hpp"
#include "common/geometry.hpp"
#include "common/rng.hpp"
#include "lockstep.hpp"
#include "output.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace gazecast {
namespace {

using namespace gazecast::testing;  // NOLINT: the test helpers

using testing::boxAt;
using testing::sphereAt;

constexpr double kDt = 1.0 / 60.0;

bool isPeripheralImmediate(const Event& e, const std::string& object) {
  return e.request.find(":" + object + ":immediate:") != std::string::npos;
}

Profile looksAhead() {
  Profile p;
  p.p_look_around = 0.0;  // keeps the gaze forward, so what is behind stays behind
  return p;
}

class PerceptionTest : public testing::WorldFixture {
 protected:
  explicit PerceptionTest(Profile p = Profile{}) : WorldFixture(p) {}

  ObjectState thrown(std::string id, Vec3 from, Vec3 to, double speed) {
    ObjectState o = sphereAt(std::move(id), from, 0.11);
    o.velocity_m_s = glm::normalize(to - from) * speed;
    return o;
  }
  // The first frame at or after `tick` (frames_[i] is tick i here: the fixture starts at 0).
  const Frame& frameAt(std::int64_t tick) const {
    return frames_.at(static_cast<std::size_t>(tick));
  }
  std::int64_t firstStart(const std::string& object) const {
    for (const auto& e : events_) {
      if (e.kind == EventKind::kStarted && isPeripheralImmediate(e, object)) return e.tick;
    }
    return -1;
  }
  bool everAware(const std::string& object) const {
    for (const auto& a : awareness_) {
      if (a.object == object && a.aware) return true;
    }
    return false;
  }
};

class StandingStillTest : public PerceptionTest {
 protected:
  StandingStillTest() : PerceptionTest(looksAhead()) {}
};

// R18 Time to contact: a ball thrown at a standing character is looked at, by an immediate request
// from the moving controller, before it arrives.
TEST_F(StandingStillTest, ThrownBallIsLookedAtBeforeItArrives) {
  run(30);
  const Vec3 head(0, 1.5, 0);
  addObject(thrown("ball", {3, 1.8, 14}, head, 9.0));
  const double arrival_s = glm::length(Vec3(3, 1.8, 14) - head) / 9.0;
  run(static_cast<int>(arrival_s / kDt));
  const std::int64_t started = firstStart("ball");
  ASSERT_GE(started, 0) << "no immediate look at the ball";
  bool fixated_before_arrival = false;
  for (std::int64_t t = started; t < static_cast<std::int64_t>(frames_.size()); ++t) {
    const Frame& f = frameAt(t);
    if (f.focus_object == "ball" && f.source == Source::kPeripheral &&
        f.phase == Phase::kFixating) {
      fixated_before_arrival = true;
    }
  }
  EXPECT_TRUE(fixated_before_arrival);
  for (const auto& e : events_) {
    if (isPeripheralImmediate(e, "ball")) {
      EXPECT_EQ(e.requester, "moving");
    }
  }
  ASSERT_FALSE(lastFrame().collisions.empty());  // and it is on a collision course
  EXPECT_EQ(lastFrame().collisions[0].object, "ball");
}

// R18 Time to contact: a ball passing five metres to the side at 3 m/s (time to contact never under
// 3 s) is monitored or only noted, never the object of an immediate request.
TEST_F(StandingStillTest, PassingBallIsOnlyMonitoredOrNoted) {
  ObjectState ball = sphereAt("ball", {5, 1.5, 15}, 0.11);
  ball.velocity_m_s = {0, 0, -3};
  addObject(ball);
  double lowest_ttc = 1e9;
  for (int i = 0; i < 8 * 60; ++i) {
    lowest_ttc = std::min(lowest_ttc,
                          timeToContact(*world_.findBody("c"), *world_.findObject("ball")).ttc_s);
    step();
  }
  EXPECT_GT(lowest_ttc, 3.0);
  EXPECT_TRUE(everAware("ball"));
  EXPECT_EQ(firstStart("ball"), -1);
  for (const auto& f : frames_) EXPECT_NE(f.source, Source::kPeripheral);
}

// R16 Peripheral field: an object behind the character never captures attention, however fast it
// comes.
TEST_F(StandingStillTest, ObjectBehindNeverCaptures) {
  addObject(thrown("ball", {0, 1.5, -12}, {0, 1.5, 0}, 8.0));
  run(static_cast<int>(1.4 / kDt));
  EXPECT_FALSE(everAware("ball"));
  for (const auto& e : events_) EXPECT_EQ(e.request.find("ball"), std::string::npos);
  for (const auto& f : frames_) EXPECT_NE(f.focus_object, "ball");
}

// R16 Peripheral field, R9: an occluded object is never captured, and an immediate request at it is
// refused.
TEST_F(StandingStillTest, OccludedObjectIsNeverCaptured) {
  addObject(boxAt("wall", {0, 1.5, 4}, {8, 1.5, 0.1}));
  ObjectState ball = sphereAt("ball", {-6, 1.5, 7}, 0.11);
  ball.velocity_m_s = {3, 0, 0};
  ball.tags = {{"ball", 1.0}};
  addObject(ball);
  run(60);
  EXPECT_EQ(immediate(testing::objectRequest("look", "ball")).reason, Reason::kOccluded);
  run(3 * 60);
  EXPECT_FALSE(everAware("ball"));
  for (const auto& e : events_) {
    if (e.request != "look") {
      EXPECT_EQ(e.request.find("ball"), std::string::npos) << e.request;
    }
  }
}

// R18 Time to contact: two balls coming in together: the more imminent is looked at first.
TEST_F(StandingStillTest, MoreImminentBallFirst) {
  run(30);
  const Vec3 head(0, 1.5, 0);
  addObject(thrown("slow", {-2, 1.6, 10}, head, 8.0));  // contact in about 1.27 s
  addObject(thrown("fast", {2, 1.6, 10}, head, 10.0));  // contact in about 1.0 s
  run(30);
  const std::int64_t fast = firstStart("fast"), slow = firstStart("slow");
  ASSERT_GE(fast, 0);
  EXPECT_TRUE(slow < 0 || slow > fast);
  EXPECT_EQ(frameAt(fast).focus_object, "fast");
}

Profile neverMonitors() {
  Profile p = looksAhead();
  p.p_monitor_peripheral = 0.0;  // captures only note objects
  return p;
}

class NoteOnlyTest : public PerceptionTest {
 protected:
  NoteOnlyTest() : PerceptionTest(neverMonitors()) {}
};

// R18 Time to contact: an object that is only noted and keeps approaching becomes an immediate
// request in time, once its time to contact falls under imminent_ttc_s.
TEST_F(NoteOnlyTest, UnattendedApproachingObjectBecomesImmediate) {
  ObjectState cart = boxAt("cart", {1.0, 0.6, 24}, {0.4, 0.6, 0.6}, false);
  cart.velocity_m_s = {0, 0, -2.0};
  addObject(cart);
  std::int64_t imminent_tick = -1;
  for (int i = 0; i < 12 * 60 && firstStart("cart") < 0; ++i) {
    const double ttc = timeToContact(*world_.findBody("c"), *world_.findObject("cart")).ttc_s;
    if (imminent_tick < 0 && ttc < Profile{}.imminent_ttc_s) imminent_tick = world_.nextTick();
    step();
  }
  std::int64_t noticed = -1;
  for (const auto& a : awareness_) {
    if (a.object == "cart" && noticed < 0) noticed = a.tick;
  }
  ASSERT_GE(noticed, 0);
  ASSERT_GE(imminent_tick, 0);
  EXPECT_LT(noticed + 60 * 5, imminent_tick);  // noted long before it was imminent
  // and looked at the first tick the character perceived once it was so: perceiving at
  // 20 Hz in 60 Hz ticks, within three ticks (R41 Perception rate)
  EXPECT_GE(firstStart("cart"), imminent_tick);
  EXPECT_LT(firstStart("cart"), imminent_tick + 3);
  for (const auto& e : events_) EXPECT_EQ(e.request.find(":monitor:"), std::string::npos);
}

class WalkingTest : public PerceptionTest {
 protected:
  WalkingTest() : PerceptionTest(looksAhead()) {}
};

// R17 path controller: an obstacle on the walking path is noticed (aware) and looked at
// before the character reaches it.
TEST_F(WalkingTest, ObstacleOnThePathIsNoticedBeforeReachingIt) {
  addObject(boxAt("suitcase", {0.3, 0.3, 8}, {0.3, 0.3, 0.2}, false));
  BodyPose walk;
  walk.velocity_m_s = {0, 0, 1.2};
  ASSERT_TRUE(setBody(world_, "c", walk).ok());
  std::int64_t reached = -1;
  for (int i = 0; i < 10 * 60 && reached < 0; ++i) {
    if (world_.findBody("c")->position_m.z + 0.3 >= 8 - 0.2) reached = i;
    step();
  }
  ASSERT_GE(reached, 0);
  std::int64_t noticed = -1;
  for (const auto& a : awareness_) {
    if (a.object == "suitcase" && noticed < 0) noticed = a.tick;
  }
  ASSERT_GE(noticed, 0);
  EXPECT_LT(noticed, reached);
  bool looked = false;
  for (const auto& f : frames_)
    looked = looked || (f.focus_object == "suitcase" && f.tick < reached);
  EXPECT_TRUE(looked);
}

// The paper's catching example (Figure 11), shipped as scenes/catch.json: the character
// looks around, spots the ball through a tag controller, watches it, and the frames show
// the ball on a collision course.
TEST(CatchSceneTest, SpotsWatchesAndReportsTheBall) {
  auto loaded = loadSceneFile(std::string(GAZECAST_SOURCE_DIR) + "/scenes/catch.json");
  ASSERT_TRUE(std::holds_alternative<Scene>(loaded));
  const Scene& scene = std::get<Scene>(loaded);
  std::vector<Frame> frames;
  std::vector<Event> events;
  RunOptions options;
  options.warn = [](const std::string& w) { ADD_FAILURE() << w; };
  ASSERT_FALSE(runScene(scene, options, [&](const StepResult& s) {
    frames.insert(frames.end(), s.frames.begin(), s.frames.end());
    events.insert(events.end(), s.events.begin(), s.events.end());
  }));
  bool looked_around = false, watched = false, collision = false;
  double last_ttc = 1e9;
  for (const auto& f : frames) {
    looked_around = looked_around || (f.source == Source::kUndirected && f.focus_object != "ball");
    watched = watched || (f.focus_object == "ball" && f.phase == Phase::kFixating);
    for (const auto& c : f.collisions) {
      if (c.object != "ball") continue;
      collision = true;
      EXPECT_LE(c.ttc_s, last_ttc + 1e-9);  // the ball keeps coming
      last_ttc = c.ttc_s;
    }
  }
  EXPECT_TRUE(looked_around);
  EXPECT_TRUE(watched);
  EXPECT_TRUE(collision);
  EXPECT_LT(last_ttc, 0.5);
  bool spotted_by_tag = false;
  for (const auto& e : events) spotted_by_tag = spotted_by_tag || (e.requester == "tag:ball");
  EXPECT_TRUE(spotted_by_tag);
}

// A random world of walking characters among moving and still objects, the same for a seed.
void randomStreet(World& world, std::uint64_t seed) {
  Rng scene(seed, "scene");
  for (int i = 0; i < 400; ++i) {
    ObjectState o =
        scene.bernoulli(0.3)
            ? boxAt(numbered("o", static_cast<std::size_t>(i)),
                    {scene.uniform(-40, 40), 1, scene.uniform(-40, 40)}, {0.4, 1, 0.4},
                    scene.bernoulli(0.5), scene.uniform())
            : sphereAt(numbered("o", static_cast<std::size_t>(i)),
                       {scene.uniform(-40, 40), 1.2, scene.uniform(-40, 40)}, 0.2, scene.uniform());
    if (scene.bernoulli(0.3)) o.velocity_m_s = {scene.uniform(-3, 3), 0, scene.uniform(-3, 3)};
    if (scene.bernoulli(0.2)) o.tags = {{"ball", scene.uniform()}};
    ASSERT_TRUE(putObject(world, o).ok());
  }
  for (int i = 0; i < 20; ++i) {
    CharacterDef def;
    def.id = numbered("c", static_cast<std::size_t>(i));
    def.body.position_m = {scene.uniform(-30, 30), 0, scene.uniform(-30, 30)};
    def.body.heading_deg = scene.uniform(-180, 180);
    def.body.velocity_m_s = geom::directionOf(def.body.heading_deg, 0) * 1.2;
    if (i % 2 == 0) {
      def.controllers = defaultControllers();
      def.controllers->push_back({ControllerKind::kTag, "ball", {}});
    }
    ASSERT_TRUE(addCharacter(world, def).ok());
  }
}

// The spatial index changes nothing but speed: random worlds stepped in lockstep with the
// grid and the brute force give the same output and the same state, tick for tick.
TEST(SpatialIndexEquivalenceTest, SameFramesWithGridAndBruteForce) {
  Rng rng(99, "equivalence");
  for (int trial = 0; trial < 4; ++trial) {
    SCOPED_TRACE(trial);
    const std::uint64_t seed = rng.next();
    WorldDef grid_def{seed, 60.0, SpatialIndexKind::kGrid};
    WorldDef brute_def = grid_def;
    brute_def.spatial_index = SpatialIndexKind::kBruteForce;
    World grid(grid_def), brute(brute_def);
    randomStreet(grid, seed);
    randomStreet(brute, seed);
    std::string all_output;
    const auto ticksOf = [&](World& world, bool keep) -> NextTick {
      return [&world, keep, &all_output, n = 0]() mutable -> std::optional<std::string> {
        if (n++ == 240) return std::nullopt;
        std::ostringstream out;
        JsonLinesWriter(out, 60.0).write(world.step());
        if (keep) all_output += out.str();
        return out.str() + "state " + std::to_string(world.stateHash());
      };
    };
    EXPECT_TRUE(inLockstep(ticksOf(grid, true), ticksOf(brute, false)));
    EXPECT_NE(all_output.find("\"aware\":true"), std::string::npos);
    EXPECT_NE(all_output.find("ttc_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace gazecast
