// Worlds that survive a restart and move between replicas (issue 10): a checkpointed or
// exported world carries on exactly where it was, token, live monitor and all.

#include "checkpoint.hpp"
#include "service_fixture.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using grpc::StatusCode;
using testing::numbered;
using testing::sphere;

std::unique_ptr<grpc::ClientContext> as(const std::string& token) {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!token.empty()) context->AddMetadata("authorization", "Bearer " + token);
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  return context;
}

// One in-process server and a stub, with the calls these tests make.
class Replica {
 public:
  explicit Replica(const std::string& checkpoint_dir = {}, int threads = 2) {
    service::ServerOptions options;
    options.listen = "127.0.0.1:0";
    options.threads = threads;
    options.service.checkpoints.dir = checkpoint_dir;
    options.service.checkpoints.interval_s = 0.05;
    server_ = std::make_unique<service::Server>(options);
    // As gazecast-server does: the checkpoints come back before the port opens.
    EXPECT_FALSE(server_->start([this](service::GazecastService& service) {
      port_when_restored_ = server_->port();
      restored_ = service.registry().restoreAll();
      return std::optional<std::string>{};
    }));
    stub_ = pb::Gazecast::NewStub(grpc::CreateChannel(
        "127.0.0.1:" + std::to_string(server_->port()), grpc::InsecureChannelCredentials()));
  }
  ~Replica() { server_->shutdown(); }

  // A new STEPPED world; its token.
  std::string steppedWorld(const std::string& id, std::uint64_t seed) {
    pb::CreateWorldRequest create;
    create.set_world_id(id);
    create.set_seed(seed);
    create.set_clock(pb::CLOCK_MODE_STEPPED);
    pb::CreateWorldResponse created;
    EXPECT_TRUE(stub_->CreateWorld(as("").get(), create, &created).ok());
    return created.access_token();
  }

  // A STEPPED world with a walker, a ball and a live monitor on it; its token.
  std::string walkerWorld(const std::string& id) {
    const std::string token = steppedWorld(id, 3);
    pb::PushSnapshotRequest snapshot;
    snapshot.set_world_id(id);
    convert::toProto(sphere("ball", {1, 1.5, 6}), snapshot.add_objects());
    pb::PushSnapshotResponse pushed;
    EXPECT_TRUE(stub_->PushSnapshot(as(token).get(), snapshot, &pushed).ok());
    pb::AddCharacterRequest add;
    add.set_world_id(id);
    add.set_character_id("walker");
    add.set_preset("looks-around");
    add.mutable_body()->mutable_velocity_m_s()->set_z(0.5);
    add.mutable_profile()->set_gaze_mean_s(0.4);  // short looks: the monitor looks often
    add.mutable_profile()->set_gaze_sd_s(0.1);
    add.mutable_profile()->set_glance_mean_s(0.2);
    add.mutable_profile()->set_glance_sd_s(0.05);
    pb::AddCharacterResponse added;
    EXPECT_TRUE(stub_->AddCharacter(as(token).get(), add, &added).ok());
    pb::MonitorRequest monitor;
    monitor.set_world_id(id);
    monitor.set_character_id("walker");
    monitor.set_request_id("m1");
    monitor.set_requester("nav");
    monitor.mutable_target()->set_object_id("ball");
    monitor.set_interval_s(0.5);
    pb::MonitorResponse monitored;
    EXPECT_TRUE(stub_->Monitor(as(token).get(), monitor, &monitored).ok());
    return token;
  }

  // A STEPPED world of 150 walkers among 60 balls, enough for a tick to spread over the
  // server's threads; its token.
  std::string crowdWorld(const std::string& id) {
    const std::string token = steppedWorld(id, 5);
    pb::PushSnapshotRequest snapshot;
    snapshot.set_world_id(id);
    for (int i = 0; i < 60; ++i) {
      ObjectState ball = sphere(numbered("ball", i), {i % 10 * 2.0, 1.5, i / 10 * 2.0 + 4});
      ball.velocity_m_s = {i % 3 * 0.5 - 0.5, 0, 0};
      convert::toProto(ball, snapshot.add_objects());
    }
    pb::PushSnapshotResponse pushed;
    EXPECT_TRUE(stub_->PushSnapshot(as(token).get(), snapshot, &pushed).ok());
    for (int i = 0; i < 150; ++i) {
      pb::AddCharacterRequest add;
      add.set_world_id(id);
      add.set_character_id(numbered("c", i));
      add.set_preset(i % 2 == 0 ? "looks-around" : "");
      convert::toProto(Vec3{i % 15 * 1.5, 0, i / 15 * 1.5},
                       add.mutable_body()->mutable_position_m());
      add.mutable_body()->mutable_velocity_m_s()->set_z(i % 4 * 0.3);
      pb::AddCharacterResponse added;
      EXPECT_TRUE(stub_->AddCharacter(as(token).get(), add, &added).ok());
    }
    return token;
  }

