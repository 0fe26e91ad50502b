// The strict contract (issue 10): every field that arrives is checked, and the answer says
// what and where. One test per case.

#include "service_fixture.hpp"

#include "grpc/health/v1/health.grpc.pb.h"

#include <grpcpp/generic/generic_stub.h>

#include <future>

#include <gtest/gtest.h>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using grpc::StatusCode;
using testing::ServiceTest;
using testing::sphere;

bool says(const grpc::Status& status, const std::string& text) {
  return status.error_message().find(text) != std::string::npos;
}

class ContractTest : public ServiceTest {
 protected:
  void SetUp() override {
    ServiceTest::SetUp();
    token_ = createWorld("w");
    ASSERT_TRUE(pushObjects("w", token_, {sphere("ball", {0, 1.5, 5})}).ok());
    ASSERT_TRUE(addCharacter("w", token_, "c").ok());
  }
  grpc::Status immediateWith(const std::function<void(pb::ImmediateRequest&)>& change) {
    pb::ImmediateRequest request;
    request.set_world_id("w");
    request.set_character_id("c");
    request.set_request_id("i1");
    request.set_requester("nav");
    request.mutable_target()->set_object_id("ball");
    change(request);
    pb::ImmediateResponse response;
    return stub_->Immediate(with(token_).get(), request, &response);
  }
  /// Watches `characters` of "w": the status the stream ends with before any message.
  grpc::Status watchRefusal(const std::vector<std::string>& characters) {
    pb::WatchRequest request;
    request.set_world_id("w");
    for (const auto& c : characters) request.add_character_ids(c);
    auto context = with(token_);
    auto reader = stub_->Watch(context.get(), request);
    pb::WatchResponse message;
    EXPECT_FALSE(reader->Read(&message));
    return reader->Finish();
  }
  /// Streams a snapshot adding a cup to "w", then `second`: the status the stream ends with.
  grpc::Status streamCupThen(const pb::StreamSnapshotsRequest& second) {
    auto context = with(token_);
    context->AddMetadata("x-gazecast-world", "w");
    pb::StreamSnapshotsResponse response;
    auto writer = stub_->StreamSnapshots(context.get(), &response);
    pb::StreamSnapshotsRequest cup;
    cup.mutable_snapshot()->set_world_id("w");
    convert::toProto(sphere("cup", {1, 1, 3}), cup.mutable_snapshot()->add_objects());
    EXPECT_TRUE(writer->Write(cup));
    writer->Write(second);
    writer->WritesDone();
    return writer->Finish();
  }
  std::string token_;
};

TEST_F(ContractTest, AGlanceOutsideItsEnumIsRefused) {
  const grpc::Status status =
      immediateWith([](pb::ImmediateRequest& r) { r.set_glance(static_cast<pb::Glance>(99)); });
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(status, "glance: 99 is not a Glance")) << status.error_message();
  EXPECT_TRUE(immediateWith([](pb::ImmediateRequest& r) { r.set_glance(pb::GLANCE_GAZE); }).ok());
}

TEST_F(ContractTest, AClockOutsideItsEnumIsRefused) {
  pb::CreateWorldRequest request;
  request.set_world_id("other");
  request.set_clock(static_cast<pb::ClockMode>(7));
  pb::CreateWorldResponse response;
  const grpc::Status status = stub_->CreateWorld(with("").get(), request, &response);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(status, "clock: 7 is not a ClockMode")) << status.error_message();
}

TEST_F(ContractTest, ASnapshotKindOutsideItsEnumIsRefused) {
  pb::PushSnapshotRequest request;
  request.set_world_id("w");
  request.set_kind(static_cast<pb::SnapshotKind>(9));
  request.add_removed_object_ids("ball");
  pb::PushSnapshotResponse response;
  const grpc::Status status = stub_->PushSnapshot(with(token_).get(), request, &response);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(status, "kind: 9 is not a SnapshotKind")) << status.error_message();
}

