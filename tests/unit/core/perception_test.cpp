// R16 Peripheral field, R18, R19: the periphery test, time to contact and the collision-course
// test.

#include "perception/perception.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace gazecast {
namespace {

ObjectState ball(Vec3 position, Vec3 velocity, double radius = 0.1) {
  ObjectState o;
  o.id = "ball";
  o.position_m = position;
  o.velocity_m_s = velocity;
  o.shape = Sphere{radius};
  return o;
}

// R18 Time to contact: distance from the body segment (feet to eyes) to the surface, over closing
// speed.
TEST(TimeToContactTest, HeadOnSphere) {
  const BodyPose body;  // at the origin, eyes at 1.65
  const Contact c = timeToContact(body, ball({0, 1.5, 10}, {0, 0, -5}));
  EXPECT_NEAR(c.distance_m, 9.9, 1e-12);
  EXPECT_NEAR(c.closing_speed_m_s, 5.0, 1e-12);
  EXPECT_NEAR(c.ttc_s, 9.9 / 5.0, 1e-12);
}

// R18 Time to contact: closing speed comes from relative velocities: a walking body closes on a
// still box.
TEST(TimeToContactTest, WalkingTowardsABox) {
  BodyPose body;
  body.velocity_m_s = {0, 0, 1.2};
  ObjectState box;
  box.position_m = {0, 0.25, 3.0};
  box.shape = Box{{1.0, 0.25, 0.5}};
  const Contact c = timeToContact(body, box);
  EXPECT_NEAR(c.distance_m, 2.5, 1e-12);
  EXPECT_NEAR(c.ttc_s, 2.5 / 1.2, 1e-12);
}

TEST(TimeToContactTest, AboveTheHeadCountsVertically) {
  const BodyPose body;
  ObjectState lamp;
  lamp.position_m = {0, 3.0, 0};
  lamp.shape = Box{{0.5, 0.25, 0.5}};
  lamp.velocity_m_s = {0, -1.1, 0};  // falling
  const Contact c = timeToContact(body, lamp);
  EXPECT_NEAR(c.distance_m, 3.0 - 0.25 - 1.65, 1e-12);
  EXPECT_NEAR(c.ttc_s, 1.1 / 1.1, 1e-12);
}

TEST(TimeToContactTest, RecedingNeverAndTouchingNow) {
  const BodyPose body;
  EXPECT_EQ(timeToContact(body, ball({0, 1.5, 10}, {0, 0, 5})).ttc_s,
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(timeToContact(body, ball({0, 1.5, 10}, {3, 0, 0})).closing_speed_m_s, 0.0);
  EXPECT_EQ(timeToContact(body, ball({0.05, 1.0, 0}, {0, 0, 0})).ttc_s, 0.0);
}

// R18 scenario numbers: a ball passing 5 m to the side at 3 m/s never comes under 3 s.
TEST(TimeToContactTest, PassingBallStaysAboveThreeSeconds) {
  const BodyPose body;
  double lowest = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 1000; ++i) {
    const double z = 15.0 - 0.03 * i;
    lowest = std::min(lowest, timeToContact(body, ball({5, 1.5, z}, {0, 0, -3})).ttc_s);
  }
  EXPECT_GT(lowest, 3.0);
  EXPECT_LT(lowest, 3.4);  // about (5 - 0.1)^2 * 2 / (3 * 2 * 4.9) at the nearest
}

// R16 Peripheral field: within the half angle of the centre of vision and within range.
TEST(PeripheryTest, HalfAngleAndRange) {
  const Vec3 eye(0, 1.65, 0), ahead(0, 0, 1);
  EXPECT_TRUE(inPeriphery(eye, ahead, 90, 30, {5, 1.65, 0.1}));    // 89 degrees to the side
  EXPECT_FALSE(inPeriphery(eye, ahead, 90, 30, {5, 1.65, -0.1}));  // just behind
  EXPECT_FALSE(inPeriphery(eye, ahead, 90, 30, {0, 1.65, 31}));    // out of range
  EXPECT_FALSE(inPeriphery(eye, ahead, 30, 30, {5, 1.65, 5}));     // 45 degrees > 30
}

// R19 output: first contact of the body cylinder with the object's bounding circle.
TEST(CollisionCourseTest, HitMissAndHorizon) {
  const BodyPose body;
  const auto hit = collisionTime(body, 0.3, ball({0, 1.0, 10}, {0, 0, -2}), 10.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(*hit, (10.0 - 0.4) / 2.0, 1e-12);
  EXPECT_FALSE(collisionTime(body, 0.3, ball({5, 1.0, 10}, {0, 0, -3}), 10.0));  // passes by
  EXPECT_FALSE(collisionTime(body, 0.3, ball({0, 1.0, 10}, {0, 0, -2}), 4.0));   // too late
  EXPECT_FALSE(collisionTime(body, 0.3, ball({0, 3.0, 10}, {0, 0, -2}), 10.0));  // overhead
  EXPECT_FALSE(collisionTime(body, 0.3, ball({0, 1.0, 10}, {0, 0, 2}), 10.0));   // leaving
  EXPECT_EQ(*collisionTime(body, 0.3, ball({0.2, 1.0, 0}, {0, 0, 0}), 1.0), 0.0);
}

}  // namespace
}  // namespace gazecast
