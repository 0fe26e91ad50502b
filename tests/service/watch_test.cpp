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

// R15 exactly (issue 10): the events of calls made after the last tick (a monitor's
// ACCEPTED, a Purge's MONITOR_REMOVED, a live immediate's ACCEPTED) reach the watchers when
// the world is deleted before its next tick, followed by the CANCELLED of what was live.
TEST_F(ServiceTest, EventsOfCallsBeforeDeleteWorldAreDelivered) {
  const std::string t = createWorld("w");
  ASSERT_TRUE(pushObjects("w", t, {sphere("ball", {1, 1.6, 5})}).ok());
  ASSERT_TRUE(addCharacter("w", t, "c").ok());
  step("w", t, 1, false);
  pb::WatchRequest request;
  request.set_world_id("w");
  request.add_requesters("nav");
  auto context = with(t);
  auto reader = stub_->Watch(context.get(), request);
  pb::WatchResponse message;
  ASSERT_TRUE(reader->Read(&message));  // the current state

  pb::MonitorRequest monitor;
  monitor.set_world_id("w");
  monitor.set_character_id("c");
  monitor.set_request_id("m1");
  monitor.set_requester("nav");
  *monitor.mutable_target() = objectTarget("ball");
  pb::MonitorResponse monitored;
  ASSERT_TRUE(stub_->Monitor(with(t).get(), monitor, &monitored).ok());
  pb::PurgeRequest purge;
  purge.set_world_id("w");
  purge.set_character_id("c");
  purge.set_request_id("m1");
  pb::PurgeResponse purged;
  ASSERT_TRUE(stub_->Purge(with(t).get(), purge, &purged).ok());
  EXPECT_EQ(purged.removed(), 1u);
  EXPECT_EQ(immediate("w", t, "c", "i1", objectTarget("ball"), "nav").outcome(),
            pb::OUTCOME_ACCEPTED);
  pb::DeleteWorldRequest remove;
  remove.set_world_id("w");
  pb::DeleteWorldResponse removed;
  ASSERT_TRUE(stub_->DeleteWorld(with(t).get(), remove, &removed).ok());

  std::vector<std::pair<std::string, pb::EventKind>> got;
  while (reader->Read(&message)) {
    for (const auto& e : message.tick().events()) got.emplace_back(e.request_id(), e.event());
  }
  EXPECT_EQ(reader->Finish().error_code(), StatusCode::NOT_FOUND);
  const std::vector<std::pair<std::string, pb::EventKind>> want = {
      {"m1", pb::EVENT_KIND_ACCEPTED},
      {"m1", pb::EVENT_KIND_MONITOR_REMOVED},
      {"i1", pb::EVENT_KIND_ACCEPTED},
      {"i1", pb::EVENT_KIND_CANCELLED}};
  EXPECT_EQ(got, want);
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

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using testing::ServiceTest;

// A watcher more than max_backlog (20 here) events behind is ended only when its client has
// taken no message for stall_s (2 s here): a client that reads slowly keeps its stream and
// gets every event; one that stopped reading is ended, and its call cancelled.
class WatchBacklogTest : public ServiceTest {
 protected:
  void configure(service::ServerOptions& options) override {
    options.service.watch.max_backlog = 20;
    options.service.watch.stall_s = 2.0;
    metrics_ = options.service.metrics;
  }
  std::shared_ptr<service::Metrics> metrics_;
};

TEST_F(WatchBacklogTest, ASlowReaderKeepsItsStreamAndAStoppedOneIsEnded) {
  const std::string t = createWorld("w");
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(addCharacter("w", t, "c" + std::to_string(i), "", Vec3{2.0 * i, 0.0, 0.0}).ok());
  }
  step("w", t, 1, false);
  // The slow and the stopped reader each on a connection that takes 4 KB ahead of its reads.
  grpc::ChannelArguments small_window;
  small_window.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 4096);
  small_window.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  const auto channel = [&] {
    return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(server_->port()),
                                     grpc::InsecureChannelCredentials(), small_window);
  };
  const auto slow_channel = channel(), stopped_channel = channel();
  auto slow_stub = pb::Gazecast::NewStub(slow_channel);
  auto stopped_stub = pb::Gazecast::NewStub(stopped_channel);
  pb::WatchRequest request;
  request.set_world_id("w");
  request.add_requesters("nav");
  auto contexts = std::array{with(t), with(t), with(t)};
  for (auto& c : contexts)
    c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto fast = stub_->Watch(contexts[0].get(), request);
  auto slow = slow_stub->Watch(contexts[1].get(), request);
  auto stopped = stopped_stub->Watch(contexts[2].get(), request);

  std::size_t fast_events = 0, slow_events = 0;
  std::int64_t fast_tick = 0, slow_tick = 0;
  std::uint64_t slow_skipped = 0;
  pb::WatchResponse m;
  constexpr int kTicks = 200;
  for (int tick = 1; tick <= kTicks; ++tick) {
    // A new look each tick, one of the six characters in turn: STARTED, ARRIVED, ENDED...
    immediate("w", t, "c" + std::to_string(tick % 6), "look-" + std::to_string(tick),
              locationTarget(2.0 * (tick % 6) + (tick % 2 ? 3.0 : -3.0), 1.6, 4.0), "nav");
    step("w", t, 1, false);
    ASSERT_TRUE(fast->Read(&m));
    fast_events += m.tick().events_size();
    fast_tick = m.tick().tick();
    if (tick % 10 == 0) {  // reading, slowly: some 10 ticks' events wait each time
      ASSERT_TRUE(slow->Read(&m)) << "the slow reader was ended at tick " << tick << ": "
                                  << slow->Finish().error_message();
      slow_events += m.tick().events_size();
      slow_skipped += m.skipped_ticks();
      slow_tick = m.tick().tick();
    }
  }
  // The fast reader's last message (it reads one behind the steps), then the slow reader
  // catches up: every event the fast one had, none dropped.
  ASSERT_TRUE(fast->Read(&m));
  fast_events += m.tick().events_size();
  fast_tick = m.tick().tick();
  while (slow_tick < fast_tick) {
    ASSERT_TRUE(slow->Read(&m)) << slow->Finish().error_message();
    slow_events += m.tick().events_size();
    slow_skipped += m.skipped_ticks();
    slow_tick = m.tick().tick();
  }
  EXPECT_GT(slow_skipped, 0u);  // it was behind: frames skipped (latest-wins)
  EXPECT_EQ(slow_events, fast_events);
  EXPECT_GT(fast_events, 3u * 20u);  // far more than max_backlog came while it was behind
  EXPECT_LE(metrics_->watchers_stalled.load(), 1u);  // the stopped one, on a slow machine

  // The stopped reader, 2 s and more without taking a message with its backlog over 20:
  // the next tick ends it.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  step("w", t, 1, false);
  ASSERT_TRUE(fast->Read(&m));
  while (stopped->Read(&m)) {
  }
  EXPECT_FALSE(stopped->Finish().ok());
  EXPECT_EQ(metrics_->watchers_stalled.load(), 1u);
  // The slow one goes on.
  ASSERT_TRUE(slow->Read(&m));
}

}  // namespace
}  // namespace gazecast
