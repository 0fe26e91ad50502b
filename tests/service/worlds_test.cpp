// Worlds and characters over the service: tokens, validation, routing, GetWorld.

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
  EXPECT_EQ(updated.profile().perception_hz(), 20);    // R41's default perception rate
  // R41: the rate over the wire, checked against its range like every parameter.
  update.mutable_profile()->Clear();
  update.mutable_profile()->set_perception_hz(30);
  ASSERT_TRUE(stub_->UpdateProfile(with(t).get(), update, &updated).ok());
  EXPECT_EQ(updated.profile().perception_hz(), 30);
  update.mutable_profile()->set_perception_hz(-1);
  status = stub_->UpdateProfile(with(t).get(), update, &updated);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("perception_hz"), std::string::npos);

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

}  // namespace
}  // namespace gazecast
