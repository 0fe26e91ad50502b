// columns_walk: the paper's walk between two rows of columns (its Figures 5 and 6), driven
// the way a game client drives gazecast. It creates a REALTIME world with the columns, adds
// two walkers in lanes of their own, one per preset ("looks-around" and "looks-ahead"),
// pushes their body poses every tick over StreamSnapshots as they walk, watches the stream,
// and prints one line a second of what each looked at during that second, and at the end how
// close the world's characters came to each other. They walk up and down the
// rows, turning at each end. With --token it joins an existing world instead (such as the
// server's start-up columns world) and only adds its walkers, which is how the demo drives
// the viewer. With --admin-token, a world that already exists is joined with that token.
// If the stream breaks it exits with an error and leaves the world, for a restart to join.
//
//   columns_walk --server 127.0.0.1:50051 [--seconds 20] [--admin-token T]
//   columns_walk --world columns --token demo --seconds 3600

#include <gazecast/client/client.hpp>

#include <CLI/CLI.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <thread>

namespace ex = gazecast::client;
namespace pb = gazecast::v1;

namespace {

constexpr double kWalkSpeed_m_s = 1.2;
constexpr double kRowLength_m = 25.0;
const char* const kPresets[] = {"looks-around", "looks-ahead"};

// Two rows of eight columns, 4 m apart, one gold column with a gold sphere on top.
pb::PushSnapshotRequest columns(const std::string& world) {
  pb::PushSnapshotRequest snapshot;
  snapshot.set_world_id(world);
  snapshot.set_kind(pb::SNAPSHOT_KIND_FULL);
  for (const double x : {2.0, -2.0}) {
    for (int i = 1; i <= 8; ++i) {
      auto* o = snapshot.add_objects();
      const bool gold = x > 0 && i == 5;
      o->set_id(gold ? "gold-column"
                     : std::string(x > 0 ? "col-left-" : "col-right-") + std::to_string(i));
      *o->mutable_position_m() = ex::vec(x, 1.5, 3.0 * i);
      *o->mutable_shape()->mutable_box()->mutable_half_extents_m() = ex::vec(0.25, 1.5, 0.25);
      o->set_occluder(true);
      o->set_interest(gold ? 0.9 : 0.3);
    }
  }
  auto* sphere = snapshot.add_objects();
  sphere->set_id("gold-sphere");
  *sphere->mutable_position_m() = ex::vec(2.0, 3.3, 15.0);
  sphere->mutable_shape()->mutable_sphere()->set_radius_m(0.25);
  sphere->set_interest(1.0);
  (*sphere->mutable_tags())["shiny"] = 1.0;
  return snapshot;
}

// Each walker its own lane, a metre either side of the middle one (where the server's start-up
// walker goes): people in a corridor keep apart, and nobody walks through anybody.
double walkerX(int i) { return i == 0 ? -1.0 : 1.0; }

// Up the row along +Z, then back down, and again.
pb::BodyPose walkingPose(int i, double t_s) {
  const double along = std::fmod(kWalkSpeed_m_s * t_s, 2.0 * kRowLength_m);
  const bool back = along > kRowLength_m;
  pb::BodyPose body;
  *body.mutable_position_m() = ex::vec(walkerX(i), 0.0, back ? 2.0 * kRowLength_m - along : along);
  body.set_heading_deg(back ? 180.0 : 0.0);
  *body.mutable_velocity_m_s() = ex::vec(0.0, 0.0, back ? -kWalkSpeed_m_s : kWalkSpeed_m_s);
  return body;
}

// Seconds each character spent on each focus within the current second.
using Tally = std::map<std::string, std::map<std::string, int>>;

// How close the world's characters come: the nearest two bodies now, and the nearest two
// lanes (walkers keep their x), for the closing line.
struct Spacing {
  double closest_m = INFINITY, closest_lanes_m = INFINITY;
  std::string pair;
  void measure(const pb::GetWorldResponse& world) {
    const auto& c = world.characters();
    for (int i = 0; i < c.size(); ++i) {
      for (int j = i + 1; j < c.size(); ++j) {
        const auto &a = c[i].body().position_m(), &b = c[j].body().position_m();
        const double d = std::hypot(a.x() - b.x(), a.z() - b.z());
        closest_lanes_m = std::min(closest_lanes_m, std::abs(a.x() - b.x()));
        if (d < closest_m) {
          closest_m = d;
          pair = c[i].character_id() + " and " + c[j].character_id();
        }
      }
    }
  }
};

void printSecond(int second, const Tally& tally, double tick_hz) {
  std::printf("t=%3ds", second);
  for (const auto& [character, foci] : tally) {
    std::printf(" | %s:", character.c_str());
    for (const auto& [focus, ticks] : foci)
      std::printf(" %s %.1fs", focus.c_str(), ticks / tick_hz);
  }
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::string server = "127.0.0.1:50051", world = "columns-walk", admin_token, token;
  double seconds = kRowLength_m / kWalkSpeed_m_s;
  CLI::App cli{"columns_walk: two walkers between the columns, one line a second"};
  cli.add_option("--server", server, "HOST:PORT of gazecast-server")->capture_default_str();
  cli.add_option("--world", world, "id of the world to create")->capture_default_str();
  cli.add_option("--seconds", seconds, "how long to walk")->check(CLI::Range(1.0, 86400.0));
  cli.add_option("--admin-token", admin_token, "the server's admin token, if it has one");
  cli.add_option("--token", token, "join the existing --world with this token instead");
  CLI11_PARSE(cli, argc, argv);

  ex::Client client(server);
  try {
    double tick_hz = 0.0;
    if (token.empty()) {
      pb::CreateWorldRequest create;
      create.set_world_id(world);
      create.set_seed(7);
      create.set_clock(pb::CLOCK_MODE_REALTIME);
      client.useWorld(world, admin_token);
      pb::CreateWorldResponse created;
      const grpc::Status status =
          client.tryCall(&pb::Gazecast::Stub::CreateWorld, create, &created);
      if (status.error_code() == grpc::ALREADY_EXISTS && !admin_token.empty()) {
        // A replica restored the world from its checkpoint, or an earlier run left it (a
        // restarted driver): walk in it again, with the admin token.
        token = admin_token;
        std::cerr << "columns_walk: world '" << world << "' exists; joining it\n";
      } else if (!status.ok()) {
        throw std::runtime_error("CreateWorld: " + status.error_message());
      } else {
        tick_hz = created.world().tick_hz();
        client.useWorld(world, created.access_token());
        client.call("PushSnapshot", &pb::Gazecast::Stub::PushSnapshot, columns(world));
      }
    }
    if (!token.empty()) {
      client.useWorld(world, token);
      pb::GetWorldRequest get;
      get.set_world_id(world);
      tick_hz = client.call("GetWorld", &pb::Gazecast::Stub::GetWorld, get).world().tick_hz();
    }
    for (int i = 0; i < 2; ++i) {
      pb::AddCharacterRequest add;
      add.set_world_id(world);
      add.set_character_id(kPresets[i]);
      add.set_preset(kPresets[i]);
      *add.mutable_body() = walkingPose(i, 0.0);
      pb::AddCharacterResponse added;
      const grpc::Status status = client.stub().AddCharacter(client.context().get(), add, &added);
      // Joining a world an earlier run left its walkers in: take them over.
      const bool taken_over = !token.empty() && status.error_code() == grpc::ALREADY_EXISTS;
      if (!status.ok() && !taken_over) {
        throw std::runtime_error("AddCharacter: " + status.error_message());
      }
    }

    // The game loop's side: a body pose for each walker every tick, on one open stream.
    std::atomic<bool> walking{true};
    std::thread poses([&] {
      auto context = client.context(std::chrono::seconds(static_cast<long>(seconds) + 30));
      pb::StreamSnapshotsResponse summary;
      auto writer = client.stub().StreamSnapshots(context.get(), &summary);
      const auto start = std::chrono::steady_clock::now();
      const auto period = std::chrono::duration<double>(1.0 / tick_hz);
      for (long n = 1; walking; ++n) {
        std::this_thread::sleep_until(
            start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(n * period));
        pb::StreamSnapshotsRequest message;
        auto* snapshot = message.mutable_snapshot();
        snapshot->set_world_id(world);
        const double t_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        for (int i = 0; i < 2; ++i) {
          auto* pose = snapshot->add_bodies();
          pose->set_character_id(kPresets[i]);
          *pose->mutable_body() = walkingPose(i, t_s);
        }
        if (!writer->Write(message)) break;
      }
      writer->WritesDone();
      const grpc::Status status = writer->Finish();
      if (!status.ok())
        std::cerr << "columns_walk: StreamSnapshots: " << status.error_message() << "\n";
    });

    // The viewer's side: every tick's frames, tallied into one line a second.
    pb::WatchRequest watch;
    watch.set_world_id(world);
    auto context = client.context(std::chrono::seconds(static_cast<long>(seconds) + 30));
    auto reader = client.stub().Watch(context.get(), watch);
    pb::WatchResponse message;
    Tally tally;
    Spacing spacing;
    int second = -1;
    double first_t_s = -1.0;
    bool walked_all = false;
    while (reader->Read(&message)) {
      const double t_s = message.tick().t_s();
      if (first_t_s < 0.0) first_t_s = t_s;
      const int now = static_cast<int>(t_s - first_t_s);
      if (now != second) {
        if (second >= 0) printSecond(second, tally, tick_hz);
        pb::GetWorldRequest get;
        get.set_world_id(world);
        get.set_include_state(true);
        spacing.measure(client.call("GetWorld", &pb::Gazecast::Stub::GetWorld, get));
        tally.clear();
        second = now;
        walked_all = now >= seconds;
        if (walked_all) break;
      }
      for (const auto& f : message.tick().frames()) {
        tally[f.character_id()][ex::focusName(f.focus())] +=
            1 + static_cast<int>(message.skipped_ticks());
      }
    }
    walking = false;
    context->TryCancel();
    const grpc::Status watched = reader->Finish();
    poses.join();
    if (!walked_all) {
      // The stream broke (its replica went away, say): leave the world as it is, for a
      // restarted driver to join.
      throw std::runtime_error("Watch ended: " + watched.error_message() + " (code " +
                               std::to_string(watched.error_code()) + ")");
    }
    std::printf("closest: %.2f m (%s), lanes %.2f m apart at least\n", spacing.closest_m,
                spacing.pair.c_str(), spacing.closest_lanes_m);
    if (token.empty()) {
      pb::DeleteWorldRequest remove;
      remove.set_world_id(world);
      client.call("DeleteWorld", &pb::Gazecast::Stub::DeleteWorld, remove);
    } else {
      for (const char* walker : kPresets) {
        pb::RemoveCharacterRequest remove;
        remove.set_world_id(world);
        remove.set_character_id(walker);
        client.call("RemoveCharacter", &pb::Gazecast::Stub::RemoveCharacter, remove);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "columns_walk: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