  pb::StepResponse step(const std::string& id, const std::string& token, std::uint32_t ticks) {
    pb::StepRequest request;
    request.set_world_id(id);
    request.set_ticks(ticks);
    request.set_return_frames(true);
    pb::StepResponse response;
    const grpc::Status status = stub_->Step(as(token).get(), request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response;
  }

  service::Server& server() { return *server_; }
  pb::Gazecast::Stub& stub() { return *stub_; }
  const std::vector<std::string>& restored() const { return restored_; }
  /// The port when the checkpoints were restored: 0, no call could arrive yet.
  int portWhenRestored() const { return port_when_restored_; }

 private:
  std::unique_ptr<service::Server> server_;
  std::unique_ptr<pb::Gazecast::Stub> stub_;
  std::vector<std::string> restored_;
  int port_when_restored_ = -1;
};

// Ticks as bytes, and whether the monitor m1 looked (STARTED) among them.
std::string bytesOf(const pb::StepResponse& r, bool* monitor_looked) {
  std::string out;
  for (const auto& t : r.ticks()) {
    out += t.SerializeAsString();
    for (const auto& e : t.events()) {
      if (e.request_id() == "m1" && e.event() == pb::EVENT_KIND_STARTED) *monitor_looked = true;
    }
  }
  return out;
}

std::filesystem::path freshDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("gazecast-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// ExportWorld on one replica, ImportWorld on another: the import carries on byte for byte
// like the original, with the same token and its live monitor.
TEST(CheckpointTest, AnExportedWorldCarriesOnIdenticallyWhereItIsImported) {
  Replica from, to;
  const std::string token = from.walkerWorld("w");
  from.step("w", token, 100);
  pb::ExportWorldRequest request;
  request.set_world_id("w");
  pb::ExportWorldResponse exported;
  ASSERT_TRUE(from.stub().ExportWorld(as(token).get(), request, &exported).ok());
  EXPECT_EQ(exported.world().next_tick(), 100);
  pb::ImportWorldRequest import;
  import.set_checkpoint(exported.checkpoint());
  pb::ImportWorldResponse imported;
  ASSERT_TRUE(to.stub().ImportWorld(as("").get(), import, &imported).ok());
  EXPECT_EQ(imported.access_token(), token);
  EXPECT_EQ(imported.world().next_tick(), 100);
  bool looked_here = false, looked_there = false;
  const std::string original = bytesOf(from.step("w", token, 100), &looked_here);
  const std::string moved = bytesOf(to.step("w", token, 100), &looked_there);
  EXPECT_EQ(original.size(), moved.size());
  EXPECT_TRUE(original == moved) << "ticks 100-199 differ";
  EXPECT_TRUE(looked_here);
  EXPECT_TRUE(looked_there);  // the monitor accepted before the move keeps looking
  // A second import of the same world is refused; so are bytes that are not a checkpoint.
  EXPECT_EQ(to.stub().ImportWorld(as("").get(), import, &imported).error_code(),
            StatusCode::ALREADY_EXISTS);
  import.set_checkpoint("GZCK garbage");
  const grpc::Status garbage = to.stub().ImportWorld(as("").get(), import, &imported);
  EXPECT_EQ(garbage.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(garbage.error_message().find("checkpoint:"), std::string::npos);
}

// The server's --threads spread each tick's characters over its threads: a crowd steps the
// same, byte for byte, on one thread and on three.
TEST(CheckpointTest, ACrowdStepsTheSameOnOneThreadAndOnThree) {
  Replica one({}, 1), three({}, 3);
  const std::string token_one = one.crowdWorld("crowd");
  const std::string token_three = three.crowdWorld("crowd");
  bool unused = false;
  for (int round = 0; round < 3; ++round) {
    const std::string on_one = bytesOf(one.step("crowd", token_one, 40), &unused);
    const std::string on_three = bytesOf(three.step("crowd", token_three, 40), &unused);
    EXPECT_GT(on_one.size(), 150u * 40u * 20u);  // every character's frame in every tick
    ASSERT_TRUE(on_one == on_three) << "ticks " << round * 40 << "-" << round * 40 + 39;
  }
}

// --checkpoint-dir: a graceful stop keeps the world (nothing cancelled); a server started on
// the same directory brings it back, and it computes ticks 100-199 like an uninterrupted twin.
TEST(CheckpointTest, AWorldSurvivesARestartOnItsCheckpointDirectory) {
  const auto dir = freshDir("restart");
  std::string token;
  {
    Replica first(dir.string());
    token = first.walkerWorld("w");
    first.step("w", token, 100);
    pb::WatchRequest watch;
    watch.set_world_id("w");
    watch.add_requesters("nav");
    auto context = as(token);
    auto reader = first.stub().Watch(context.get(), watch);
    pb::WatchResponse message;
    ASSERT_TRUE(reader->Read(&message));
    first.server().shutdown();
    bool cancelled = false;
    while (reader->Read(&message)) {
      for (const auto& e : message.tick().events())
        cancelled |= e.event() == pb::EVENT_KIND_CANCELLED;
    }
    EXPECT_EQ(reader->Finish().error_code(), StatusCode::UNAVAILABLE);
    EXPECT_FALSE(cancelled);  // the monitor lives on in the checkpoint
  }
  ASSERT_TRUE(std::filesystem::exists(dir / "w.gzcw"));
  // A file that is not a checkpoint is refused with its name; the world still restores.
  std::ofstream(dir / "broken.gzcw") << "not a checkpoint";
  Replica second(dir.string());
  // Restored before the port opened: a CreateWorld of the same id cannot race the restore.
  EXPECT_EQ(second.portWhenRestored(), 0);
  ASSERT_EQ(second.restored().size(), 2u);
  EXPECT_NE(second.restored()[0].find("broken.gzcw' refused: not a gazecast checkpoint"),
            std::string::npos)
      << second.restored()[0];
  EXPECT_NE(second.restored()[1].find("world 'w' restored"), std::string::npos);
  Replica twin;
  const std::string twin_token = twin.walkerWorld("w");
  twin.step("w", twin_token, 100);
  bool looked_twin = false, looked_restored = false;
  const std::string expected = bytesOf(twin.step("w", twin_token, 100), &looked_twin);
  const std::string restored = bytesOf(second.step("w", token, 100), &looked_restored);
  EXPECT_TRUE(expected == restored) << "ticks 100-199 differ from the uninterrupted twin's";
  EXPECT_TRUE(looked_restored);
  // Deleting the world deletes its checkpoint: it does not come back at the next start.
  pb::DeleteWorldRequest remove;
  remove.set_world_id("w");
  pb::DeleteWorldResponse removed;
  ASSERT_TRUE(second.stub().DeleteWorld(as(token).get(), remove, &removed).ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "w.gzcw"));
  std::filesystem::remove_all(dir);
}

// Checkpoint files: the envelope refuses what is not one of its own, and writes atomically.
TEST(CheckpointTest, EnvelopeIsCheckedAndWrittenAtomically) {
  const service::Checkpoint c{"w", "token", service::ClockMode::kStepped, "world bytes"};
  const std::string bytes = service::encodeCheckpoint(c);
  auto back = service::decodeCheckpoint(bytes);
  ASSERT_TRUE(std::holds_alternative<service::Checkpoint>(back));
  EXPECT_EQ(std::get<service::Checkpoint>(back).token, "token");
  std::string flipped = bytes;
  flipped[10] = static_cast<char>(flipped[10] ^ 1);
  EXPECT_EQ(std::get<std::string>(service::decodeCheckpoint(flipped)),
            "checkpoint fails its checksum");
  EXPECT_EQ(std::get<std::string>(service::decodeCheckpoint("GZCK")), "not a gazecast checkpoint");
  const auto dir = freshDir("atomic");
  EXPECT_FALSE(service::writeAtomically(dir / "w.gzcw", bytes));
  EXPECT_FALSE(std::filesystem::exists(dir / "w.gzcw.tmp"));
  EXPECT_EQ(std::filesystem::file_size(dir / "w.gzcw"), bytes.size());
  EXPECT_TRUE(service::writeAtomically(dir / "missing" / "w.gzcw", bytes).has_value());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gazecast
