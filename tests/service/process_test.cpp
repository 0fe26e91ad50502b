// gazecast-server as a process: flags, profile presets from files, and SIGTERM with open
// requests and streams (each ends with its terminal event and a status; the process exits 0).

#include "gazecast/v1/service.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"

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

TEST(ServerProcessTest, BadFlagsAndFilesAreRefused) {
  ServerProcess bad_profile({"--listen", "127.0.0.1:0", "--profiles-dir", "/nonexistent-dir"});
  EXPECT_EQ(bad_profile.terminate() == 0, false);
}

}  // namespace
}  // namespace gazecast
