#pragma once
// The service tests' fixture: a real server in-process on port 0 and a real stub over
// loopback, with short forms of the calls most tests make.

#include "commands.hpp"
#include "convert.hpp"
#include "server.hpp"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gazecast::testing {

namespace pb = ::gazecast::v1;

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    service::ServerOptions options;
    options.listen = "127.0.0.1:0";
    options.metrics_listen = "127.0.0.1:0";
    options.service.watch.max_backlog = 200;
    configure(options);
    server_ = std::make_unique<service::Server>(options);
    ASSERT_FALSE(server_->start());
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(server_->port()),
                                   grpc::InsecureChannelCredentials());
    stub_ = pb::Gazecast::NewStub(channel_);
  }
  void TearDown() override { server_->shutdown(); }
  /// A test's own server options, over the fixture's.
  virtual void configure(service::ServerOptions&) {}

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

  /// At `position` (default the origin), facing +Z.
  grpc::Status addCharacter(const std::string& world, const std::string& token,
                            const std::string& id, const std::string& preset = "",
                            std::optional<Vec3> position = std::nullopt) {
    pb::AddCharacterRequest request;
    request.set_world_id(world);
    request.set_character_id(id);
    request.set_preset(preset);
    if (position) convert::toProto(*position, request.mutable_body()->mutable_position_m());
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

inline ObjectState sphere(std::string id, Vec3 p, double r = 0.2) {
  ObjectState o;
  o.id = std::move(id);
  o.position_m = p;
  o.shape = Sphere{r};
  return o;
}

/// GET `path` from the server's metrics endpoint, the whole HTTP response.
inline std::string httpGet(int port, const std::string& path) {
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

}  // namespace gazecast::testing
