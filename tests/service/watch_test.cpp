// Watch: frames, events of the watched requesters, vanished watchers.

#include "service_fixture.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using grpc::StatusCode;
using testing::ServiceTest;
using testing::sphere;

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

}  // namespace
}  // namespace gazecast
