// Immediate, Monitor and Purge over the service: outcomes, the lock between clients.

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

}  // namespace
}  // namespace gazecast
