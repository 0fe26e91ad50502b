// Shutdown: every live request CANCELLED, every stream a status, quickly.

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

}  // namespace
}  // namespace gazecast
