// gazecast-server as a process: flags, profile presets from files, and SIGTERM with open
// requests and streams (each ends with its terminal event and a status; the process exits 0).

#include "checkpoint.hpp"
#include "gazecast/v1/service.grpc.pb.h"
#include "grpc/reflection/v1/reflection.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"

#include <google/protobuf/descriptor.pb.h>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

extern char** environ;

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;

// A gazecast-server child process whose stdout is read line by line.
class ServerProcess {
 public:
  explicit ServerProcess(std::vector<std::string> args) {
    int pipe_fds[2];
    EXPECT_EQ(pipe(pipe_fds), 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
    args.insert(args.begin(), GAZECAST_SERVER_BINARY);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    EXPECT_EQ(posix_spawn(&pid_, GAZECAST_SERVER_BINARY, &actions, nullptr, argv.data(), environ),
              0);
    posix_spawn_file_actions_destroy(&actions);
    close(pipe_fds[1]);
    out_ = fdopen(pipe_fds[0], "r");
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (out_ != nullptr) fclose(out_);
  }
  // The next stdout line (blocking), or "" at end of file.
  std::string line() {
    char buffer[4096];
    return fgets(buffer, sizeof buffer, out_) != nullptr ? std::string(buffer) : std::string();
  }
  std::string waitFor(const std::string& event) {
    for (std::string l = line(); !l.empty(); l = line()) {
      if (l.find("\"event\":\"" + event + "\"") != std::string::npos) return l;
    }
    return {};
  }
  void killNow() {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  int terminate() {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
};

int portOf(const std::string& listening_line) {
  std::smatch m;
  if (!std::regex_search(listening_line, m, std::regex("\"port\":([0-9]+)"))) return 0;
  return std::stoi(m[1]);
}

std::unique_ptr<grpc::ClientContext> with(const std::string& token) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->AddMetadata("authorization", "Bearer " + token);
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  return context;
}

TEST(ServerProcessTest, SigtermEndsRequestsAndStreamsThenExitsCleanly) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("gazecast-profiles-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "starer.json") << R"({"gaze_mean_s": 4.5, "p_look_around": 0.05})";

  // A deadline far longer than the test: the server must not wait it out once every call
  // is answered, even though this client's connection stays open.
  ServerProcess server({"--listen", "127.0.0.1:0", "--world-token", "tok", "--world-stepped",
                        "--profiles-dir", dir.string(), "--shutdown-deadline-ms", "600000"});
  const std::string created = server.waitFor("world_created");
  ASSERT_NE(created.find("\"access_token\":\"tok\""), std::string::npos) << created;
  const int port = portOf(server.waitFor("listening"));
  ASSERT_GT(port, 0);
  auto stub = pb::Gazecast::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));

  // A preset from the profiles directory.
  pb::AddCharacterRequest add;
  add.set_world_id("columns");
  add.set_character_id("starer");
  add.set_preset("starer");
  pb::AddCharacterResponse added;
  ASSERT_TRUE(stub->AddCharacter(with("tok").get(), add, &added).ok());
  pb::UpdateProfileRequest read_back;
  read_back.set_world_id("columns");
  read_back.set_character_id("starer");
  pb::UpdateProfileResponse profile;
  ASSERT_TRUE(stub->UpdateProfile(with("tok").get(), read_back, &profile).ok());
  EXPECT_EQ(profile.profile().gaze_mean_s(), 4.5);
  EXPECT_EQ(profile.profile().p_look_around(), 0.05);