TEST_F(ContractTest, IdsAreBoundedAndPlain) {
  const std::string huge(64 * 1024, 'x');
  const grpc::Status long_id =
      immediateWith([&](pb::ImmediateRequest& r) { r.set_request_id(huge); });
  EXPECT_EQ(long_id.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(long_id, "request id")) << long_id.error_message();
  EXPECT_TRUE(says(long_id, "(got 65536 bytes)")) << long_id.error_message();
  const grpc::Status spaced =
      immediateWith([](pb::ImmediateRequest& r) { r.set_requester("two words"); });
  EXPECT_EQ(spaced.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(spaced, "requester 'two words'")) << spaced.error_message();
  EXPECT_EQ(addCharacter("w", token_, std::string(129, 'c')).error_code(),
            StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(addCharacter("w", token_, std::string(128, 'c')).ok());
  EXPECT_EQ(pushObjects("w", token_, {sphere("b\xC3\xA4ll", {0, 1, 4})}).error_code(),
            StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(immediateWith([](pb::ImmediateRequest& r) { r.set_requester("tag:ball"); }).ok());
}

TEST_F(ContractTest, WatchingAnUnknownCharacterIsNotFound) {
  const grpc::Status status = watchRefusal({"c", "nobody"});
  EXPECT_EQ(status.error_code(), StatusCode::NOT_FOUND);
  EXPECT_TRUE(says(status, "character 'nobody' is not in world 'w'")) << status.error_message();
}

TEST_F(ContractTest, EveryStreamedSnapshotMustNameTheRoutedWorld) {
  pb::StreamSnapshotsRequest elsewhere;
  elsewhere.mutable_snapshot()->set_world_id("v");
  elsewhere.mutable_snapshot()->add_removed_object_ids("ball");
  const grpc::Status status = streamCupThen(elsewhere);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(status, "snapshot 1: world_id 'v' differs")) << status.error_message();
  // The first message was applied (the cup), nothing of the refused one (the ball stays).
  pb::GetWorldRequest get;
  get.set_world_id("w");
  pb::GetWorldResponse got;
  ASSERT_TRUE(stub_->GetWorld(with(token_).get(), get, &got).ok());
  EXPECT_EQ(got.world().object_count(), 2u);
}

// Bytes that are not the request: a field tag with a varint that never ends.
const std::string kGarbage = "\x0a\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff";

TEST_F(ContractTest, BytesThatAreNotTheRequestAreInvalidArgumentForEveryUnaryMethod) {
  const auto* service = pb::WatchRequest::descriptor()->file()->FindServiceByName("Gazecast");
  grpc::GenericStub generic(channel_);
  int unary = 0;
  for (int i = 0; i < service->method_count(); ++i) {
    const auto* method = service->method(i);
    if (method->client_streaming() || method->server_streaming()) continue;
    unary += 1;
    const std::string path = "/gazecast.v1.Gazecast/" + method->name();
    grpc::Slice slice(kGarbage);
    const grpc::ByteBuffer request(&slice, 1);
    grpc::ByteBuffer reply;
    std::promise<grpc::Status> done;
    auto context = with(token_);
    generic.UnaryCall(context.get(), path, grpc::StubOptions(), &request, &reply,
                      [&done](grpc::Status status) { done.set_value(std::move(status)); });
    const grpc::Status status = done.get_future().get();
    EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT) << path;
    EXPECT_TRUE(says(status, "are not a " + method->input_type()->full_name()))
        << path << ": " << status.error_message();
  }
  EXPECT_EQ(unary, 23);
}

TEST_F(ContractTest, AStringThatIsNotUtf8IsInvalidArgument) {
  // The C++ client sends a proto3 string as it is (logging a complaint); the server must not.
  const grpc::Status status =
      immediateWith([](pb::ImmediateRequest& r) { r.set_request_id("bad\xff\xfe"); });
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(status, "are not a gazecast.v1.ImmediateRequest")) << status.error_message();
}

