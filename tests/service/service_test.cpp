// Service tests: a real server in-process on port 0, real stubs over loopback.

#include "convert.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "server.hpp"

#include "grpc/health/v1/health.grpc.pb.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>

#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using grpc::StatusCode;

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    service::ServerOptions options;
    options.listen = "127.0.0.1:0";
    options.metrics_listen = "127.0.0.1:0";
    options.service.max_event_backlog = 200;
    server_ = std::make_unique<service::Server>(options);
    ASSERT_FALSE(server_->start());
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(server_->port()),
                                   grpc::InsecureChannelCredentials());
    stub_ = pb::Gazecast::NewStub(channel_);
  }
  void TearDown() override { server_->shutdown(); }

  static std::unique_ptr<grpc::ClientContext> with(const std::string& token) {
    auto context = std::make_unique<grpc::ClientContext>();
    if (!token.empty()) context->AddMetadata("authorization", "Bearer " + token);
    context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    return context;
  }

  std::string createWorld(const std::string& id, pb::ClockMode clock = pb::CLOCK_MODE_STEPPED,
                          std::uint64_t seed = 7) {
    pb::CreateWorldRequest request;
    request.set_world_id(id);
    request.set_seed(seed);
    request.set_clock(clock);
    pb::CreateWorldResponse response;
    const auto status = stub_->CreateWorld(with("").get(), request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response.access_token();
  }

  grpc::Status addCharacter(const std::string& world, const std::string& token,
                            const std::string& id, const std::string& preset = "") {
    pb::AddCharacterRequest request;
    request.set_world_id(world);
    request.set_character_id(id);
    request.set_preset(preset);
    pb::AddCharacterResponse response;
    return stub_->AddCharacter(with(token).get(), request, &response);
  }

  grpc::Status pushObjects(const std::string& world, const std::string& token,
                           const std::vector<ObjectState>& objects) {
    pb::PushSnapshotRequest request;
    request.set_world_id(world);
    request.set_kind(pb::SNAPSHOT_KIND_DELTA);
    for (const auto& o : objects) convert::toProto(o, request.add_objects());
    pb::PushSnapshotResponse response;
    return stub_->PushSnapshot(with(token).get(), request, &response);
  }

  pb::RequestOutcome immediate(const std::string& world, const std::string& token,
                               const std::string& character, const std::string& id,
                               const pb::Target& target, const std::string& requester = "test",
                               bool keep_head_still = false, grpc::Status* status_out = nullptr) {
    pb::ImmediateRequest request;
    request.set_world_id(world);
    request.set_character_id(character);
    request.set_request_id(id);
    request.set_requester(requester);
    *request.mutable_target() = target;
    request.set_keep_head_still(keep_head_still);
    pb::ImmediateResponse response;
    const auto status = stub_->Immediate(with(token).get(), request, &response);
    if (status_out != nullptr) *status_out = status;
    return response.outcome();
  }

  pb::StepResponse step(const std::string& world, const std::string& token, std::uint32_t ticks,
                        bool frames = true) {
    pb::StepRequest request;
    request.set_world_id(world);
    request.set_ticks(ticks);
    request.set_return_frames(frames);
    pb::StepResponse response;
    const auto status = stub_->Step(with(token).get(), request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response;
  }

  static pb::Target objectTarget(const std::string& id) {
    pb::Target t;
    t.set_object_id(id);
    return t;
  }
  static pb::Target locationTarget(double x, double y, double z) {
    pb::Target t;
    t.mutable_location_m()->set_x(x);
    t.mutable_location_m()->set_y(y);
    t.mutable_location_m()->set_z(z);
    return t;
  }

  std::unique_ptr<service::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<pb::Gazecast::Stub> stub_;
};

ObjectState sphere(std::string id, Vec3 p, double r = 0.2) {
  ObjectState o;
  o.id = std::move(id);
  o.position_m = p;
  o.shape = Sphere{r};
  return o;
}

TEST_F(ServiceTest, WorldsAndTokenIsolation) {
  const std::string a = createWorld("a"), b = createWorld("b");
  ASSERT_FALSE(a.empty());
  ASSERT_NE(a, b);
  pb::GetWorldRequest get;
  get.set_world_id("a");
  pb::GetWorldResponse got;
  EXPECT_TRUE(stub_->GetWorld(with(a).get(), get, &got).ok());
  EXPECT_EQ(got.world().world_id(), "a");
  EXPECT_EQ(got.world().clock(), pb::CLOCK_MODE_STEPPED);
  EXPECT_EQ(stub_->GetWorld(with(b).get(), get, &got).error_code(), StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(stub_->GetWorld(with("").get(), get, &got).error_code(), StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(addCharacter("a", b, "intruder").error_code(), StatusCode::PERMISSION_DENIED);
  get.set_world_id("nowhere");
  EXPECT_EQ(stub_->GetWorld(with(a).get(), get, &got).error_code(), StatusCode::NOT_FOUND);

  pb::ListWorldsResponse list;
  ASSERT_TRUE(stub_->ListWorlds(with(a).get(), pb::ListWorldsRequest(), &list).ok());
  ASSERT_EQ(list.worlds_size(), 1);
  EXPECT_EQ(list.worlds(0).world_id(), "a");

  pb::CreateWorldRequest again;
  again.set_world_id("a");
  pb::CreateWorldResponse created;
  EXPECT_EQ(stub_->CreateWorld(with("").get(), again, &created).error_code(),
            StatusCode::ALREADY_EXISTS);
  again.set_world_id("bad id!");
  EXPECT_EQ(stub_->CreateWorld(with("").get(), again, &created).error_code(),
            StatusCode::INVALID_ARGUMENT);
  again.set_world_id("fast");
  again.set_tick_hz(5000);
  EXPECT_EQ(stub_->CreateWorld(with("").get(), again, &created).error_code(),
            StatusCode::INVALID_ARGUMENT);

  pb::DeleteWorldRequest del;
  del.set_world_id("a");
  pb::DeleteWorldResponse deleted;
  EXPECT_EQ(stub_->DeleteWorld(with(b).get(), del, &deleted).error_code(),
            StatusCode::PERMISSION_DENIED);
  EXPECT_TRUE(stub_->DeleteWorld(with(a).get(), del, &deleted).ok());
  get.set_world_id("a");
  EXPECT_EQ(stub_->GetWorld(with(a).get(), get, &got).error_code(), StatusCode::NOT_FOUND);
}

TEST_F(ServiceTest, CharactersAreValidated) {
  const std::string t = createWorld("w");
  EXPECT_TRUE(addCharacter("w", t, "c", "looks-ahead").ok());
  EXPECT_EQ(addCharacter("w", t, "c").error_code(), StatusCode::ALREADY_EXISTS);
  const auto bad_preset = addCharacter("w", t, "d", "looks-sideways");
  EXPECT_EQ(bad_preset.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(bad_preset.error_message().find("looks-sideways"), std::string::npos);

  pb::AddCharacterRequest request;
  request.set_world_id("w");
  request.set_character_id("e");
  request.mutable_profile()->set_p_look_around(2.0);
  pb::AddCharacterResponse response;
  auto status = stub_->AddCharacter(with(t).get(), request, &response);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("p_look_around"), std::string::npos);
  request.clear_profile();
  request.mutable_body()->set_heading_deg(std::nan(""));
  status = stub_->AddCharacter(with(t).get(), request, &response);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("heading_deg"), std::string::npos);

  pb::UpdateProfileRequest update;
  update.set_world_id("w");
  update.set_character_id("c");
  update.mutable_profile()->set_gaze_mean_s(2.5);
  pb::UpdateProfileResponse updated;
  ASSERT_TRUE(stub_->UpdateProfile(with(t).get(), update, &updated).ok());
  EXPECT_EQ(updated.profile().gaze_mean_s(), 2.5);
  EXPECT_EQ(updated.profile().p_look_around(), 0.15);  // still looks-ahead otherwise

  pb::RemoveCharacterRequest remove;
  remove.set_world_id("w");
  remove.set_character_id("nobody");
  pb::RemoveCharacterResponse removed;
  EXPECT_EQ(stub_->RemoveCharacter(with(t).get(), remove, &removed).error_code(),
            StatusCode::NOT_FOUND);
}

// The routing key, when sent, must name the world of the call: else a router hashing on it
// would have sent the call to another world's replica.
TEST_F(ServiceTest, RoutingKeyMustMatchTheWorld) {
  const std::string t = createWorld("w");
  pb::GetWorldRequest get;
  get.set_world_id("w");
  pb::GetWorldResponse got;
  auto routed = with(t);
  routed->AddMetadata("x-gazecast-world", "w");
  EXPECT_TRUE(stub_->GetWorld(routed.get(), get, &got).ok());
  auto misrouted = with(t);
  misrouted->AddMetadata("x-gazecast-world", "v");
  const auto status = stub_->GetWorld(misrouted.get(), get, &got);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("'v' names another world than world_id 'w'"),
            std::string::npos)
      << status.error_message();
  pb::CreateWorldRequest create;
  create.set_world_id("x");
  pb::CreateWorldResponse created;
  auto create_context = with("");
  create_context->AddMetadata("x-gazecast-world", "y");
  EXPECT_EQ(stub_->CreateWorld(create_context.get(), create, &created).error_code(),
            StatusCode::INVALID_ARGUMENT);
}

// Watchers of the same characters share one serialisation of a tick's frames for them.
TEST(TickDataTest, FramesOfASetAreSerialisedOnceAndShared) {
  service::TickData tick;
  for (const char* id : {"ann", "bob", "cy"}) tick.frames.add_frames()->set_character_id(id);
  const std::set<std::string> pair{"cy", "ann"};
  const auto first = tick.framesOf(pair);
  const auto again = tick.framesOf({"ann", "cy"});
  EXPECT_EQ(first.wire.get(), again.wire.get());  // the same bytes, not a copy
  EXPECT_EQ(first.count, 2u);
  pb::WorldTick decoded;
  ASSERT_TRUE(decoded.ParseFromString(*first.wire));
  ASSERT_EQ(decoded.frames_size(), 2);
  EXPECT_EQ(decoded.frames(0).character_id(), "ann");  // in character order
  EXPECT_EQ(decoded.frames(1).character_id(), "cy");
  const auto other = tick.framesOf({"bob"});
  EXPECT_NE(other.wire.get(), first.wire.get());
  EXPECT_EQ(other.count, 1u);
  // Ids that would run together without a separator are different sets.
  tick.frames.add_frames()->set_character_id("a");
  tick.frames.add_frames()->set_character_id("bc");
  EXPECT_NE(tick.framesOf({"a", "bc"}).wire.get(), tick.framesOf({"ab", "c"}).wire.get());
}

// GetWorld with include_state: what a viewer draws, objects and characters as they are now.
TEST_F(ServiceTest, GetWorldReturnsStateOnRequest) {
  const std::string t = createWorld("w");
  ASSERT_TRUE(pushObjects("w", t, {sphere("ball", {0.0, 1.5, 4.0}, 0.3)}).ok());
  pb::AddCharacterRequest add;
  add.set_world_id("w");
  add.set_character_id("c");
  add.set_preset("looks-ahead");
  add.mutable_body()->mutable_position_m()->set_x(1.0);
  add.mutable_body()->set_heading_deg(30.0);
  add.add_aware_of("ball");
  pb::AddCharacterResponse added;
  ASSERT_TRUE(stub_->AddCharacter(with(t).get(), add, &added).ok());

  pb::GetWorldRequest get;
  get.set_world_id("w");
  pb::GetWorldResponse got;
  ASSERT_TRUE(stub_->GetWorld(with(t).get(), get, &got).ok());
  EXPECT_EQ(got.objects_size(), 0);  // not asked for
  EXPECT_EQ(got.characters_size(), 0);
  get.set_include_state(true);
  ASSERT_TRUE(stub_->GetWorld(with(t).get(), get, &got).ok());
  ASSERT_EQ(got.objects_size(), 1);
  EXPECT_EQ(got.objects(0).id(), "ball");
  EXPECT_EQ(got.objects(0).position_m().z(), 4.0);
  EXPECT_EQ(got.objects(0).shape().sphere().radius_m(), 0.3);
  ASSERT_EQ(got.characters_size(), 1);
  const auto& c = got.characters(0);
  EXPECT_EQ(c.character_id(), "c");
  EXPECT_EQ(c.body().position_m().x(), 1.0);
  EXPECT_EQ(c.body().heading_deg(), 30.0);
  EXPECT_EQ(c.profile().p_look_around(), 0.15);  // the looks-ahead preset
  ASSERT_EQ(c.aware_of_size(), 1);
  EXPECT_EQ(c.aware_of(0), "ball");
}

// R3 and R9 through the service: the reply says at once what happened.
TEST_F(ServiceTest, ImmediateOutcomes) {
  const std::string t = createWorld("w");
  ObjectState wall;
  wall.id = "wall";
  wall.position_m = {0, 1.5, 3};
  wall.shape = Box{{2, 2, 0.1}};
  wall.occluder = true;
  ASSERT_TRUE(
      pushObjects("w", t, {sphere("ball", {3.5, 1.6, 5}), sphere("hidden", {0, 1.5, 6}), wall})
          .ok());
  for (const char* c : {"c1", "c2", "c3", "c4", "c5"}) ASSERT_TRUE(addCharacter("w", t, c).ok());
  step("w", t, 1, false);

  auto accepted = immediate("w", t, "c1", "i1", objectTarget("ball"), "alice");
  EXPECT_EQ(accepted.outcome(), pb::OUTCOME_ACCEPTED);
  EXPECT_EQ(accepted.request_id(), "i1");
  auto busy = immediate("w", t, "c1", "i2", objectTarget("ball"), "bob");
  EXPECT_EQ(busy.outcome(), pb::OUTCOME_LOCK_BUSY);
  EXPECT_EQ(busy.holder_request_id(), "i1");
  EXPECT_EQ(busy.holder_requester(), "alice");

  EXPECT_EQ(immediate("w", t, "c2", "r", objectTarget("ghost")).reason(),
            pb::REASON_UNKNOWN_OBJECT);
  EXPECT_EQ(immediate("w", t, "c3", "r", locationTarget(0, 1.6, -4)).reason(),
            pb::REASON_TOO_CLOSE);
  EXPECT_EQ(immediate("w", t, "c4", "r", objectTarget("hidden")).reason(), pb::REASON_OCCLUDED);
  EXPECT_EQ(immediate("w", t, "c5", "r", locationTarget(6, 1.6, 0.5), "test", true).reason(),
            pb::REASON_HEAD_MUST_STAY_STILL);

  grpc::Status status;
  immediate("w", t, "nobody", "r", objectTarget("ball"), "test", false, &status);
  EXPECT_EQ(status.error_code(), StatusCode::NOT_FOUND);
  immediate("w", t, "c2", "r", pb::Target(), "test", false, &status);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  immediate("w", t, "c2", "r", locationTarget(0, std::nan(""), 3), "test", false, &status);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  immediate("w", t, "c2", "", objectTarget("ball"), "test", false, &status);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
}

// R3: two clients racing for the same character's immediate channel: one wins, the other
// hears LOCK_BUSY naming the winner.
TEST_F(ServiceTest, LockBusyBetweenRacingClients) {
  const std::string t = createWorld("w");
  ASSERT_TRUE(pushObjects("w", t, {sphere("ball", {1, 1.6, 5})}).ok());
  ASSERT_TRUE(addCharacter("w", t, "c").ok());
  for (int round = 0; round < 5; ++round) {
    const std::string a = "a" + std::to_string(round), b = "b" + std::to_string(round);
    auto channel2 = grpc::CreateCustomChannel(
        "127.0.0.1:" + std::to_string(server_->port()), grpc::InsecureChannelCredentials(), [] {
          grpc::ChannelArguments args;
          args.SetInt("gazecast.test.channel", 2);  // own connection
          return args;
        }());
    auto stub2 = pb::Gazecast::NewStub(channel2);
    std::promise<void> go;
    auto start = go.get_future().share();
    auto first = std::async(std::launch::async, [&] {
      start.wait();
      return immediate("w", t, "c", a, objectTarget("ball"), "alice");
    });
    auto second = std::async(std::launch::async, [&] {
      start.wait();
      pb::ImmediateRequest request;
      request.set_world_id("w");
      request.set_character_id("c");
      request.set_request_id(b);
      request.set_requester("bob");
      *request.mutable_target() = objectTarget("ball");
      pb::ImmediateResponse response;
      EXPECT_TRUE(stub2->Immediate(with(t).get(), request, &response).ok());
      return response.outcome();
    });
    go.set_value();
    const auto x = first.get(), y = second.get();
    const int accepted =
        (x.outcome() == pb::OUTCOME_ACCEPTED) + (y.outcome() == pb::OUTCOME_ACCEPTED);
    ASSERT_EQ(accepted, 1) << "round " << round;
    const auto& loser = x.outcome() == pb::OUTCOME_ACCEPTED ? y : x;
    const auto& winner = x.outcome() == pb::OUTCOME_ACCEPTED ? x : y;
    EXPECT_EQ(loser.outcome(), pb::OUTCOME_LOCK_BUSY);
    EXPECT_EQ(loser.holder_request_id(), winner.request_id());
    step("w", t, 120, false);  // arrive and end, freeing the channel for the next round
  }
}

// Watch: the initial state first, then one message per tick with the events of the
// watched requesters only.
TEST_F(ServiceTest, WatchDeliversFramesAndOnlyItsRequestersEvents) {
  const std::string t = createWorld("w");
  ASSERT_TRUE(pushObjects("w", t, {sphere("ball", {1, 1.6, 5}), sphere("cup", {-1, 1.2, 4})}).ok());
  ASSERT_TRUE(addCharacter("w", t, "c").ok());
  ASSERT_TRUE(addCharacter("w", t, "d").ok());
  step("w", t, 1, false);

  pb::WatchRequest request;
  request.set_world_id("w");
  request.add_character_ids("c");
  request.add_requesters("alice");
  auto context = with(t);
  auto reader = stub_->Watch(context.get(), request);
  pb::WatchResponse message;
  ASSERT_TRUE(reader->Read(&message));
  EXPECT_TRUE(message.initial_state());
  ASSERT_EQ(message.tick().frames_size(), 1);
  EXPECT_EQ(message.tick().frames(0).character_id(), "c");

  immediate("w", t, "c", "mine", objectTarget("ball"), "alice");
  immediate("w", t, "d", "theirs", objectTarget("cup"), "bob");
  step("w", t, 30, false);
  // Step runs the 30 ticks at once: frames are latest-wins, so the watcher may skip some
  // (and says how many), but every event of its requesters arrives.
  bool saw_started = false, saw_accepted = false;
  std::int64_t last_tick = message.tick().tick();
  while (last_tick < 30) {
    ASSERT_TRUE(reader->Read(&message));
    EXPECT_GT(message.tick().tick(), last_tick);
    EXPECT_EQ(message.skipped_ticks(), message.tick().tick() - last_tick - 1);
    last_tick = message.tick().tick();
    ASSERT_EQ(message.tick().frames_size(), 1);
    for (const auto& e : message.tick().events()) {
      EXPECT_EQ(e.requester(), "alice");
      saw_accepted =
          saw_accepted || (e.request_id() == "mine" && e.event() == pb::EVENT_KIND_ACCEPTED);
      saw_started =
          saw_started || (e.request_id() == "mine" && e.event() == pb::EVENT_KIND_STARTED);
    }
  }
  EXPECT_TRUE(saw_accepted);
  EXPECT_TRUE(saw_started);
  context->TryCancel();
}

// A Watch client that goes away is cleaned up on the server.
TEST_F(ServiceTest, VanishedWatcherIsRemoved) {
  const std::string t = createWorld("w");
  ASSERT_TRUE(addCharacter("w", t, "c").ok());
  step("w", t, 1, false);
  {
    pb::WatchRequest request;
    request.set_world_id("w");
    auto context = with(t);
    auto reader = stub_->Watch(context.get(), request);
    pb::WatchResponse message;
    ASSERT_TRUE(reader->Read(&message));
    context->TryCancel();
    while (reader->Read(&message)) {
    }
  }
  pb::GetWorldRequest get;
  get.set_world_id("w");
  pb::GetWorldResponse got;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  do {
    ASSERT_TRUE(stub_->GetWorld(with(t).get(), get, &got).ok());
    if (got.world().watcher_count() == 0) break;
    std::this_thread::yield();
  } while (std::chrono::steady_clock::now() < until);
  EXPECT_EQ(got.world().watcher_count(), 0u);
}

// Shutdown: every open request gets CANCELLED, every stream a status.
TEST_F(ServiceTest, ShutdownCancelsRequestsAndEndsStreams) {
  const std::string t = createWorld("w");
  ASSERT_TRUE(pushObjects("w", t, {sphere("ball", {1, 1.6, 5})}).ok());
  ASSERT_TRUE(addCharacter("w", t, "c").ok());
  step("w", t, 1, false);
  pb::MonitorRequest monitor;
  monitor.set_world_id("w");
  monitor.set_character_id("c");
  monitor.set_request_id("m1");
  monitor.set_requester("alice");
  *monitor.mutable_target() = objectTarget("ball");
  pb::MonitorResponse monitored;
  ASSERT_TRUE(stub_->Monitor(with(t).get(), monitor, &monitored).ok());
  EXPECT_EQ(monitored.outcome().outcome(), pb::OUTCOME_ACCEPTED);

  pb::WatchRequest request;
  request.set_world_id("w");
  request.add_requesters("alice");
  auto context = with(t);
  auto reader = stub_->Watch(context.get(), request);
  pb::WatchResponse message;
  ASSERT_TRUE(reader->Read(&message));  // registered

  // A snapshot stream that waits on its client (one message sent, then idle).
  auto snapshots_context = with(t);
  snapshots_context->AddMetadata("x-gazecast-world", "w");
  pb::StreamSnapshotsResponse summary;
  auto writer = stub_->StreamSnapshots(snapshots_context.get(), &summary);
  pb::StreamSnapshotsRequest one;
  one.mutable_snapshot()->set_world_id("w");
  ASSERT_TRUE(writer->Write(one));

  // A deadline far beyond the test: shutdown must not wait it out once all is answered.
  const auto started = std::chrono::steady_clock::now();
  auto stopping =
      std::async(std::launch::async, [&] { server_->shutdown(std::chrono::seconds(600)); });
  bool cancelled = false;
  while (reader->Read(&message)) {
    for (const auto& e : message.tick().events()) {
      if (e.request_id() == "m1" && e.event() == pb::EVENT_KIND_CANCELLED) {
        cancelled = true;
        EXPECT_EQ(e.reason(), pb::REASON_SHUTDOWN);
      }
    }
  }
  const grpc::Status status = reader->Finish();
  const grpc::Status snapshots_status = writer->Finish();
  stopping.get();
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(60));
  EXPECT_TRUE(cancelled);
  EXPECT_EQ(status.error_code(), StatusCode::UNAVAILABLE);
  EXPECT_EQ(snapshots_status.error_code(), StatusCode::UNAVAILABLE)
      << snapshots_status.error_message();
}