  // An open monitor and an open stream.
  pb::StepRequest step;
  step.set_world_id("columns");
  step.set_ticks(2);
  pb::StepResponse stepped;
  ASSERT_TRUE(stub->Step(with("tok").get(), step, &stepped).ok());
  pb::MonitorRequest monitor;
  monitor.set_world_id("columns");
  monitor.set_character_id("walker");
  monitor.set_request_id("m1");
  monitor.set_requester("director");
  monitor.mutable_target()->set_object_id("gold-sphere");
  pb::MonitorResponse monitored;
  ASSERT_TRUE(stub->Monitor(with("tok").get(), monitor, &monitored).ok());
  ASSERT_EQ(monitored.outcome().outcome(), pb::OUTCOME_ACCEPTED);
  pb::WatchRequest watch;
  watch.set_world_id("columns");
  watch.add_requesters("director");
  auto context = with("tok");
  auto reader = stub->Watch(context.get(), watch);
  pb::WatchResponse message;
  ASSERT_TRUE(reader->Read(&message));  // the current state: registered

  const auto sigterm_at = std::chrono::steady_clock::now();
  const int exit_code = server.terminate();
  EXPECT_LT(std::chrono::steady_clock::now() - sigterm_at, std::chrono::seconds(60))
      << "the server waited out its shutdown deadline";
  bool cancelled = false;
  while (reader->Read(&message)) {
    for (const auto& e : message.tick().events()) {
      cancelled = cancelled || (e.request_id() == "m1" && e.event() == pb::EVENT_KIND_CANCELLED &&
                                e.reason() == pb::REASON_SHUTDOWN);
    }
  }
  const grpc::Status status = reader->Finish();
  EXPECT_TRUE(cancelled);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(exit_code, 0);
  std::filesystem::remove_all(dir);
}

std::unique_ptr<pb::Gazecast::Stub> stubAt(int port) {
  return pb::Gazecast::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
}

// On the start-up columns world: short looks, and a live monitor on the gold sphere.
void shortLooksAndAMonitor(pb::Gazecast::Stub& stub) {
  pb::UpdateProfileRequest profile;
  profile.set_world_id("columns");
  profile.set_character_id("walker");
  profile.mutable_profile()->set_gaze_mean_s(0.4);
  profile.mutable_profile()->set_gaze_sd_s(0.1);
  pb::UpdateProfileResponse updated;
  ASSERT_TRUE(stub.UpdateProfile(with("tok").get(), profile, &updated).ok());
  pb::MonitorRequest monitor;
  monitor.set_world_id("columns");
  monitor.set_character_id("walker");
  monitor.set_request_id("m1");
  monitor.set_requester("nav");
  monitor.mutable_target()->set_object_id("gold-sphere");
  monitor.set_interval_s(0.3);
  pb::MonitorResponse monitored;
  ASSERT_TRUE(stub.Monitor(with("tok").get(), monitor, &monitored).ok());
  ASSERT_EQ(monitored.outcome().outcome(), pb::OUTCOME_ACCEPTED);
}

pb::StepResponse stepFrames(pb::Gazecast::Stub& stub, std::uint32_t ticks) {
  pb::StepRequest step;
  step.set_world_id("columns");
  step.set_ticks(ticks);
  step.set_return_frames(true);
  pb::StepResponse stepped;
  const grpc::Status status = stub.Step(with("tok").get(), step, &stepped);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return stepped;
}

