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

namespace gazecast {
namespace {

// R29 over the service: a conversation starts, shows in GetWorld, drives its members by
// requests of conversation:ID (ACCEPTED at once, in the Step's events), changes speaker and
// ends them with CONVERSATION_ENDED; refusals carry their codes. R27: interest and tags
// travel with AddCharacter and come back in GetWorld.
using testing::ServiceTest;
namespace pb = ::gazecast::v1;

TEST_F(ServiceTest, ConversationsOverTheService) {
  const std::string t = createWorld("w");
  ASSERT_TRUE(addCharacter("w", t, "ann", "", Vec3(0, 0, 0)).ok());
  pb::AddCharacterRequest bo;
  bo.set_world_id("w");
  bo.set_character_id("bo");
  bo.mutable_body()->mutable_position_m()->set_z(1.5);
  bo.mutable_body()->set_heading_deg(180);
  bo.set_interest(0.9);
  (*bo.mutable_tags())["guide"] = 1.0;
  pb::AddCharacterResponse added;
  ASSERT_TRUE(stub_->AddCharacter(with(t).get(), bo, &added).ok());

  pb::StartConversationRequest start;
  start.set_world_id("w");
  start.set_conversation_id("chat");
  start.add_members("ann");
  start.add_members("bo");
  start.set_speaker("ann");
  pb::StartConversationResponse started;
  ASSERT_TRUE(stub_->StartConversation(with(t).get(), start, &started).ok());
  EXPECT_EQ(started.applies_at_tick(), 0);
  pb::StartConversationResponse again;
  EXPECT_EQ(stub_->StartConversation(with(t).get(), start, &again).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);

  pb::GetWorldRequest get;
  get.set_world_id("w");
  get.set_include_state(true);
  pb::GetWorldResponse world;
  ASSERT_TRUE(stub_->GetWorld(with(t).get(), get, &world).ok());
  ASSERT_EQ(world.conversations_size(), 1);
  EXPECT_EQ(world.conversations(0).speaker(), "ann");
  EXPECT_EQ(world.characters(1).interest(), 0.9);
  EXPECT_EQ(world.characters(1).tags().at("guide"), 1.0);

  const pb::StepResponse first = step("w", t, 30);
  int accepted = 0;
  for (const auto& e : first.ticks(0).events()) {
    accepted += e.requester() == "conversation:chat" && e.event() == pb::EVENT_KIND_ACCEPTED;
  }
  EXPECT_EQ(accepted, 2);
  EXPECT_EQ(first.ticks(29).frames(1).looking_at(), "ann");  // bo listens to ann

  pb::SetSpeakerRequest turn;
  turn.set_world_id("w");
  turn.set_conversation_id("chat");
  turn.set_speaker("carol");
  pb::SetSpeakerResponse turned;
  EXPECT_EQ(stub_->SetSpeaker(with(t).get(), turn, &turned).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  turn.set_speaker("bo");
  ASSERT_TRUE(stub_->SetSpeaker(with(t).get(), turn, &turned).ok());
  const pb::StepResponse second = step("w", t, 60);
  EXPECT_EQ(second.ticks(59).frames(0).looking_at(), "bo");  // ann now listens to bo

  pb::EndConversationRequest end;
  end.set_world_id("w");
  end.set_conversation_id("chat");
  pb::EndConversationResponse ended;
  ASSERT_TRUE(stub_->EndConversation(with(t).get(), end, &ended).ok());
  int finished = 0;
  const pb::StepResponse last = step("w", t, 1);
  for (const auto& e : last.ticks(0).events()) {
    finished += e.requester() == "conversation:chat" && e.reason() == pb::REASON_CONVERSATION_ENDED;
  }
  EXPECT_EQ(finished, 2);
  EXPECT_EQ(stub_->EndConversation(with(t).get(), end, &ended).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

// R33-R34 over the wire: a template defined (and replaced), refused with what and where,
// started with bindings, its events on the stream of Step with action_id and period,
// listed by GetWorld, advanced, stopped; a react controller naming it.
TEST_F(ServiceTest, ActionsOverTheService) {
  const std::string t = createWorld("w");
  ASSERT_TRUE(addCharacter("w", t, "ann", "", Vec3(0, 0, 0)).ok());
  pb::PushSnapshotRequest snapshot;
  snapshot.set_world_id("w");
  auto* cup = snapshot.add_objects();
  cup->set_id("cup");
  cup->mutable_position_m()->set_y(1.3);
  cup->mutable_position_m()->set_z(0.6);
  cup->mutable_shape()->mutable_sphere()->set_radius_m(0.05);
  pb::PushSnapshotResponse pushed;
  ASSERT_TRUE(stub_->PushSnapshot(with(t).get(), snapshot, &pushed).ok());

  pb::DefineActionRequest define;
  define.set_world_id("w");
  pb::ActionTemplate* drink = define.mutable_action();
  drink->set_name("drink");
  drink->add_targets("cup");
  pb::ActionPeriod* lift = drink->add_periods();
  lift->set_name("lift");
  lift->set_at_s(0);
  pb::ActionRequest* look = lift->add_requests();
  look->set_kind(pb::ACTION_REQUEST_KIND_IMMEDIATE);
  look->set_target("cup");
  look->set_glance(pb::GLANCE_GAZE);
  pb::ActionPeriod* sip = drink->add_periods();  // the client's to start
  sip->set_name("sip");
  sip->set_keep_head_still(true);
  pb::DefineActionResponse defined;
  ASSERT_TRUE(stub_->DefineAction(with(t).get(), define, &defined).ok());
  EXPECT_FALSE(defined.replaced());
  ASSERT_TRUE(stub_->DefineAction(with(t).get(), define, &defined).ok());
  EXPECT_TRUE(defined.replaced());
  pb::DefineActionRequest bad = define;
  bad.mutable_action()->set_name("bad");
  bad.mutable_action()->mutable_periods(0)->mutable_requests(0)->set_target("mug");
  grpc::Status refused = stub_->DefineAction(with(t).get(), bad, &defined);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(refused.error_message().find("unknown target 'mug'"), std::string::npos)
      << refused.error_message();
  bad = define;
  bad.mutable_action()->mutable_periods(0)->mutable_requests(0)->set_kind(
      static_cast<pb::ActionRequestKind>(9));
  EXPECT_EQ(stub_->DefineAction(with(t).get(), bad, &defined).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  pb::StartActionRequest start;
  start.set_world_id("w");
  start.set_character_id("ann");
  start.set_action_id("drink");
  start.set_requester("avatar");
  pb::StartActionResponse started;
  refused = stub_->StartAction(with(t).get(), start, &started);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(refused.error_message().find("target 'cup' is not bound"), std::string::npos);
  (*start.mutable_bindings())["cup"].set_object_id("cup");
  ASSERT_TRUE(stub_->StartAction(with(t).get(), start, &started).ok());
  EXPECT_EQ(stub_->StartAction(with(t).get(), start, &started).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);

  pb::GetWorldRequest get;
  get.set_world_id("w");
  get.set_include_state(true);
  pb::GetWorldResponse world;
  ASSERT_TRUE(stub_->GetWorld(with(t).get(), get, &world).ok());
  ASSERT_EQ(world.actions_size(), 1);
  EXPECT_EQ(world.actions(0).action_id(), "drink");
  EXPECT_EQ(world.actions(0).requester(), "avatar");
  ASSERT_EQ(world.action_names_size(), 1);

  const auto kindsOf = [](const pb::StepResponse& r) {
    std::vector<std::string> kinds;
    for (const auto& tick : r.ticks()) {
      for (const auto& e : tick.events()) {
        if (!e.action_id().empty())
          kinds.push_back(pb::EventKind_Name(e.event()) +
                          (e.period().empty() ? "" : " " + e.period()));
      }
    }
    return kinds;
  };
  EXPECT_EQ(
      kindsOf(step("w", t, 30)),
      (std::vector<std::string>{"EVENT_KIND_ACTION_STARTED", "EVENT_KIND_PERIOD_STARTED lift"}));
  pb::AdvanceActionRequest advance;
  advance.set_world_id("w");
  advance.set_character_id("ann");
  advance.set_action_id("drink");
  pb::AdvanceActionResponse advanced;
  ASSERT_TRUE(stub_->AdvanceAction(with(t).get(), advance, &advanced).ok());
  EXPECT_EQ(kindsOf(step("w", t, 5)), (std::vector<std::string>{"EVENT_KIND_PERIOD_STARTED sip"}));
  pb::StopActionRequest stop;
  stop.set_world_id("w");
  stop.set_character_id("ann");
  stop.set_action_id("drink");
  pb::StopActionResponse stopped;
  ASSERT_TRUE(stub_->StopAction(with(t).get(), stop, &stopped).ok());
  const pb::StepResponse last = step("w", t, 1);
  EXPECT_EQ(kindsOf(last), (std::vector<std::string>{"EVENT_KIND_ACTION_CANCELLED"}));
  EXPECT_EQ(last.ticks(0).events(last.ticks(0).events_size() - 1).reason(),
            pb::REASON_ACTION_STOPPED);
  EXPECT_EQ(stub_->StopAction(with(t).get(), stop, &stopped).error_code(),
            grpc::StatusCode::NOT_FOUND);

  // R34: a react controller must name a defined action.
  pb::SetControllersRequest controllers;
  controllers.set_world_id("w");
  controllers.set_character_id("ann");
  pb::ControllerSpec* react = controllers.add_controllers();
  react->set_kind(pb::CONTROLLER_KIND_REACT);
  react->set_tag_name("cup");
  react->set_action_id("juggle");
  pb::SetControllersResponse set;
  EXPECT_EQ(stub_->SetControllers(with(t).get(), controllers, &set).error_code(),
            grpc::StatusCode::NOT_FOUND);
  react->set_action_id("drink");
  react->set_within_m(2);
  EXPECT_TRUE(stub_->SetControllers(with(t).get(), controllers, &set).ok());
}

}  // namespace
}  // namespace gazecast