TEST_F(ContractTest, AWatchRequestThatDoesNotParseIsInvalidArgument) {
  const grpc::Status status = watchRefusal({"c\xff"});
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(status, "are not a gazecast.v1.WatchRequest")) << status.error_message();
}

TEST_F(ContractTest, AStreamedSnapshotThatDoesNotParseEndsTheStreamWithItsPlace) {
  pb::StreamSnapshotsRequest bad;
  convert::toProto(sphere("mug\xff", {1, 1, 3}), bad.mutable_snapshot()->add_objects());
  const grpc::Status status = streamCupThen(bad);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(status, "snapshot 1: the")) << status.error_message();
  EXPECT_TRUE(says(status, "are not a gazecast.v1.StreamSnapshotsRequest"))
      << status.error_message();
}

TEST_F(ContractTest, HealthAnswersForTheServiceByName) {
  auto health = grpc::health::v1::Health::NewStub(channel_);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service("gazecast.v1.Gazecast");
  grpc::health::v1::HealthCheckResponse response;
  ASSERT_TRUE(health->Check(with("").get(), request, &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  server_->drain();
  ASSERT_TRUE(health->Check(with("").get(), request, &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  request.set_service("no.such.Service");
  EXPECT_EQ(health->Check(with("").get(), request, &response).error_code(), StatusCode::NOT_FOUND);
}

// Step is atomic: a reply over the message limit is refused before the world advances, with
// the largest tick count that fits; that many then go through.
TEST(StepContractTest, AStepWhoseReplyWouldNotFitChangesNothing) {
  service::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.max_message_bytes = 256 * 1024;
  service::Server server(options);
  ASSERT_FALSE(server.start());
  auto stub = pb::Gazecast::NewStub(grpc::CreateChannel(
      "127.0.0.1:" + std::to_string(server.port()), grpc::InsecureChannelCredentials()));
  const auto with = [](const std::string& token) {
    auto context = std::make_unique<grpc::ClientContext>();
    if (!token.empty()) context->AddMetadata("authorization", "Bearer " + token);
    return context;
  };
  pb::CreateWorldRequest create;
  create.set_world_id("big");
  create.set_clock(pb::CLOCK_MODE_STEPPED);
  pb::CreateWorldResponse created;
  ASSERT_TRUE(stub->CreateWorld(with("").get(), create, &created).ok());
  const std::string token = created.access_token();
  for (int i = 0; i < 40; ++i) {
    pb::AddCharacterRequest add;
    add.set_world_id("big");
    add.set_character_id(testing::numbered("c", static_cast<std::size_t>(i)));
    pb::AddCharacterResponse added;
    ASSERT_TRUE(stub->AddCharacter(with(token).get(), add, &added).ok());
  }
  pb::StepRequest step;
  step.set_world_id("big");
  step.set_ticks(600);
  step.set_return_frames(true);
  pb::StepResponse stepped;
  const grpc::Status refused = stub->Step(with(token).get(), step, &stepped);
  ASSERT_EQ(refused.error_code(), StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(says(refused, "(the world did not advance)")) << refused.error_message();
  const std::string text = refused.error_message();
  const auto at = text.find("at most ");
  ASSERT_NE(at, std::string::npos);
  const int fitting = std::stoi(text.substr(at + 8));
  EXPECT_GT(fitting, 0);
  EXPECT_LT(fitting, 600);
  pb::GetWorldRequest get;
  get.set_world_id("big");
  pb::GetWorldResponse got;
  ASSERT_TRUE(stub->GetWorld(with(token).get(), get, &got).ok());
  EXPECT_EQ(got.world().next_tick(), 0);
  step.set_ticks(static_cast<std::uint32_t>(fitting));
  const grpc::Status ok = stub->Step(with(token).get(), step, &stepped);
  ASSERT_TRUE(ok.ok()) << ok.error_message();
  EXPECT_EQ(stepped.ticks_size(), fitting);
  EXPECT_EQ(stepped.next_tick(), fitting);
  server.shutdown();
}

}  // namespace
}  // namespace gazecast
