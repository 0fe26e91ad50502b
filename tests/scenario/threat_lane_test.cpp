// The threat lane (R18 Time to contact, R19 Awareness list) is read on most ticks from a wider
// lane gathered a few ticks before, while everything moves by dead reckoning alone. That must
// change nothing: a world whose lanes are gathered afresh every tick (a command that changes
// nothing, applied before every step, ends each reuse) gives the same frames, events and
// awareness, tick by tick, through fast objects, teleports, new velocities, objects added and
// removed, and bodies set.

#include "gazecast/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace gazecast {
namespace {

constexpr double kSideM = 40.0;

struct Lcg {  // deterministic numbers in [0, 1); the test needs no statistical quality
  std::uint64_t state;
  double next() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  }
};

ObjectState ball(int i, Lcg& lcg) {
  ObjectState o;
  o.id = "ball-" + std::to_string(i);
  o.position_m = {lcg.next() * kSideM, 0.2 + 2.0 * lcg.next(), lcg.next() * kSideM};
  const double speed = 6.0 * lcg.next();  // up to a thrown ball's pace
  const double heading = lcg.next() * 6.283185307179586;
  o.velocity_m_s = {speed * std::sin(heading), 0.0, speed * std::cos(heading)};
  if (i % 7 == 0) {
    o.shape = Box{{0.4, 1.0, 0.4}};
  } else {
    o.shape = Sphere{0.15};
  }
  o.interest = lcg.next();
  return o;
}

World makeWorld(Lcg lcg) {
  World world(WorldDef{5, 60.0});
  for (int i = 0; i < 80; ++i)
    EXPECT_TRUE(world.apply(cmd::Snapshot::upserting(ball(i, lcg))).status.ok());
  ObjectState post;  // never disturbed: `fresh` upserts it unchanged every tick
  post.id = "post";
  post.position_m = {0.0, 1.0, 0.0};
  EXPECT_TRUE(world.apply(cmd::Snapshot::upserting(post)).status.ok());
  for (int i = 0; i < 40; ++i) {
    CharacterDef def;
    def.id = "walker-" + std::to_string(i);
    def.body.position_m = {lcg.next() * kSideM, 0.0, lcg.next() * kSideM};
    def.body.heading_deg = lcg.next() * 360.0 - 180.0;
    const double h = def.body.heading_deg * 3.14159265358979 / 180.0;
    def.body.velocity_m_s = {1.4 * std::sin(h), 0.0, 1.4 * std::cos(h)};
    EXPECT_TRUE(world.apply(cmd::AddCharacter{def, {}, {}}).status.ok());
  }
  return world;
}

// The same change to both worlds: every kind of move that is not dead reckoning.
void disturb(World& world, int tick, Lcg& lcg) {
  switch ((tick / 29) % 4) {
    case 0:  // a teleport with a new velocity
      EXPECT_TRUE(world.apply(cmd::Snapshot::upserting(ball(tick % 80, lcg))).status.ok());
      break;
    case 1:  // one leaves, one new comes
      EXPECT_TRUE(
          world.apply(cmd::Snapshot::removing("ball-" + std::to_string(tick % 80))).status.ok());
      EXPECT_TRUE(world.apply(cmd::Snapshot::upserting(ball(1000 + tick, lcg))).status.ok());
      break;
    case 2: {  // a body set elsewhere, faster
      PosePatch patch;
      patch.character = "walker-" + std::to_string(tick % 40);
      patch.position_m = Vec3(lcg.next() * kSideM, 0.0, lcg.next() * kSideM);
      patch.velocity_m_s = Vec3(2.5, 0.0, -1.0);
      EXPECT_TRUE(world.apply(cmd::Snapshot::posing(patch)).status.ok());
      break;
    }
    default:  // a ball sent faster than any so far
      ObjectState fast = ball(tick % 80, lcg);
      fast.velocity_m_s *= 2.0;
      EXPECT_TRUE(world.apply(cmd::Snapshot::upserting(fast)).status.ok());
      break;
  }
}

TEST(ThreatLaneTest, AReusedLaneGivesWhatAFreshQueryGives) {
  World reusing = makeWorld({17});
  World fresh = makeWorld({17});
  ASSERT_EQ(reusing.stateHash(), fresh.stateHash());
  Lcg disturb_reusing{99}, disturb_fresh{99};
  std::size_t courses = 0, disturbed = 0;
  for (int tick = 0; tick < 900; ++tick) {
    if (tick % 29 == 13) {
      disturb(reusing, tick, disturb_reusing);
      disturb(fresh, tick, disturb_fresh);
      ++disturbed;
    }
    // Changes nothing but the layout epoch, so that every lane of `fresh` is gathered anew.
    const ObjectState* unchanged = fresh.findObject("post");
    ASSERT_NE(unchanged, nullptr);
    ASSERT_TRUE(fresh.apply(cmd::Snapshot::upserting(*unchanged)).status.ok());
    const StepResult& a = reusing.step();
    const StepResult& b = fresh.step();
    ASSERT_EQ(a.frames.size(), b.frames.size());
    for (std::size_t i = 0; i < a.frames.size(); ++i) {
      const auto& ca = a.frames[i].collisions;
      const auto& cb = b.frames[i].collisions;
      ASSERT_EQ(ca.size(), cb.size()) << "tick " << tick << ", " << a.frames[i].character;
      for (std::size_t k = 0; k < ca.size(); ++k) {
        EXPECT_EQ(ca[k].object, cb[k].object) << "tick " << tick;
        EXPECT_EQ(ca[k].ttc_s, cb[k].ttc_s) << "tick " << tick;
      }
      courses += ca.size();
      EXPECT_EQ(a.frames[i].look_seq, b.frames[i].look_seq) << "tick " << tick;
    }
    ASSERT_EQ(a.events.size(), b.events.size()) << "tick " << tick;
    ASSERT_EQ(a.awareness.size(), b.awareness.size()) << "tick " << tick;
  }
  EXPECT_EQ(reusing.stateHash(), fresh.stateHash());
  // Not vacuous: many courses were reported, through every kind of disturbance.
  EXPECT_GT(courses, 2000u);
  EXPECT_GE(disturbed, 30u);
}

}  // namespace
}  // namespace gazecast
