#pragma once
// load_bench's worlds (the grid, the columns crowd) and its check of decoded compact frames
// against full ones.

#include "gazecast/v1/service.pb.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace load_bench {

namespace pb = gazecast::v1;

// The grid: characters standing 2 m apart in rows of 50, among 200 objects.
inline void gridWorld(const std::string& world, int characters, pb::PushSnapshotRequest& snapshot,
                      std::vector<pb::AddCharacterRequest>& adds) {
  for (int i = 0; i < 200; ++i) {
    auto* o = snapshot.add_objects();
    o->set_id("o" + std::to_string(i));
    o->mutable_position_m()->set_x((i % 20) * 5.0);
    o->mutable_position_m()->set_y(1.0);
    o->mutable_position_m()->set_z((i / 20) * 5.0 + 3.0);
    o->set_interest(0.5);
  }
  for (int i = 0; i < characters; ++i) {
    pb::AddCharacterRequest& add = adds.emplace_back();
    add.set_world_id(world);
    add.set_character_id("c" + std::to_string(i));
    add.mutable_body()->mutable_position_m()->set_x((i % 50) * 2.0);
    add.mutable_body()->mutable_position_m()->set_z((i / 50) * 2.0);
  }
}

// The columns crowd: lanes 4 m apart, 50 walkers each 2 m apart, walking +Z at 1.2 m/s
// ("looks-around", the paper's Figure 5 walker) between rows of columns every 3 m; one
// column in eight is gold with a gold sphere on top.
inline void columnsWorld(const std::string& world, int characters,
                         pb::PushSnapshotRequest& snapshot,
                         std::vector<pb::AddCharacterRequest>& adds) {
  constexpr int kPerLane = 50;
  const int lanes = (characters + kPerLane - 1) / kPerLane;
  constexpr int kColumnsPerRow = 60;  // 180 m: the lanes' 100 m and 60 s of walking
  for (int row = 0; row <= lanes; ++row) {
    for (int k = 0; k < kColumnsPerRow; ++k) {
      const bool gold = k % 8 == 4;
      auto* o = snapshot.add_objects();
      o->set_id((gold ? "gold-column-" : "column-") + std::to_string(row) + "-" +
                std::to_string(k));
      o->mutable_position_m()->set_x(row * 4.0 - 2.0);
      o->mutable_position_m()->set_y(1.5);
      o->mutable_position_m()->set_z(k * 3.0);
      auto* box = o->mutable_shape()->mutable_box()->mutable_half_extents_m();
      box->set_x(0.25);
      box->set_y(1.5);
      box->set_z(0.25);
      o->set_occluder(true);
      o->set_interest(gold ? 0.9 : 0.3);
      if (gold) {
        auto* sphere = snapshot.add_objects();
        sphere->set_id("gold-sphere-" + std::to_string(row) + "-" + std::to_string(k));
        sphere->mutable_position_m()->set_x(row * 4.0 - 2.0);
        sphere->mutable_position_m()->set_y(3.3);
        sphere->mutable_position_m()->set_z(k * 3.0);
        sphere->mutable_shape()->mutable_sphere()->set_radius_m(0.25);
        sphere->set_interest(1.0);
        (*sphere->mutable_tags())["shiny"] = 1.0;
      }
    }
  }
  for (int i = 0; i < characters; ++i) {
    pb::AddCharacterRequest& add = adds.emplace_back();
    add.set_world_id(world);
    add.set_character_id("walker-" + std::to_string(i));
    add.set_preset("looks-around");
    add.mutable_body()->mutable_position_m()->set_x((i / kPerLane) * 4.0);
    add.mutable_body()->mutable_position_m()->set_z((i % kPerLane) * 2.0);
    add.mutable_body()->mutable_velocity_m_s()->set_z(1.2);
  }
}

// The largest differences between compact frames decoded and full frames of the same tick.
struct Verification {
  std::uint64_t frames = 0, mismatches = 0;  // mismatches: ids, enums, look_seq, lists
  double angle_error_deg = 0.0, position_error_m = 0.0;
  void compare(const pb::CharacterFrame& full, const pb::CharacterFrame& decoded) {
    ++frames;
    const auto angle = [&](double a, double b) {
      angle_error_deg = std::max(angle_error_deg, std::abs(a - b));
    };
    angle(full.left_eye().yaw_deg(), decoded.left_eye().yaw_deg());
    angle(full.left_eye().pitch_deg(), decoded.left_eye().pitch_deg());
    angle(full.right_eye().yaw_deg(), decoded.right_eye().yaw_deg());
    angle(full.right_eye().pitch_deg(), decoded.right_eye().pitch_deg());
    angle(full.head().yaw_deg(), decoded.head().yaw_deg());
    angle(full.head().pitch_deg(), decoded.head().pitch_deg());
    angle(full.shoulder_yaw_deg(), decoded.shoulder_yaw_deg());
    const auto position = [&](const pb::Vec3& a, const pb::Vec3& b) {
      position_error_m = std::max({position_error_m, std::abs(a.x() - b.x()),
                                   std::abs(a.y() - b.y()), std::abs(a.z() - b.z())});
    };
    position(full.fixation_m(), decoded.fixation_m());
    position(full.focus().point_m(), decoded.focus().point_m());
    const bool same =
        full.character_id() == decoded.character_id() && full.look_seq() == decoded.look_seq() &&
        full.focus().kind() == decoded.focus().kind() &&
        full.focus().object_id() == decoded.focus().object_id() &&
        full.focus().character_id() == decoded.focus().character_id() &&
        full.focus().part() == decoded.focus().part() && full.source() == decoded.source() &&
        full.look() == decoded.look() && full.phase() == decoded.phase() &&
        full.looking_at() == decoded.looking_at() && full.eye_contact() == decoded.eye_contact() &&
        full.looked_at_by_size() == decoded.looked_at_by_size() &&
        full.collisions_size() == decoded.collisions_size();
    if (!same) ++mismatches;
  }
};

}  // namespace load_bench
