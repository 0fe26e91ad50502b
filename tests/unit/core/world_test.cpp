// World::apply: one input language, typed status out, whole or nothing; and stateHash.

#include "gazecast/world.hpp"
#include "commands.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace gazecast {
namespace {

using namespace gazecast::testing;  // NOLINT: the test helpers

World withWalker(WorldDef def = {}) {
  World world(def);
  CharacterDef walker;
  walker.id = "walker";
  EXPECT_TRUE(addCharacter(world, walker).ok());
  EXPECT_TRUE(putObject(world, sphereAt("ball", {0, 1.5, 5})).ok());
  return world;
}

// Every refusal says what kind it is, so a caller never looks anything up first.
TEST(WorldApplyTest, StatusCodesNameTheKindOfRefusal) {
  World world = withWalker();
  EXPECT_EQ(submitImmediate(world, "nobody", objectRequest("i", "ball")).status.code(),
            StatusCode::kNotFound);
  CharacterDef again;
  again.id = "walker";
  const Status exists = addCharacter(world, again);
  EXPECT_EQ(exists.code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(exists.message(), "character 'walker': already exists");
  Request bad = objectRequest("m", "ball");
  bad.max_times = kMaxMonitorTimes + 1;
  const CommandResult refused = submitMonitor(world, "walker", bad);
  EXPECT_EQ(refused.status.code(), StatusCode::kInvalid);
  EXPECT_NE(refused.status.message().find("max_times must be in [1, 1000000]"), std::string::npos);
  Request loud = objectRequest("alarm", "ball");
  loud.priority = kMaxPriority + 1;  // R31's bound
  const CommandResult too_loud = submitImmediate(world, "walker", loud);
  EXPECT_EQ(too_loud.status.message(), "request 'alarm': priority must be in [-1000, 1000]");
  EXPECT_EQ(world.apply(cmd::RemoveCharacter{"nobody"}).status.code(), StatusCode::kNotFound);
  EXPECT_EQ(checkWorldDef({1, 0.5}).code(), StatusCode::kInvalid);
  EXPECT_TRUE(checkWorldDef({1, 1000}).ok());
}

// A snapshot applies whole or not at all: one bad part and nothing of it changes the world.
TEST(WorldApplyTest, SnapshotIsAllOrNothing) {
  World world = withWalker();
  const std::uint64_t before = world.stateHash();
  cmd::Snapshot snapshot;
  snapshot.objects = {sphereAt("new", {1, 1, 1}), sphereAt("ball", {0, 1, 9})};
  snapshot.removed_ids = {"ball"};
  PosePatch pose;
  pose.character = "walker";
  pose.heading_deg = 30;
  snapshot.bodies = {pose};
  PosePatch broken = pose;
  broken.ipd_m = 0.5;
  snapshot.bodies.push_back(broken);
  const CommandResult r = world.apply(snapshot);
  EXPECT_EQ(r.status.code(), StatusCode::kInvalid);
  EXPECT_EQ(r.status.message(), "bodies[1]: character 'walker': ipd_m must be in [0, 0.2]");
  EXPECT_EQ(world.stateHash(), before);
  EXPECT_EQ(world.findObject("new"), nullptr);

  snapshot.bodies.pop_back();
  snapshot.bodies.push_back(PosePatch{"ghost", {}, {}, {}, {}, {}});
  EXPECT_EQ(world.apply(snapshot).status.code(), StatusCode::kNotFound);
  snapshot.bodies.pop_back();
  snapshot.objects.push_back(sphereAt("new", {2, 2, 2}));
  EXPECT_NE(world.apply(snapshot).status.message().find("objects[2]: object 'new' listed twice"),
            std::string::npos);
  snapshot.objects.pop_back();
  snapshot.full = true;
  EXPECT_EQ(world.apply(snapshot).status.code(), StatusCode::kInvalid);  // FULL with removals
  EXPECT_EQ(world.stateHash(), before);

  snapshot.full = false;
  const CommandResult applied = world.apply(snapshot);
  ASSERT_TRUE(applied.status.ok()) << applied.status.message();
  EXPECT_EQ(std::get<SnapshotResult>(applied.value).removed, 1u);
  EXPECT_EQ(std::get<SnapshotResult>(applied.value).upserted, 2u);
  EXPECT_EQ(world.findObject("ball")->position_m, Vec3(0, 1, 9));  // removed, then upserted
  EXPECT_EQ(world.findBody("walker")->heading_deg, 30.0);
  EXPECT_NE(world.stateHash(), before);
}

// A pose sets only what it names: the rest keeps the current (dead-reckoned) pose.
TEST(WorldApplyTest, PartialPoseKeepsWhatItDoesNotName) {
  World world = withWalker();
  PosePatch walk;
  walk.character = "walker";
  walk.velocity_m_s = Vec3(0, 0, 1.5);
  ASSERT_TRUE(world.apply(cmd::Snapshot::posing(walk)).status.ok());
  for (int i = 0; i < 60; ++i) world.step();
  PosePatch turn;
  turn.character = "walker";
  turn.heading_deg = 90;
  ASSERT_TRUE(world.apply(cmd::Snapshot::posing(turn)).status.ok());
  const BodyPose& body = *world.findBody("walker");
  EXPECT_NEAR(body.position_m.z, 1.5, 1e-9);  // 60 ticks of 1.5 m/s at 60 Hz
  EXPECT_EQ(body.velocity_m_s, Vec3(0, 0, 1.5));
  EXPECT_EQ(body.heading_deg, 90.0);
  EXPECT_EQ(body.eye_height_m, BodyPose{}.eye_height_m);
}

// The world's limits are the core's: kExhausted, and nothing added.
TEST(WorldApplyTest, LimitsOnCharactersAndObjects) {
  WorldDef def;
  def.limits = {1, 2};
  World world = withWalker(def);
  CharacterDef second;
  second.id = "second";
  EXPECT_EQ(addCharacter(world, second).code(), StatusCode::kExhausted);
  EXPECT_TRUE(putObject(world, sphereAt("two", {1, 1, 1})).ok());
  const Status full = putObject(world, sphereAt("three", {2, 1, 1}));
  EXPECT_EQ(full.code(), StatusCode::kExhausted);
  EXPECT_EQ(full.message(), "the world would hold 3 objects, the limit is 2");
  EXPECT_EQ(world.characterCount(), 1u);
  EXPECT_EQ(world.objectCount(), 2u);
}

// SetProfile: a base (a preset) or the current profile, with overrides checked as a whole.
TEST(WorldApplyTest, SetProfileAppliesOverridesAsAWhole) {
  World world = withWalker();
  const CommandResult moved = world.apply(cmd::SetProfile{
      "walker", std::nullopt, {{"random_pitch_min_deg", 25}, {"random_pitch_max_deg", 30}}, {}});
  ASSERT_TRUE(moved.status.ok()) << moved.status.message();
  EXPECT_EQ(std::get<Profile>(moved.value).random_pitch_min_deg, 25.0);
  EXPECT_EQ(world.findProfile("walker")->random_pitch_max_deg, 30.0);
  const CommandResult bad =
      world.apply(cmd::SetProfile{"walker", Profile{}, {{"p_look_around", 2}}, {}});
  EXPECT_EQ(bad.status.code(), StatusCode::kInvalid);
  EXPECT_NE(bad.status.message().find("p_look_around"), std::string::npos);
  EXPECT_EQ(world.findProfile("walker")->random_pitch_min_deg, 25.0);
  EXPECT_EQ(
      world.apply(cmd::SetProfile{"walker", std::nullopt, {{"no_such", 1}}, {}}).status.code(),
      StatusCode::kInvalid);
}

// Ids are 1-128 bytes of letters, digits and . _ - :, checked by the core for every kind.
TEST(WorldApplyTest, IdsAreBoundedAndPlain) {
  World world = withWalker();
  CharacterDef def;
  def.id = "two words";
  EXPECT_EQ(addCharacter(world, def).code(), StatusCode::kInvalid);
  def.id = std::string(kMaxIdBytes, 'a');
  EXPECT_TRUE(addCharacter(world, def).ok());
  def.id += "a";
  EXPECT_EQ(addCharacter(world, def).code(), StatusCode::kInvalid);
  EXPECT_EQ(putObject(world, sphereAt("", {0, 1, 1})).code(), StatusCode::kInvalid);
  ObjectState tagged = sphereAt("tagged", {0, 1, 1});
  tagged.tags = {{"no/slash", 1.0}};
  EXPECT_EQ(putObject(world, tagged).code(), StatusCode::kInvalid);
  Request r = objectRequest(std::string(kMaxIdBytes + 1, 'r'), "ball");
  EXPECT_EQ(submitImmediate(world, "walker", r).status.code(), StatusCode::kInvalid);
  r = objectRequest("ok", "ball");
  r.requester = "";  // no one hears: allowed
  EXPECT_TRUE(submitMonitor(world, "walker", r).status.ok());
  r.id = "ok2";
  r.requester = "tag:ball";
  EXPECT_TRUE(submitMonitor(world, "walker", r).status.ok());
  EXPECT_EQ(purge(world, "walker", byRequester("bad requester")), -1);
}

// Every vector and size a client sends is bounded, so the model's arithmetic stays finite
// (the request fuzzer's second find: a body moving at -5.4e199 m/s made the threat lane's
// query radius infinite).
TEST(WorldApplyTest, PositionsSpeedsAndSizesAreBounded) {
  World world = withWalker();
  const auto place = [&](Vec3 at, Vec3 velocity, double radius) {
    ObjectState o = sphereAt("o", at);
    o.velocity_m_s = velocity;
    o.shape = Sphere{radius};
    return putObject(world, o);
  };
  EXPECT_TRUE(place({kMaxCoordinateM, 0, -kMaxCoordinateM}, {0, 0, kMaxSpeedMS}, kMaxSizeM).ok());
  EXPECT_EQ(place({kMaxCoordinateM * 1.01, 0, 0}, {}, 1).message(),
            "objects[0]: object 'o': position_m must be finite, within +-1000000 m");
  EXPECT_EQ(place({0, 0, 0}, {-5.4e199, 0, 0}, 1).message(),
            "objects[0]: object 'o': velocity_m_s must be finite, within +-10000 m/s");
  EXPECT_EQ(place({0, 0, 0}, {}, kMaxSizeM * 2).message(),
            "objects[0]: object 'o': sphere radius_m must be in (0, 10000]");
  BodyPose fast;
  fast.velocity_m_s = {0, 0, -5.4e199};
  EXPECT_EQ(setBody(world, "walker", fast).message(),
            "bodies[0]: character 'walker': velocity_m_s must be finite, within +-10000 m/s");
  BodyPose far;
  far.position_m = {0, std::numeric_limits<double>::max(), 0};
  EXPECT_EQ(setBody(world, "walker", far).code(), StatusCode::kInvalid);
  EXPECT_EQ(submitImmediate(world, "walker", locationRequest("i", {1e300, 0, 1})).status.code(),
            StatusCode::kInvalid);
}

// A second submission with a live request's id is refused with an event that says it is
// the refused twin's, so a client never takes it for the live request's own end.
TEST(WorldApplyTest, ADuplicateSubmissionIsToldApartFromTheLiveRequest) {
  World world = withWalker();
  ASSERT_TRUE(submitMonitor(world, "walker", objectRequest("m1", "ball")).status.ok());
  const CommandResult twin = submitMonitor(world, "walker", objectRequest("m1", "ball"));
  ASSERT_TRUE(twin.status.ok());
  EXPECT_EQ(std::get<SubmitOutcome>(twin.value).reason, Reason::kDuplicateId);
  const StepResult& r = world.step();
  ASSERT_GE(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].kind, EventKind::kAccepted);
  EXPECT_FALSE(r.events[0].duplicate);
  EXPECT_EQ(r.events[1].kind, EventKind::kRejected);
  EXPECT_TRUE(r.events[1].duplicate);
}

// stateHash sees everything that decides the future: equal worlds hash equal, and a
// pending request, a moved object or one more tick change it.
TEST(WorldStateHashTest, EqualStatesHashEqualAndAnyChangeShows) {
  World a = withWalker(), b = withWalker();
  EXPECT_EQ(a.stateHash(), b.stateHash());
  for (int i = 0; i < 30; ++i) {
    a.step();
    b.step();
  }
  EXPECT_EQ(a.stateHash(), b.stateHash());
  ASSERT_TRUE(submitMonitor(a, "walker", objectRequest("m", "ball")).status.ok());
  EXPECT_NE(a.stateHash(), b.stateHash());
  ASSERT_TRUE(submitMonitor(b, "walker", objectRequest("m", "ball")).status.ok());
  EXPECT_EQ(a.stateHash(), b.stateHash());
  ObjectState nudged = *a.findObject("ball");
  nudged.position_m.x = std::nextafter(nudged.position_m.x, 1.0);
  ASSERT_TRUE(putObject(a, nudged).ok());
  EXPECT_NE(a.stateHash(), b.stateHash());
  World c(WorldDef{2, 60.0});
  World d(WorldDef{3, 60.0});
  EXPECT_NE(c.stateHash(), d.stateHash());
  const std::uint64_t before = c.stateHash();
  c.step();
  EXPECT_NE(c.stateHash(), before);
}

}  // namespace
}  // namespace gazecast
