// tracking_bench: what people in headsets cost the server (R36). A STEPPED world of N
// characters (load_bench's grid) among 200 objects is stepped tick by tick over gRPC, in one
// of two variants:
//   model:   N characters of the model;
//   tracked: N tracked characters (head only), each a headset sending its pose at --pose-hz
//            (90) through StreamSnapshots: with --streams 1 (the default) as a multi-user VR
//            server relays its users, every pose of a moment in one message on one stream;
//            with --streams N, one stream per headset. The poses due before each tick are
//            written before its Step.
//   empty:   N model characters, and the same messages at the same rate on the same streams,
//            each an empty snapshot: what the transport alone costs (the floor under
//            "tracked").
// Server time per tick is the server's CPU time (user + system, all its threads) over the
// stepped ticks, divided by their number: the server runs in a child process of its own
// (forked before anything of gRPC starts), so none of the clients' work is in it. The variants
// alternate for
// --runs rounds; one JSON line per run, then the medians and their ratio.
//
//   tracking_bench [--characters 100] [--ticks 600] [--pose-hz 90] [--runs 3] [--streams 1]

#include "load_worlds.hpp"
#include "server.hpp"

#include <grpcpp/grpcpp.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace pb = gazecast::v1;

// The CPU time process `pid`'s threads have used, in nanoseconds summed from each thread's
// /proc/PID/task/TID/schedstat (its first field: time on a CPU), finer than /proc/PID/stat's
// clock ticks.
double cpuSecondsOf(pid_t pid) {
  double total = 0.0;
  const std::string tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& task : std::filesystem::directory_iterator(tasks)) {
    std::FILE* f = std::fopen((task.path() / "schedstat").c_str(), "r");
    if (f == nullptr) continue;  // a thread that just ended
    unsigned long long ns = 0;
    if (std::fscanf(f, "%llu", &ns) == 1) total += static_cast<double>(ns) * 1e-9;
    std::fclose(f);
  }
  return total;
}

std::unique_ptr<grpc::ClientContext> authorized(const std::string& token,
                                                const std::string& world) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->AddMetadata("authorization", "Bearer " + token);
  context->AddMetadata("x-gazecast-world", world);
  return context;
}

// A headset at character i's place, its head turning slowly (a new orientation every pose).
void addPose(const pb::AddCharacterRequest& add, double t_s, pb::StreamSnapshotsRequest& message) {
  message.mutable_snapshot()->set_kind(pb::SNAPSHOT_KIND_DELTA);
  auto* pose = message.mutable_snapshot()->add_tracked_poses();
  pose->set_character_id(add.character_id());
  pose->set_t_s(t_s);
  auto* p = pose->mutable_head_position_m();
  p->set_x(add.body().position_m().x());
  p->set_y(1.6);
  p->set_z(add.body().position_m().z());
  const double half_yaw = 0.5 * 0.5 * std::sin(t_s);  // +-0.5 rad
  pose->mutable_head_orientation()->set_y(std::sin(half_yaw));
  pose->mutable_head_orientation()->set_w(std::cos(half_yaw));
}

struct Run {
  double server_us_per_tick = 0.0;
  double wall_us_per_tick = 0.0;
  long poses = 0;
};

enum class Variant { kModel, kTracked, kEmpty };
const char* nameOf(Variant v) {
  return v == Variant::kModel ? "model" : v == Variant::kTracked ? "tracked" : "empty";
}

