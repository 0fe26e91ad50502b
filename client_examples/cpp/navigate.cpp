// navigate: a navigation controller on top of gazecast, the paper's Figure 8 in miniature.
// A character walks to a goal; a barrel stands in its way. The controller reads the
// collision-course objects that every streamed frame carries; on seeing one it sends an
// Immediate request to look at it (a glance) and steps round it, then heads for the goal
// again. The world is STEPPED: the controller pushes the body pose, steps one tick and reads
// the frame, so a run is the same every time.
//
//   navigate --server 127.0.0.1:50051 [--admin-token T]

#include <gazecast/client/client.hpp>

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>

namespace ex = gazecast::client;
namespace pb = gazecast::v1;

namespace {

constexpr double kSpeed_m_s = 1.2;
constexpr double kGoalZ_m = 14.0;
constexpr double kBarrelRadius_m = 0.4;
constexpr double kBodyRadius_m = 0.3;  // the profile's body_radius_m default
constexpr double kSwerveDeg = 35.0;    // heading away from the obstacle while passing it
constexpr double kTurnRateDegS = 120.0;
constexpr double kMargin_m = 0.3;  // sideways clearance kept while passing
const pb::Vec3 kBarrel = ex::vec(0.1, 0.5, 7.0);

double radians(double deg) { return deg * std::numbers::pi / 180.0; }
double degrees(double rad) { return rad * 180.0 / std::numbers::pi; }

// Heading convention of gazecast: yaw about +Y from +Z, positive to the left (+X).
struct Walker {
  double x = 0.0, z = 0.0, heading_deg = 0.0;
  pb::BodyPose pose() const {
    pb::BodyPose body;
    *body.mutable_position_m() = ex::vec(x, 0.0, z);
    body.set_heading_deg(heading_deg);
    *body.mutable_velocity_m_s() = ex::vec(kSpeed_m_s * std::sin(radians(heading_deg)), 0.0,
                                           kSpeed_m_s * std::cos(radians(heading_deg)));
    return body;
  }
  void turnToward(double target_deg, double dt) {
    const double step = kTurnRateDegS * dt;
    heading_deg += std::clamp(target_deg - heading_deg, -step, step);
  }
  void advance(double dt) {
    x += kSpeed_m_s * std::sin(radians(heading_deg)) * dt;
    z += kSpeed_m_s * std::cos(radians(heading_deg)) * dt;
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string server = "127.0.0.1:50051", world = "navigate", admin_token;
  CLI::App cli{"navigate: look at what is on a collision course, then step round it"};
  cli.add_option("--server", server, "HOST:PORT of gazecast-server")->capture_default_str();
  cli.add_option("--world", world, "id of the world to create")->capture_default_str();
  cli.add_option("--admin-token", admin_token, "the server's admin token, if it has one");
  CLI11_PARSE(cli, argc, argv);

  ex::Client client(server);
  try {
    const double dt =
        1.0 / client.createWorld(world, 8, pb::CLOCK_MODE_STEPPED, admin_token).tick_hz();

    pb::PushSnapshotRequest scene;
    scene.set_world_id(world);
    auto* barrel = scene.add_objects();
    barrel->set_id("barrel");
    *barrel->mutable_position_m() = kBarrel;
    barrel->mutable_shape()->mutable_sphere()->set_radius_m(kBarrelRadius_m);
    barrel->set_interest(0.2);
    client.call("PushSnapshot", &pb::Gazecast::Stub::PushSnapshot, scene);

    Walker walker;
    pb::AddCharacterRequest add;
    add.set_world_id(world);
    add.set_character_id("navigator");
    add.set_preset("looks-ahead");
    *add.mutable_body() = walker.pose();
    auto* controllers = add.mutable_controllers();
    controllers->add_controllers()->set_kind(pb::CONTROLLER_KIND_PATH);
    controllers->add_controllers()->set_kind(pb::CONTROLLER_KIND_MOVING);
    client.call("AddCharacter", &pb::Gazecast::Stub::AddCharacter, add);

    std::string avoiding;  // the obstacle being stepped round
    double swerve_deg = 0.0, closest_clearance_m = 1e9, looked_from_s = -1.0, looked_to_s = -1.0;
    bool reached = false;
    for (int tick = 0; tick < 60 * 40 && !reached; ++tick) {
      const double t_s = tick * dt;
      pb::PushSnapshotRequest pose;
      pose.set_world_id(world);
      auto* body = pose.add_bodies();
      body->set_character_id("navigator");
      *body->mutable_body() = walker.pose();
      client.call("PushSnapshot", &pb::Gazecast::Stub::PushSnapshot, pose);

      pb::StepRequest step;
      step.set_world_id(world);
      step.set_ticks(1);
      step.set_return_frames(true);
      const auto stepped = client.call("Step", &pb::Gazecast::Stub::Step, step);
      const pb::WorldTick& frames = stepped.ticks(0);
      for (const auto& e : frames.events()) {
        if (e.requester() != "navigation") continue;
        std::printf("t=%5.2fs  event %s for %s\n", t_s, ex::eventName(e.event()).c_str(),
                    e.request_id().c_str());
      }
      const pb::CharacterFrame& frame = frames.frames(0);
      if (frame.focus().object_id() == "barrel" && frame.phase() == pb::PHASE_FIXATING) {
        if (looked_from_s < 0.0) looked_from_s = t_s;
        looked_to_s = t_s;
      }

      // On a collision course: look at it now (Immediate), and steer away from its side.
      for (const auto& course : frame.collisions()) {
        if (course.object_id() == avoiding) continue;
        avoiding = course.object_id();
        pb::ImmediateRequest look;
        look.set_world_id(world);
        look.set_character_id("navigator");
        look.set_request_id("look-" + avoiding);
        look.set_requester("navigation");
        look.mutable_target()->set_object_id(avoiding);
        look.set_glance(pb::GLANCE_GLANCE);
        const auto answer = client.call("Immediate", &pb::Gazecast::Stub::Immediate, look);
        std::printf("t=%5.2fs  collision course with %s in %.2f s: Immediate %s\n", t_s,
                    avoiding.c_str(), course.ttc_s(),
                    ex::outcomeName(answer.outcome().outcome()).c_str());
        // The obstacle is to the left (+X) of the path: swerve right, and the other way round.
        swerve_deg = kBarrel.x() >= walker.x ? -kSwerveDeg : kSwerveDeg;
        break;
      }
      const double dz_to_barrel = kBarrel.z() - walker.z;
      if (!avoiding.empty() && dz_to_barrel < -0.5) {
        std::printf("t=%5.2fs  passed %s, heading for the goal\n", t_s, avoiding.c_str());
        avoiding.clear();
        swerve_deg = 0.0;
      }
      const double to_goal_deg = degrees(std::atan2(-walker.x, kGoalZ_m - walker.z));
      // Swerve until the body clears the obstacle sideways, then walk straight past it.
      const bool wide_enough =
          std::abs(walker.x - kBarrel.x()) > kBarrelRadius_m + kBodyRadius_m + kMargin_m;
      walker.turnToward(avoiding.empty() ? to_goal_deg : wide_enough ? 0.0 : swerve_deg, dt);
      walker.advance(dt);

      const double clearance = std::hypot(kBarrel.x() - walker.x, kBarrel.z() - walker.z) -
                               kBarrelRadius_m - kBodyRadius_m;
      closest_clearance_m = std::min(closest_clearance_m, clearance);
      reached = std::hypot(walker.x, kGoalZ_m - walker.z) < 0.25;
      if (reached) std::printf("t=%5.2fs  reached the goal\n", t_s);
    }
    if (looked_from_s >= 0.0) {
      std::printf("looked at barrel from t=%.2fs to t=%.2fs\n", looked_from_s, looked_to_s);
    } else {
      std::printf("never looked at barrel\n");
    }
    std::printf("closest approach: %.2f m %s\n", closest_clearance_m,
                closest_clearance_m > 0.0 ? "clear" : "CONTACT");
    pb::DeleteWorldRequest remove;
    remove.set_world_id(world);
    client.call("DeleteWorld", &pb::Gazecast::Stub::DeleteWorld, remove);
    return reached && closest_clearance_m > 0.0 && looked_from_s >= 0.0 ? 0 : 3;
  } catch (const std::exception& e) {
    std::cerr << "navigate: " << e.what() << "\n";
    return 1;
  }
}
