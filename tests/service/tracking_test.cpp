// People in headsets over the service (R36, R39): tracked characters added, their poses
// streamed and pushed, what GetWorld and the frames show, bad poses refused whole, and RAW
// eye privacy only with the admin token.

#include "service_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using grpc::StatusCode;
using testing::ServiceTest;

bool says(const grpc::Status& s, const std::string& words) {
  return s.error_message().find(words) != std::string::npos;
}

pb::AddCharacterRequest person(const std::string& id, bool eyes,
                               pb::EyePrivacy privacy = pb::EYE_PRIVACY_UNSPECIFIED) {
  pb::AddCharacterRequest request;
  request.set_world_id("w");
  request.set_character_id(id);
  request.mutable_tracking()->set_head(true);
  request.mutable_tracking()->set_eyes(eyes);
  request.mutable_tracking()->set_eye_privacy(privacy);
  return request;
}

// A head at `position` turned `yaw_deg` to the left (about +Y).
pb::TrackedPose headPose(const std::string& id, double t_s, Vec3 position, double yaw_deg) {
  pb::TrackedPose pose;
  pose.set_character_id(id);
  pose.set_t_s(t_s);
  convert::toProto(position, pose.mutable_head_position_m());
  const double half = yaw_deg * std::numbers::pi / 360.0;
  pose.mutable_head_orientation()->set_y(std::sin(half));
  pose.mutable_head_orientation()->set_w(std::cos(half));
  return pose;
}

class TrackingTest : public ServiceTest {
 protected:
  void SetUp() override {
    ServiceTest::SetUp();
    token_ = createWorld("w");
  }
  grpc::Status add(const pb::AddCharacterRequest& request, const std::string& token) {
    pb::AddCharacterResponse response;
    return stub_->AddCharacter(with(token).get(), request, &response);
  }
  grpc::Status push(const pb::TrackedPose& pose) {
    pb::PushSnapshotRequest request;
    request.set_world_id("w");
    request.set_kind(pb::SNAPSHOT_KIND_DELTA);
    *request.add_tracked_poses() = pose;
    pb::PushSnapshotResponse response;
    return stub_->PushSnapshot(with(token_).get(), request, &response);
  }
  pb::CharacterState state(const std::string& id) {
    pb::GetWorldRequest get;
    get.set_world_id("w");
    get.set_include_state(true);
    pb::GetWorldResponse got;
    EXPECT_TRUE(stub_->GetWorld(with(token_).get(), get, &got).ok());
    for (const auto& c : got.characters()) {
      if (c.character_id() == id) return c;
    }
    ADD_FAILURE() << "no character " << id;
    return {};
  }
  std::string token_;
};

TEST_F(TrackingTest, StreamedPosesMoveTheTrackedHeadAndShowInFramesAndGetWorld) {
  ASSERT_TRUE(add(person("user", false), token_).ok());
  ASSERT_TRUE(addCharacter("w", token_, "model", "", Vec3(0, 0, 3)).ok());
  {
    auto context = with(token_);
    context->AddMetadata("x-gazecast-world", "w");
    pb::StreamSnapshotsResponse response;
    auto writer = stub_->StreamSnapshots(context.get(), &response);
    for (int k = 0; k < 5; ++k) {  // a headset at 90 Hz: the last one counts
      pb::StreamSnapshotsRequest message;
      message.mutable_snapshot()->set_kind(pb::SNAPSHOT_KIND_DELTA);
      *message.mutable_snapshot()->add_tracked_poses() =
          headPose("user", 0.011 * k, {0.1 * k, 1.6, 0.0}, 5.0 * k);
      ASSERT_TRUE(writer->Write(message));
    }
    writer->WritesDone();
    const grpc::Status status = writer->Finish();
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_EQ(response.applied(), 5u);
  }
  // A pose applies at the next tick: there the body comes to stand under the head.
  const pb::StepResponse stepped = step("w", token_, 1);
  const pb::CharacterState user = state("user");
  EXPECT_TRUE(user.tracking().head());
  EXPECT_FALSE(user.tracking().eyes());
  ASSERT_TRUE(user.has_tracked_head_position_m());
  EXPECT_NEAR(user.tracked_head_position_m().x(), 0.4, 1e-12);
  // R36: the body stands under the tracked head.
  EXPECT_NEAR(user.body().position_m().x(), 0.4, 1e-12);
  EXPECT_NEAR(user.body().eye_height_m(), 1.6, 1e-12);
  EXPECT_FALSE(state("model").tracking().head());
  ASSERT_EQ(stepped.ticks_size(), 1);
  for (const auto& frame : stepped.ticks(0).frames()) {
    if (frame.character_id() == "user") {
      EXPECT_TRUE(frame.head().has_roll_deg());
      EXPECT_NEAR(frame.head().yaw_deg(), 20.0, 1e-9);  // the last pose, heading 0
      EXPECT_FALSE(frame.has_eyes_tracked());           // head-only: the model's eyes (R37)
    } else {
      EXPECT_FALSE(frame.head().has_roll_deg());
    }
  }
}

