#pragma once
// The steady-state scene of issue 14, shared by the allocation test and the bench: a crowd
// standing round a plaza of objects, some of which a client moves round circles every tick.

#include "gazecast/world.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace gazecast {

// A plaza: 96 characters standing on a ring 14 m across it, each facing about the centre,
// with 96 still objects inside the ring and 24 that circle. What they can see they see
// within the warm-up, so nothing new joins an awareness list later (R19's lists only grow).
// Ids of 16 characters and more.
class Plaza {
 public:
  static constexpr double kPi = 3.14159265358979323846;
  static constexpr int kCharacters = 96;
  static constexpr int kStill = 96;
  static constexpr int kCircling = 24;
  static constexpr double kRingRadiusM = 14.0;

  Plaza() : world_({7, 60.0, SpatialIndexKind::kGrid, {}}) {
    for (int i = 0; i < kStill; ++i) {
      ObjectState o;
      o.id = "plaza-object-" + std::to_string(1000 + i);
      const double r = 9.0 * std::sqrt(next()), a = next() * 2 * kPi;
      o.position_m = {r * std::cos(a), 0.5 + next() * 1.5, r * std::sin(a)};
      if (i % 12 == 0) {
        o.shape = Box{{0.3, 1.2, 0.3}};
        o.occluder = true;
      } else {
        o.shape = Sphere{0.25};
      }
      o.interest = next();
      require(world_.apply(cmd::Snapshot::upserting(o)));
    }
    for (int i = 0; i < kCircling; ++i) {
      circles_[i] = {next() * 8.0 - 4.0, next() * 8.0 - 4.0, 2.0 + next() * 3.0, next() * 2 * kPi,
                     (next() < 0.5 ? -1.0 : 1.0) * (0.3 + next() * 0.5)};
      require(world_.apply(cmd::Snapshot::upserting(circling(i, 0.0))));
    }
    for (int i = 0; i < kCharacters; ++i) {
      CharacterDef def;
      def.id = "pedestrian-" + std::to_string(10000 + i);
      const double a = 2 * kPi * i / kCharacters;
      def.body.position_m = {kRingRadiusM * std::cos(a), 0.0, kRingRadiusM * std::sin(a)};
      // Forward is (sin h, cos h) in x, z: towards the centre, give or take 30 degrees.
      def.body.heading_deg =
          std::atan2(-std::cos(a), -std::sin(a)) * 180.0 / kPi + next() * 60.0 - 30.0;
      require(world_.apply(cmd::AddCharacter{def, {}, {}}));
    }
  }

  World& world() { return world_; }

  // The client's part of a tick: the circling objects where they are at the next tick.
  void moveCircling() {
    const double t = world_.tickSeconds() * static_cast<double>(world_.nextTick());
    for (int i = 0; i < kCircling; ++i)
      require(world_.apply(cmd::Snapshot::upserting(circling(i, t))));
  }

 private:
  struct Circle {
    double x, z, radius, phase, rad_per_s;
  };

  ObjectState circling(int i, double t) const {
    const Circle& c = circles_[i];
    const double a = c.phase + c.rad_per_s * t;
    ObjectState o;
    o.id = "circling-object-" + std::to_string(100 + i);
    o.position_m = {c.x + c.radius * std::cos(a), 1.0, c.z + c.radius * std::sin(a)};
    const double speed = c.radius * c.rad_per_s;
    o.velocity_m_s = {-speed * std::sin(a), 0.0, speed * std::cos(a)};
    o.shape = Sphere{0.2};
    o.interest = 0.8;
    return o;
  }

  static void require(const CommandResult& result) {
    if (!result.status.ok()) throw std::runtime_error("plaza: " + result.status.message());
  }

  double next() {  // LCG in [0, 1): the scene needs no statistical quality
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state_ >> 11) * 0x1.0p-53;
  }

  World world_;
  std::uint64_t state_ = 3;
  Circle circles_[kCircling] = {};
};

}  // namespace gazecast
