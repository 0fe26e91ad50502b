// convert: requests become core commands and commands become requests again, field for
// field (a pose keeps which fields it carries); the core's status codes map to gRPC's.

#include "convert.hpp"
#include "wire_enum.hpp"

#include <gtest/gtest.h>

namespace gazecast::convert {
namespace {

template <typename Message, typename C>
C roundTrip(const C& command) {
  const Call call = toCall(command, "w");
  const auto& message = dynamic_cast<const Message&>(*call.request);
  EXPECT_EQ(message.world_id(), "w");
  auto back = toCommand(message);
  EXPECT_TRUE(std::holds_alternative<C>(back));
  return std::get<C>(back);
}

TEST(ConvertTest, APoseCarriesOnlyTheFieldsItNames) {
  PosePatch turn;
  turn.character = "ann";
  turn.heading_deg = 0.0;  // zero, but named: it must travel
  cmd::Snapshot snapshot = cmd::Snapshot::posing(turn);
  const Call call = toCall(snapshot, "w");
  EXPECT_EQ(call.rpc, "PushSnapshot");
  const auto& message = dynamic_cast<const pb::PushSnapshotRequest&>(*call.request);
  ASSERT_EQ(message.bodies_size(), 1);
  EXPECT_TRUE(message.bodies(0).body().has_heading_deg());
  EXPECT_FALSE(message.bodies(0).body().has_position_m());
  EXPECT_FALSE(message.bodies(0).body().has_velocity_m_s());
  const cmd::Snapshot back = roundTrip<pb::PushSnapshotRequest>(snapshot);
  EXPECT_EQ(back.bodies, snapshot.bodies);
}

// R36: a tracked pose travels whole, its optional eyes and lids only when given.
TEST(ConvertTest, TrackedPosesSurviveTheRoundTrip) {
  TrackedPose pose;
  pose.character = "ann";
  pose.t_s = 1.25;
  pose.head_position_m = {0.5, 1.6, -2.0};
  pose.head_orientation = {0.0, 0.38268343236508984, 0.0, 0.9238795325112867};
  pose.left_eye_dir = Vec3(0.0, 0.0, 1.0);
  pose.right_lid = 0.4;
  const cmd::Snapshot back = roundTrip<pb::PushSnapshotRequest>(cmd::Snapshot::tracking(pose));
  ASSERT_EQ(back.tracked_poses.size(), 1u);
  EXPECT_EQ(back.tracked_poses[0], pose);
  cmd::AddCharacter add;
  add.def.id = "ann";
  add.def.tracking = {true, true, EyePrivacy::kRaw};
  const Call call = toCall(add, "w");
  const auto& message = dynamic_cast<const pb::AddCharacterRequest&>(*call.request);
  EXPECT_EQ(message.tracking().eye_privacy(), pb::EYE_PRIVACY_RAW);
  const auto again = toCommand(message, Profile{});
  ASSERT_TRUE(std::holds_alternative<cmd::AddCharacter>(again));
  EXPECT_EQ(std::get<cmd::AddCharacter>(again).def.tracking, add.def.tracking);
}

TEST(ConvertTest, RequestsSurviveTheRoundTrip) {
  Request r;
  r.id = "m1";
  r.requester = "nav";
  r.target = Target::local({0, 0.2, 1});
  r.glance = Glance::kGlance;
  r.interval_s = 1.5;
  r.min_distance_m = -2;
  r.max_times = 3;
  r.keep_head_still = true;
  const cmd::Monitor monitor = roundTrip<pb::MonitorRequest>(cmd::Monitor{"ann", r});
  EXPECT_EQ(monitor.character, "ann");
  EXPECT_EQ(monitor.request.target, r.target);
  EXPECT_EQ(monitor.request.glance, r.glance);
  EXPECT_EQ(monitor.request.interval_s, r.interval_s);
  EXPECT_EQ(monitor.request.min_distance_m, r.min_distance_m);
  EXPECT_EQ(monitor.request.max_times, r.max_times);
  EXPECT_TRUE(monitor.request.keep_head_still);

  PurgeFilter filter;
  filter.by = PurgeFilter::By::kTarget;
  filter.target = Target::object("ball");
  filter.purger = "nav";
  const cmd::Purge purge = roundTrip<pb::PurgeRequest>(cmd::Purge{"ann", filter});
  EXPECT_EQ(purge.filter.by, PurgeFilter::By::kTarget);
  EXPECT_EQ(purge.filter.target, filter.target);
  EXPECT_EQ(purge.filter.purger, "nav");

  std::vector<ControllerSpec> list = {{ControllerKind::kInterest, "", {}},
                                      {ControllerKind::kTag, "ball", {{"imminent_ttc_s", 0.8}}}};
  const cmd::SetControllers set =
      roundTrip<pb::SetControllersRequest>(cmd::SetControllers{"ann", list});
  EXPECT_EQ(set.controllers, list);
}

TEST(ConvertTest, WhatOnlyTheWireCanGetWrongIsRefusedHere) {
  pb::ImmediateRequest no_target;
  no_target.set_character_id("ann");
  auto converted = toCommand(no_target);
  ASSERT_TRUE(std::holds_alternative<Status>(converted));
  EXPECT_NE(std::get<Status>(converted).message().find("target must set one of"),
            std::string::npos);
  pb::SetControllersRequest no_kind;
  no_kind.add_controllers();
  EXPECT_TRUE(std::holds_alternative<Status>(toCommand(no_kind)));
  pb::PurgeRequest no_filter;
  EXPECT_TRUE(std::holds_alternative<Status>(toCommand(no_filter)));
}

// R29, R30, R32: conversations, traits and look rules travel field for field.
TEST(ConvertTest, SocialCommandsSurviveTheRoundTrip) {
  const cmd::StartConversation start{"chat", {"ann", "bo"}, "bo"};
  const auto back = roundTrip<pb::StartConversationRequest>(start);
  EXPECT_EQ(back.conversation, "chat");
  EXPECT_EQ(back.members, start.members);
  EXPECT_EQ(back.speaker, "bo");
  EXPECT_EQ(roundTrip<pb::SetSpeakerRequest>(cmd::SetSpeaker{"chat", ""}).speaker, "");
  EXPECT_EQ(roundTrip<pb::EndConversationRequest>(cmd::EndConversation{"chat"}).conversation,
            "chat");

  cmd::SetProfile change{"ann", std::nullopt, {{"p_look_around", 0.4}}, {}};
  change.extras.traits = Traits{0.2, 1.0, std::nullopt, std::nullopt};
  change.extras.look_rules = std::vector<LookRule>{{LookRule::Match::kTag, "ball", 1.0, 2.0},
                                                   {LookRule::Match::kCharacter, "", {}, 0.5}};
  const Call call = toCall(change, "w");
  const auto& message = dynamic_cast<const pb::UpdateProfileRequest&>(*call.request);
  auto converted = toCommand(message, std::nullopt);
  ASSERT_TRUE(std::holds_alternative<cmd::SetProfile>(converted));
  const auto& got = std::get<cmd::SetProfile>(converted);
  EXPECT_EQ(got.overrides, change.overrides);
  EXPECT_EQ(got.extras, change.extras);
}

TEST(ConvertTest, MalformedLookRulesAndControllerTraitsAreRefused) {
  pb::UpdateProfileRequest no_match;
  no_match.mutable_profile()->mutable_look_rules()->add_rules()->set_p_glance(1);
  auto converted = toCommand(no_match, std::nullopt);
  ASSERT_TRUE(std::holds_alternative<Status>(converted));
  EXPECT_NE(std::get<Status>(converted).message().find("look_rules[0]: match"), std::string::npos);
  pb::UpdateProfileRequest not_true;
  not_true.mutable_profile()->mutable_look_rules()->add_rules()->set_character(false);
  EXPECT_TRUE(std::holds_alternative<Status>(toCommand(not_true, std::nullopt)));
  pb::SetControllersRequest traits_in_controller;
  auto* controller = traits_in_controller.add_controllers();
  controller->set_kind(pb::CONTROLLER_KIND_MOVING);
  controller->mutable_overrides()->mutable_traits()->set_shyness(1);
  EXPECT_TRUE(std::holds_alternative<Status>(toCommand(traits_in_controller)));
}

template <typename P, typename E>
std::vector<std::string> unmatched() {
  return WireEnum<P, E>::get().unmatched();
}

// The wire values come from the core's names (enum_names.hpp): each core value has its
// proto value and each proto value (but UNSPECIFIED, and FOCUS_KIND_NONE, a frame without a
// focus) its core one, so a value added on one side only is found here.
TEST(ConvertTest, EveryEnumHasTheSameValuesOnTheWireAndInTheCore) {
  using Names = std::vector<std::string>;
  EXPECT_EQ((unmatched<pb::Source, Source>()), Names{});
  EXPECT_EQ((unmatched<pb::LookClass, LookClass>()), Names{});
  EXPECT_EQ((unmatched<pb::Phase, Phase>()), Names{});
  EXPECT_EQ((unmatched<pb::FocusKind, TargetKind>()), Names{"FOCUS_KIND_NONE"});
  EXPECT_EQ((unmatched<pb::CharacterPart, CharacterPart>()), Names{});
  EXPECT_EQ((unmatched<pb::Glance, Glance>()), Names{});
  EXPECT_EQ((unmatched<pb::EventKind, EventKind>()), Names{});
  EXPECT_EQ((unmatched<pb::Reason, Reason>()), Names{});
  EXPECT_EQ((unmatched<pb::ControllerKind, ControllerKind>()), Names{});
  EXPECT_EQ((unmatched<pb::ActionRequestKind, ActionRequest::Kind>()), Names{});
  EXPECT_EQ((unmatched<pb::EyePrivacy, EyePrivacy>()), Names{});  // R39

  EXPECT_EQ(toProto(Reason::kNone), pb::REASON_UNSPECIFIED);
  EXPECT_EQ(toProto(Reason::kWorldDeleted), pb::REASON_WORLD_DELETED);
  EXPECT_EQ(toWire<pb::EventKind>(EventKind::kActionCancelled), pb::EVENT_KIND_ACTION_CANCELLED);
  EXPECT_EQ(toProto(Glance::kDontCare), pb::GLANCE_DONT_CARE);
  Glance glance = Glance::kGaze;
  EXPECT_TRUE(toCore(pb::GLANCE_UNSPECIFIED, glance, "glance").ok());
  EXPECT_EQ(glance, Glance::kDontCare);
  EXPECT_EQ(toCore(-1, glance, "glance").message(),
            "glance: -1 is not a Glance (GLANCE_GLANCE, GLANCE_GAZE, GLANCE_DONT_CARE)");
  EXPECT_FALSE(toCore(99, glance, "glance").ok());
}

TEST(ConvertTest, CoreCodesMapToGrpcCodes) {
  EXPECT_TRUE(toGrpc(Status{}).ok());
  EXPECT_EQ(toGrpc(Status::invalid("x")).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(toGrpc(Status::notFound("x")).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(toGrpc(Status::alreadyExists("x")).error_code(), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(toGrpc(Status::exhausted("x")).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(toGrpc(Status::notFound("character 'x': not found")).error_message(),
            "character 'x': not found");
}

}  // namespace
}  // namespace gazecast::convert