std::filesystem::path freshDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("gazecast-" + name + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

// SIGTERM with --checkpoint-dir keeps the world: restarted on the same directory it computes
// ticks 100-199 byte for byte like an uninterrupted twin, its token works, and its monitor
// (accepted before the restart) keeps looking.
TEST(ServerProcessTest, SigtermAndRestartOnTheCheckpointDirectoryLosesNothing) {
  const auto dir = freshDir("process-checkpoints");
  const std::vector<std::string> args = {"--listen", "127.0.0.1:0", "--world-token", "tok",
                                         "--world-stepped"};
  std::vector<std::string> with_dir = args;
  with_dir.insert(with_dir.end(), {"--checkpoint-dir", dir.string()});
  {
    ServerProcess first(with_dir);
    auto stub = stubAt(portOf(first.waitFor("listening")));
    shortLooksAndAMonitor(*stub);
    stepFrames(*stub, 100);
    EXPECT_EQ(first.terminate(), 0);
  }
  ServerProcess restarted(with_dir);
  ServerProcess twin(args);
  auto restored = stubAt(portOf(restarted.waitFor("listening")));
  auto uninterrupted = stubAt(portOf(twin.waitFor("listening")));
  shortLooksAndAMonitor(*uninterrupted);
  stepFrames(*uninterrupted, 100);
  const pb::StepResponse expected = stepFrames(*uninterrupted, 100);
  const pb::StepResponse got = stepFrames(*restored, 100);
  ASSERT_EQ(got.ticks_size(), 100);
  EXPECT_EQ(got.ticks(0).tick(), 100);
  bool monitor_looked = false;
  for (int i = 0; i < got.ticks_size(); ++i) {
    ASSERT_EQ(got.ticks(i).SerializeAsString(), expected.ticks(i).SerializeAsString())
        << "tick " << got.ticks(i).tick();
    for (const auto& e : got.ticks(i).events()) {
      monitor_looked |= e.request_id() == "m1" && e.event() == pb::EVENT_KIND_STARTED;
    }
  }
  EXPECT_TRUE(monitor_looked);
  std::filesystem::remove_all(dir);
}

// After SIGKILL a REALTIME world comes back from its last checkpoint: no older than the
// checkpoint interval (with a tick of timer slack) at the moment of the kill.
TEST(ServerProcessTest, SigkillLosesAtMostTheCheckpointInterval) {
  const auto dir = freshDir("process-sigkill");
  const std::vector<std::string> args = {
      "--listen",         "127.0.0.1:0", "--world-token",           "tok",
      "--checkpoint-dir", dir.string(),  "--checkpoint-interval-s", "0.25"};
  std::int64_t before_kill = 0;
  {
    ServerProcess first(args);
    auto stub = stubAt(portOf(first.waitFor("listening")));
    pb::GetWorldRequest get;
    get.set_world_id("columns");
    pb::GetWorldResponse got;
    // Let it run past a few checkpoints; the world's own clock says when (polled gently, so
    // the tests running beside this one keep their share of the machine).
    for (;;) {
      ASSERT_TRUE(stub->GetWorld(with("tok").get(), get, &got).ok());
      if (got.world().next_tick() >= 90) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    before_kill = got.world().next_tick();
    first.killNow();
  }
  // The checkpoint on disk is at most one interval (15 ticks at 60 Hz, plus a tick of timer
  // slack) older than the kill, which came after before_kill.
  std::ifstream file(dir / "columns.gzcw", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  auto checkpoint = service::decodeCheckpoint(bytes);
  ASSERT_TRUE(std::holds_alternative<service::Checkpoint>(checkpoint));
  auto saved = World::restore(std::get<service::Checkpoint>(checkpoint).world);
  ASSERT_TRUE(std::holds_alternative<World>(saved));
  const std::int64_t saved_tick = std::get<World>(saved).nextTick();
  EXPECT_GE(saved_tick, before_kill - 15 - 1)
      << "checkpoint at tick " << saved_tick << ", killed after tick " << before_kill;
  ServerProcess restarted(args);
  auto stub = stubAt(portOf(restarted.waitFor("listening")));
  pb::GetWorldRequest get;
  get.set_world_id("columns");
  pb::GetWorldResponse got;
  ASSERT_TRUE(stub->GetWorld(with("tok").get(), get, &got).ok());
  EXPECT_GE(got.world().next_tick(), saved_tick);  // it came back from there and runs on
  std::filesystem::remove_all(dir);
}

// Server reflection lists the service, so generic gRPC tools can call it.
TEST(ServerProcessTest, ReflectionListsTheService) {
  ServerProcess server({"--listen", "127.0.0.1:0", "--no-world"});
  const int port = portOf(server.waitFor("listening"));
  ASSERT_GT(port, 0);
  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  auto stream = reflection->ServerReflectionInfo(&context);
  grpc::reflection::v1alpha::ServerReflectionRequest request;
  request.set_list_services("");
  ASSERT_TRUE(stream->Write(request));
  stream->WritesDone();
  grpc::reflection::v1alpha::ServerReflectionResponse response;
  ASSERT_TRUE(stream->Read(&response));
  std::vector<std::string> names;
  for (const auto& service : response.list_services_response().service())
    names.push_back(service.name());
  EXPECT_NE(std::find(names.begin(), names.end(), "gazecast.v1.Gazecast"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "grpc.health.v1.Health"), names.end());
  while (stream->Read(&response)) {
  }
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_EQ(server.terminate(), 0);
}

// grpc.reflection.v1 too: the service listed, and its files (with their dependencies) by
// symbol, so tools that speak only v1 can build calls.
TEST(ServerProcessTest, ReflectionV1ListsAndDescribesTheService) {
  namespace rv1 = grpc::reflection::v1;
  ServerProcess server({"--listen", "127.0.0.1:0", "--no-world"});
  const int port = portOf(server.waitFor("listening"));
  ASSERT_GT(port, 0);
  auto reflection = rv1::ServerReflection::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  auto stream = reflection->ServerReflectionInfo(&context);
  rv1::ServerReflectionRequest list;
  list.set_list_services("");
  ASSERT_TRUE(stream->Write(list));
  rv1::ServerReflectionResponse response;
  ASSERT_TRUE(stream->Read(&response));
  std::vector<std::string> names;
  for (const auto& service : response.list_services_response().service())
    names.push_back(service.name());
  EXPECT_NE(std::find(names.begin(), names.end(), "gazecast.v1.Gazecast"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "grpc.reflection.v1.ServerReflection"),
            names.end());
  rv1::ServerReflectionRequest symbol;
  symbol.set_file_containing_symbol("gazecast.v1.Gazecast");
  ASSERT_TRUE(stream->Write(symbol));
  ASSERT_TRUE(stream->Read(&response));
  std::vector<std::string> files;
  for (const auto& bytes : response.file_descriptor_response().file_descriptor_proto()) {
    google::protobuf::FileDescriptorProto file;
    ASSERT_TRUE(file.ParseFromString(bytes));
    files.push_back(file.name());
  }
  EXPECT_EQ(files,
            (std::vector<std::string>{"gazecast/v1/types.proto", "gazecast/v1/service.proto"}));
  rv1::ServerReflectionRequest unknown;
  unknown.set_file_containing_symbol("no.such.Service");
  ASSERT_TRUE(stream->Write(unknown));
  ASSERT_TRUE(stream->Read(&response));
  EXPECT_EQ(response.error_response().error_code(), static_cast<int>(grpc::StatusCode::NOT_FOUND));
  stream->WritesDone();
  while (stream->Read(&response)) {
  }
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_EQ(server.terminate(), 0);
}

// A flag given twice takes the last value, as after an image's ENTRYPOINT defaults
// (`podman run gazecast-server --listen 127.0.0.1:7000`).
TEST(ServerProcessTest, AFlagGivenTwiceTakesTheLastValue) {
  ServerProcess server({"--listen", "0.0.0.0:1", "--metrics-listen", "127.0.0.1:1", "--no-world",
                        "--listen", "127.0.0.1:0", "--metrics-listen", ""});
  const std::string listening = server.waitFor("listening");
  ASSERT_FALSE(listening.empty()) << "the server did not start";
  EXPECT_NE(listening.find("127.0.0.1"), std::string::npos) << listening;
  const int port = portOf(listening);
  ASSERT_GT(port, 1);
  auto channel =
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials());
  EXPECT_TRUE(
      channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(10)));
  EXPECT_EQ(server.terminate(), 0);
}

TEST(ServerProcessTest, BadFlagsAndFilesAreRefused) {
  ServerProcess bad_profile({"--listen", "127.0.0.1:0", "--profiles-dir", "/nonexistent-dir"});
  EXPECT_EQ(bad_profile.terminate() == 0, false);
}

}  // namespace
}  // namespace gazecast
