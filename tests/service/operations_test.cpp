// Operations: per-world limits, Prometheus metrics, grpc.health.v1.

#include "service_fixture.hpp"

#include "grpc/health/v1/health.grpc.pb.h"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using grpc::StatusCode;
using testing::httpGet;
using testing::ServiceTest;
using testing::sphere;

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
    add.set_character_id(testing::numbered("c", static_cast<std::size_t>(i)));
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
  // The model's step is timed apart, as a part of the tick's time.
  const auto seconds = [&page](const std::string& name) {
    const std::size_t at = page.find("\n" + name + " ");
    EXPECT_NE(at, std::string::npos) << name;
    return at == std::string::npos ? -1.0 : std::stod(page.substr(at + name.size() + 2));
  };
  const double step_s = seconds("gazecast_step_seconds_total");
  EXPECT_GT(step_s, 0.0);
  EXPECT_LE(step_s, seconds("gazecast_tick_seconds_total"));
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

}  // namespace
}  // namespace gazecast