std::string httpGet(int port, const std::string& path) {
  boost::asio::io_context io;
  boost::asio::ip::tcp::socket socket(io);
  socket.connect({boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  const std::string request = "GET " + path + " HTTP/1.1\r\nHost: localhost\r\n\r\n";
  boost::asio::write(socket, boost::asio::buffer(request));
  std::string response;
  boost::system::error_code error;
  char buffer[4096];
  for (;;) {
    const std::size_t n = socket.read_some(boost::asio::buffer(buffer), error);
    response.append(buffer, n);
    if (error) break;
  }
  return response;
}

std::size_t heapInUse() {
  const struct mallinfo2 info = mallinfo2();
  return info.uordblks + info.hblkhd;
}

// A watcher that stops reading costs the server no growing memory (its frames are
// latest-wins), while a watcher that keeps reading on the same world keeps getting ticks.
TEST_F(ServiceTest, SlowWatcherKeepsMemoryFlatWhileFastOneKeepsUp) {
  const std::string t = createWorld("live", pb::CLOCK_MODE_REALTIME);
  for (int i = 0; i < 200; ++i) ASSERT_TRUE(addCharacter("live", t, "c" + std::to_string(i)).ok());
  pb::WatchRequest request;
  request.set_world_id("live");
  auto slow_context = with(t);
  auto slow = stub_->Watch(slow_context.get(), request);
  pb::WatchResponse message;
  ASSERT_TRUE(slow->Read(&message));  // then never reads again

  auto fast_context = with(t);
  auto fast = stub_->Watch(fast_context.get(), request);
  do {  // the world ticks (REALTIME) while the characters join: start once all are in
    ASSERT_TRUE(fast->Read(&message));
  } while (message.tick().frames_size() < 200);
  std::int64_t last = -1, received = 0, first_tick = -1;
  std::size_t heap_mid = 0;
  while (received < 480) {
    ASSERT_TRUE(fast->Read(&message));
    ASSERT_EQ(message.tick().frames_size(), 200);
    if (first_tick < 0) first_tick = message.tick().tick();
    EXPECT_GT(message.tick().tick(), last);
    last = message.tick().tick();
    ++received;
    if (received == 240)
      heap_mid = heapInUse();  // the slow stream's transport window is full by now
  }
  const std::size_t heap_end = heapInUse();
  // Queuing the slow watcher's frames would grow by about 240 ticks x 200 frames x ~200 B.
  EXPECT_LT(heap_end, heap_mid + (4u << 20)) << "heap grew from " << heap_mid << " to " << heap_end;
  // The fast watcher got most ticks (it shares two cores with the world and the slow client).
  EXPECT_GE(received * 2, last - first_tick);
  slow_context->TryCancel();
  fast_context->TryCancel();
}

// Limits: a world's call rate, and its characters.
TEST(ServiceLimitsTest, RequestRateAndCharacterLimits) {
  service::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.service.host.max_requests_per_s = 4;
  options.service.host.max_characters = 2;
  service::Server server(options);
  ASSERT_FALSE(server.start());
  auto stub = pb::Gazecast::NewStub(grpc::CreateChannel(
      "127.0.0.1:" + std::to_string(server.port()), grpc::InsecureChannelCredentials()));
  pb::CreateWorldRequest create;
  create.set_world_id("w");
  create.set_clock(pb::CLOCK_MODE_STEPPED);
  pb::CreateWorldResponse created;
  grpc::ClientContext create_context;
  ASSERT_TRUE(stub->CreateWorld(&create_context, create, &created).ok());
  int exhausted = 0, characters_refused = 0;
  for (int i = 0; i < 12; ++i) {
    grpc::ClientContext context;
    context.AddMetadata("authorization", "Bearer " + created.access_token());
    pb::AddCharacterRequest add;
    add.set_world_id("w");
    add.set_character_id("c" + std::to_string(i));
    pb::AddCharacterResponse added;
    const grpc::Status status = stub->AddCharacter(&context, add, &added);
    if (status.error_code() == StatusCode::RESOURCE_EXHAUSTED) {
      (status.error_message().find("calls per second") != std::string::npos ? exhausted
                                                                            : characters_refused) +=
          1;
    }
  }
  // 12 calls against a burst of 4 and 4 more a second: unless the calls took over a second,
  // at least 4 are refused for rate; of the first 4 admitted, 2 pass the character limit.
  EXPECT_GE(exhausted, 4);
  EXPECT_GE(characters_refused, 1);
  server.shutdown();
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// TLS: with a certificate and key the server speaks only TLS; a client trusting the
// certificate gets through, a plaintext client does not.
TEST(ServiceTlsTest, ServesOverTlsWithTheGivenCertificate) {
  const std::string dir = ::testing::TempDir() + "gazecast-tls-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string cert = dir + "/cert.pem", key = dir + "/key.pem";
  const std::string command =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost "
      "-addext subjectAltName=DNS:localhost -keyout " +
      key + " -out " + cert + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << "openssl could not make a test certificate";
  service::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.tls_cert_file = cert;
  options.tls_key_file = key;
  service::Server server(options);
  ASSERT_FALSE(server.start());
  // An address, not a name: no resolver runs (c-ares leaks a little under LeakSanitizer);
  // the certificate's name is checked through the target-name override.
  const std::string target = "127.0.0.1:" + std::to_string(server.port());
  grpc::ChannelArguments names;
  names.SetSslTargetNameOverride("localhost");

  grpc::SslCredentialsOptions trust;
  trust.pem_root_certs = readAll(cert);
  auto secure =
      pb::Gazecast::NewStub(grpc::CreateCustomChannel(target, grpc::SslCredentials(trust), names));
  pb::CreateWorldRequest create;
  create.set_world_id("tls");
  pb::CreateWorldResponse created;
  grpc::ClientContext secure_context;
  secure_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  EXPECT_TRUE(secure->CreateWorld(&secure_context, create, &created).ok());

  auto plain =
      pb::Gazecast::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
  grpc::ClientContext plain_context;
  plain_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(3));
  create.set_world_id("plain");
  EXPECT_FALSE(plain->CreateWorld(&plain_context, create, &created).ok());
  server.shutdown();
  std::filesystem::remove_all(dir);
}

// Prometheus text metrics over HTTP count ticks, watchers and requests by outcome.
TEST_F(ServiceTest, MetricsCountRequestsAndTicks) {
  const std::string t = createWorld("w");
  ASSERT_TRUE(pushObjects("w", t, {sphere("ball", {1, 1.6, 5})}).ok());
  ASSERT_TRUE(addCharacter("w", t, "c").ok());
  step("w", t, 3, false);
  immediate("w", t, "c", "i1", objectTarget("ball"));
  immediate("w", t, "c", "i2", objectTarget("ball"));
  immediate("w", t, "c", "i3", objectTarget("ghost"));  // lock still held: LOCK_BUSY first
  grpc::Status status;
  immediate("w", t, "c", "", objectTarget("ball"), "test", false, &status);
  ASSERT_GT(server_->metricsPort(), 0);
  const std::string page = httpGet(server_->metricsPort(), "/metrics");
  EXPECT_NE(page.find("HTTP/1.1 200 OK"), std::string::npos);
  EXPECT_NE(page.find("gazecast_ticks_total 3\n"), std::string::npos) << page;
  EXPECT_NE(page.find("gazecast_requests_total{outcome=\"accepted\"} 1\n"), std::string::npos);
  EXPECT_NE(page.find("gazecast_requests_total{outcome=\"lock_busy\"} 2\n"), std::string::npos);
  EXPECT_NE(page.find("gazecast_requests_total{outcome=\"rejected\"} 0\n"), std::string::npos);
  EXPECT_NE(page.find("gazecast_requests_total{outcome=\"invalid\"} 1\n"), std::string::npos);
  EXPECT_NE(page.find("gazecast_worlds 1\n"), std::string::npos);
  EXPECT_NE(httpGet(server_->metricsPort(), "/other").find("404"), std::string::npos);
}

// grpc.health.v1: SERVING while up, NOT_SERVING once draining.
TEST_F(ServiceTest, HealthServingThenNotServingWhileDraining) {
  auto health = grpc::health::v1::Health::NewStub(channel_);
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  ASSERT_TRUE(health->Check(with("").get(), request, &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  server_->drain();
  ASSERT_TRUE(health->Check(with("").get(), request, &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
}

// The fields Immediate and Monitor share, from a scene's request.
template <typename Message>
void fillRequest(const std::string& world, const std::string& character, const Request& request,
                 Message& out) {
  out.set_world_id(world);
  out.set_character_id(character);
  out.set_request_id(request.id);
  out.set_requester(request.requester);
  out.set_glance(convert::toProto(request.glance));
  out.set_min_distance_m(request.min_distance_m);
  out.set_keep_head_still(request.keep_head_still);
  convert::toProto(request.target, out.mutable_target());
}

// STEPPED worlds are reproducible: a shipped scene pushed through the service gives the
// same frames and events as gazecast-sim, tick for tick.
TEST_F(ServiceTest, SteppedWorldMatchesTheSimulator) {
  for (const char* name : {"immediate.json", "monitor.json"}) {
    SCOPED_TRACE(name);
    auto loaded = loadSceneFile(std::string(GAZECAST_SOURCE_DIR) + "/scenes/" + name);
    ASSERT_TRUE(std::holds_alternative<Scene>(loaded));
    const Scene scene = std::get<Scene>(loaded);
    std::vector<StepResult> expected;
    RunOptions options;
    options.warn = [](const std::string&) {};
    ASSERT_FALSE(runScene(scene, options, [&](const StepResult& r) { expected.push_back(r); }));
    expected.pop_back();  // the simulator's closing CANCELLED events (no frames)

    const std::string world = std::string("sim-") + std::to_string(expected.size());
    pb::CreateWorldRequest create;
    create.set_world_id(world);
    create.set_seed(scene.world.seed);
    create.set_tick_hz(scene.world.tick_hz);
    create.set_clock(pb::CLOCK_MODE_STEPPED);
    pb::CreateWorldResponse created;
    ASSERT_TRUE(stub_->CreateWorld(with("").get(), create, &created).ok());
    const std::string t = created.access_token();
    ASSERT_TRUE(pushObjects(world, t, scene.objects).ok());
    for (const auto& c : scene.characters) {
      pb::AddCharacterRequest add;
      add.set_world_id(world);
      add.set_character_id(c.id);
      convert::toProto(c.profile, add.mutable_profile());
      convert::toProto(c.body.position_m, add.mutable_body()->mutable_position_m());
      add.mutable_body()->set_heading_deg(c.body.heading_deg);
      convert::toProto(c.body.velocity_m_s, add.mutable_body()->mutable_velocity_m_s());
      add.mutable_body()->set_eye_height_m(c.body.eye_height_m);
      add.mutable_body()->set_ipd_m(c.body.ipd_m);
      for (const auto& id : c.aware_of) add.add_aware_of(id);
      pb::AddCharacterResponse added;
      ASSERT_TRUE(stub_->AddCharacter(with(t).get(), add, &added).ok());
    }
    std::size_t next_step = 0;
    for (std::size_t n = 0; n < expected.size(); ++n) {
      const double time = static_cast<double>(n) / scene.world.tick_hz;
      while (next_step < scene.script.size() &&
             scene.script[next_step].at_s <= time + kSceneTimeEpsilonS) {
        const ScriptStep& s = scene.script[next_step++];
        if (const auto* i = std::get_if<ScriptStep::Immediate>(&s.action)) {
          pb::ImmediateRequest r;
          fillRequest(world, i->character, i->request, r);
          pb::ImmediateResponse out;
          ASSERT_TRUE(stub_->Immediate(with(t).get(), r, &out).ok());
        } else if (const auto* m = std::get_if<ScriptStep::Monitor>(&s.action)) {
          pb::MonitorRequest r;
          fillRequest(world, m->character, m->request, r);
          r.set_interval_s(m->request.interval_s);
          if (m->request.max_times)
            r.set_max_times(static_cast<std::uint32_t>(*m->request.max_times));
          pb::MonitorResponse out;
          ASSERT_TRUE(stub_->Monitor(with(t).get(), r, &out).ok());
        } else if (const auto* p = std::get_if<ScriptStep::Purge>(&s.action)) {
          pb::PurgeRequest r;
          r.set_world_id(world);
          r.set_character_id(p->character);
          r.set_purger(p->filter.purger);
          if (p->filter.by == PurgeFilter::By::kRequest)
            r.set_request_id(p->filter.name);
          else if (p->filter.by == PurgeFilter::By::kRequester)
            r.set_requester(p->filter.name);
          else
            convert::toProto(p->filter.target, r.mutable_target());
          pb::PurgeResponse out;
          ASSERT_TRUE(stub_->Purge(with(t).get(), r, &out).ok());
        } else if (const auto* o = std::get_if<ScriptStep::SetObject>(&s.action)) {
          ASSERT_TRUE(pushObjects(world, t, {o->object}).ok());
        } else if (const auto* rm = std::get_if<ScriptStep::RemoveObject>(&s.action)) {
          pb::PushSnapshotRequest r;
          r.set_world_id(world);
          r.add_removed_object_ids(rm->id);
          pb::PushSnapshotResponse out;
          ASSERT_TRUE(stub_->PushSnapshot(with(t).get(), r, &out).ok());
        } else {
          FAIL() << "scene step not driven by this test";
        }
      }
      const pb::StepResponse stepped = step(world, t, 1);
      ASSERT_EQ(stepped.ticks_size(), 1);
      const pb::WorldTick& got = stepped.ticks(0);
      const StepResult& want = expected[n];
      ASSERT_EQ(got.tick(), want.tick);
      ASSERT_EQ(got.frames_size(), static_cast<int>(want.frames.size()));
      for (std::size_t i = 0; i < want.frames.size(); ++i) {
        pb::CharacterFrame frame;
        convert::toProto(want.frames[i], &frame);
        ASSERT_EQ(got.frames(static_cast<int>(i)).SerializeAsString(), frame.SerializeAsString())
            << "frame of tick " << n;
      }
      ASSERT_EQ(got.events_size(), static_cast<int>(want.events.size())) << "tick " << n;
      for (std::size_t i = 0; i < want.events.size(); ++i) {
        pb::RequestEvent event;
        convert::toProto(want.events[i], &event);
        ASSERT_EQ(got.events(static_cast<int>(i)).SerializeAsString(), event.SerializeAsString());
      }
    }
  }
}

}  // namespace
}  // namespace gazecast