TEST_F(TrackingTest, BadPosesAreRefusedNamingWhatAndWhere) {
  ASSERT_TRUE(add(person("user", true), token_).ok());
  ASSERT_TRUE(addCharacter("w", token_, "model").ok());
  ASSERT_TRUE(push(headPose("user", 0.0, {0, 1.6, 0}, 0.0)).ok());
  const auto before = state("user").SerializeAsString();  // its pose and body

  pb::TrackedPose pose = headPose("user", 0.1, {1, 1.6, 0}, 0.0);
  pose.mutable_head_orientation()->set_w(1.1);
  grpc::Status status = push(pose);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(status, "tracked_poses[0]") && says(status, "unit quaternion"))
      << status.error_message();
  pose = headPose("user", 0.1, {1, 1.6, 0}, 0.0);
  pose.clear_head_orientation();
  EXPECT_TRUE(says(push(pose), "unit quaternion"));
  pose = headPose("user", 0.1, {std::nan(""), 1.6, 0}, 0.0);
  EXPECT_TRUE(says(push(pose), "head_position_m"));
  pose = headPose("user", 0.1, {1, 1.6, 0}, 0.0);
  pose.mutable_left_eye_dir()->set_z(2.0);
  EXPECT_TRUE(says(push(pose), "left_eye_dir"));
  pose = headPose("model", 0.1, {1, 1.6, 0}, 0.0);
  status = push(pose);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(says(status, "is not tracked")) << status.error_message();
  EXPECT_EQ(push(headPose("nobody", 0.1, {1, 1.6, 0}, 0.0)).error_code(), StatusCode::NOT_FOUND);
  EXPECT_EQ(state("user").SerializeAsString(), before);  // nothing changed

  pb::AddCharacterRequest bad = person("eyes", true);
  bad.mutable_tracking()->set_head(false);
  EXPECT_TRUE(says(add(bad, token_), "tracking.eyes needs tracking.head"));
  bad = person("odd", true, static_cast<pb::EyePrivacy>(7));
  EXPECT_TRUE(says(add(bad, token_), "is not an EyePrivacy"));
}

TEST_F(TrackingTest, RawEyesNeedTheAdminToken) {
  // This server has no admin token: nobody gets raw samples.
  grpc::Status status = add(person("raw", true, pb::EYE_PRIVACY_RAW), token_);
  EXPECT_EQ(status.error_code(), StatusCode::PERMISSION_DENIED);
  EXPECT_TRUE(says(status, "admin token")) << status.error_message();
  EXPECT_TRUE(add(person("filtered", true, pb::EYE_PRIVACY_FILTERED), token_).ok());

  service::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.metrics_listen = "";
  options.service.admin_token = "operator";
  service::Server guarded(options);
  ASSERT_FALSE(guarded.start());
  auto stub = pb::Gazecast::NewStub(grpc::CreateChannel(
      "127.0.0.1:" + std::to_string(guarded.port()), grpc::InsecureChannelCredentials()));
  pb::CreateWorldRequest create;
  create.set_world_id("w");
  pb::CreateWorldResponse created;
  ASSERT_TRUE(stub->CreateWorld(with("operator").get(), create, &created).ok());
  pb::AddCharacterResponse response;
  status = stub->AddCharacter(with(created.access_token()).get(),
                              person("raw", true, pb::EYE_PRIVACY_RAW), &response);
  EXPECT_EQ(status.error_code(), StatusCode::PERMISSION_DENIED);  // the world's token is not it
  EXPECT_TRUE(stub->AddCharacter(with("operator").get(), person("raw", true, pb::EYE_PRIVACY_RAW),
                                 &response)
                  .ok());
  guarded.shutdown();
}

}  // namespace
}  // namespace gazecast