Run runOnce(pb::Gazecast::Stub& stub, pid_t server, const std::string& world, Variant variant,
            int characters, int ticks, double pose_hz, int streams) {
  const bool tracked = variant == Variant::kTracked;
  const bool streaming = variant != Variant::kModel;
  pb::CreateWorldRequest create;
  create.set_world_id(world);
  create.set_seed(1);
  create.set_clock(pb::CLOCK_MODE_STEPPED);
  pb::CreateWorldResponse created;
  grpc::ClientContext create_context;
  if (!stub.CreateWorld(&create_context, create, &created).ok()) std::exit(1);
  const std::string token = created.access_token();
  pb::PushSnapshotRequest snapshot;
  snapshot.set_world_id(world);
  std::vector<pb::AddCharacterRequest> adds;
  load_bench::gridWorld(world, characters, snapshot, adds);
  pb::PushSnapshotResponse pushed;
  if (!stub.PushSnapshot(authorized(token, world).get(), snapshot, &pushed).ok()) std::exit(1);
  for (auto& add : adds) {
    if (tracked) add.mutable_tracking()->set_head(true);
    pb::AddCharacterResponse added;
    if (!stub.AddCharacter(authorized(token, world).get(), add, &added).ok()) std::exit(1);
  }
  // The streams; headset i writes on stream i % streams.
  struct Stream {
    std::unique_ptr<grpc::ClientContext> context;
    pb::StreamSnapshotsResponse response;
    std::unique_ptr<grpc::ClientWriter<pb::StreamSnapshotsRequest>> writer;
    pb::StreamSnapshotsRequest message;
  };
  std::vector<Stream> headsets(streaming ? static_cast<std::size_t>(streams) : 0);
  for (auto& h : headsets) {
    h.context = authorized(token, world);
    h.writer = stub.StreamSnapshots(h.context.get(), &h.response);
  }
  const auto step = [&] {
    pb::StepRequest request;
    request.set_world_id(world);
    request.set_ticks(1);
    pb::StepResponse response;
    if (!stub.Step(authorized(token, world).get(), request, &response).ok()) std::exit(1);
  };
  for (int i = 0; i < 30; ++i) step();  // past the first sweeps, as the world settles

  const double tick_s = 1.0 / 60.0;
  long poses = 0;
  double next_pose_s = 30 * tick_s;
  const double cpu0 = cpuSecondsOf(server);
  const auto wall0 = std::chrono::steady_clock::now();
  for (int tick = 30; tick < 30 + ticks; ++tick) {
    const double t = tick * tick_s;
    for (; streaming && next_pose_s <= t; next_pose_s += 1.0 / pose_hz) {
      for (std::size_t i = 0; tracked && i < adds.size(); ++i) {
        addPose(adds[i], next_pose_s, headsets[i % headsets.size()].message);
        ++poses;
      }
      for (auto& h : headsets) h.message.mutable_snapshot()->set_kind(pb::SNAPSHOT_KIND_DELTA);
      for (auto& h : headsets) {
        if (!h.writer->Write(h.message)) std::exit(1);
        h.message.Clear();
      }
    }
    step();
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double server_s = cpuSecondsOf(server) - cpu0;
  for (auto& h : headsets) {
    h.writer->WritesDone();
    const grpc::Status status = h.writer->Finish();
    if (!status.ok()) {
      std::fprintf(stderr, "tracking_bench: a pose stream failed: %s\n",
                   status.error_message().c_str());
      std::exit(1);
    }
  }
  pb::DeleteWorldRequest del;
  del.set_world_id(world);
  pb::DeleteWorldResponse deleted;
  (void)stub.DeleteWorld(authorized(token, world).get(), del, &deleted);
  return {server_s / ticks * 1e6, wall_s / ticks * 1e6, poses};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"tracking_bench: server time per tick, tracked characters against model ones"};
  int characters = 100, ticks = 600, runs = 3, streams = 1;
  std::string only;
  double pose_hz = 90.0;
  cli.add_option("--characters", characters)->check(CLI::Range(1, 10000));
  cli.add_option("--ticks", ticks)->check(CLI::Range(10, 100000));
  cli.add_option("--pose-hz", pose_hz)->check(CLI::Range(1.0, 1000.0));
  cli.add_option("--runs", runs)->check(CLI::Range(1, 50));
  cli.add_option("--only", only, "run one variant alone (for a profiler)")
      ->check(CLI::IsMember({"model", "tracked", "empty"}));
  cli.add_option("--streams", streams, "pose streams (1: a relay; the characters: one each)")
      ->check(CLI::Range(1, 10000));
  CLI11_PARSE(cli, argc, argv);

  // The server in a child process; its port comes back through a pipe.
  int ports[2];
  if (pipe(ports) != 0) return 1;
  const pid_t server_pid = fork();
  if (server_pid == 0) {
    gazecast::service::ServerOptions options;
    options.listen = "127.0.0.1:0";
    options.service.host.max_characters = 1000000;
    options.service.host.max_requests_per_s = 0;
    gazecast::service::Server server(options);
    const int port = server.start() ? -1 : server.port();
    if (write(ports[1], &port, sizeof port) != sizeof port) _exit(1);
    for (;;) pause();  // until the parent kills it
  }
  int port = -1;
  if (read(ports[0], &port, sizeof port) != sizeof port || port < 0) {
    std::fprintf(stderr, "tracking_bench: the server did not start\n");
    return 1;
  }
  auto stub = pb::Gazecast::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  std::vector<double> model, tracked, empty;
  for (int r = 0; r < runs; ++r) {
    for (const Variant variant : {Variant::kModel, Variant::kTracked, Variant::kEmpty}) {
      if (!only.empty() && only != nameOf(variant)) continue;
      const Run run = runOnce(*stub, server_pid, "w" + std::to_string(r) + nameOf(variant), variant,
                              characters, ticks, pose_hz, std::min(streams, characters));
      (variant == Variant::kModel     ? model
       : variant == Variant::kTracked ? tracked
                                      : empty)
          .push_back(run.server_us_per_tick);
      std::printf(
          "{\"variant\":\"%s\",\"characters\":%d,\"streams\":%d,\"ticks\":%d,\"poses\":%ld,"
          "\"server_us_per_tick\":%.1f,\"wall_us_per_tick\":%.1f}\n",
          nameOf(variant), characters,
          variant == Variant::kModel ? 0 : std::min(streams, characters), ticks, run.poses,
          run.server_us_per_tick, run.wall_us_per_tick);
    }
  }
  kill(server_pid, SIGKILL);  // the server handles SIGTERM as a request to drain
  waitpid(server_pid, nullptr, 0);
  if (model.empty() || tracked.empty() || empty.empty()) return 0;
  const double m = median(model), t = median(tracked), e = median(empty);
  std::printf(
      "{\"median_model_us_per_tick\":%.1f,\"median_tracked_us_per_tick\":%.1f,"
      "\"median_empty_us_per_tick\":%.1f,\"tracked_over_model\":%.3f,"
      "\"empty_over_model\":%.3f}\n",
      m, t, e, t / m, e / m);
  return 0;
}
