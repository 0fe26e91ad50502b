// STEPPED worlds are reproducible: every shipped scene, replayed over gRPC as the calls
// sceneCalls makes of it (setup, script steps, set_body and set_controllers included), gives
// the simulator's frames, events and awareness changes, tick for tick.

#include "lockstep.hpp"
#include "scene_calls.hpp"
#include "service_fixture.hpp"
#include "tick_wire.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <filesystem>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using testing::ServiceTest;

class ReplayTest : public ServiceTest {
 protected:
  // Sends one call; a Step's ticks go to `ticks`, CreateWorld's token to token_.
  void invoke(const convert::Call& call, std::deque<pb::WorldTick>& ticks) {
    const auto unary = [&](auto method, const auto& request, auto* response) {
      const grpc::Status status = ((*stub_).*method)(with(token_).get(), request, response);
      ASSERT_TRUE(status.ok()) << call.rpc << ": " << status.error_message();
    };
    const google::protobuf::Message& m = *call.request;
    if (call.rpc == "CreateWorld") {
      pb::CreateWorldResponse r;
      unary(&pb::Gazecast::Stub::CreateWorld, dynamic_cast<const pb::CreateWorldRequest&>(m), &r);
      token_ = r.access_token();
    } else if (call.rpc == "PushSnapshot") {
      pb::PushSnapshotResponse r;
      unary(&pb::Gazecast::Stub::PushSnapshot, dynamic_cast<const pb::PushSnapshotRequest&>(m), &r);
    } else if (call.rpc == "AddCharacter") {
      pb::AddCharacterResponse r;
      unary(&pb::Gazecast::Stub::AddCharacter, dynamic_cast<const pb::AddCharacterRequest&>(m), &r);
    } else if (call.rpc == "SetControllers") {
      pb::SetControllersResponse r;
      unary(&pb::Gazecast::Stub::SetControllers, dynamic_cast<const pb::SetControllersRequest&>(m),
            &r);
    } else if (call.rpc == "Immediate") {
      pb::ImmediateResponse r;
      unary(&pb::Gazecast::Stub::Immediate, dynamic_cast<const pb::ImmediateRequest&>(m), &r);
    } else if (call.rpc == "Monitor") {
      pb::MonitorResponse r;
      unary(&pb::Gazecast::Stub::Monitor, dynamic_cast<const pb::MonitorRequest&>(m), &r);
    } else if (call.rpc == "Purge") {
      pb::PurgeResponse r;
      unary(&pb::Gazecast::Stub::Purge, dynamic_cast<const pb::PurgeRequest&>(m), &r);
    } else if (call.rpc == "StartConversation") {
      pb::StartConversationResponse r;
      unary(&pb::Gazecast::Stub::StartConversation,
            dynamic_cast<const pb::StartConversationRequest&>(m), &r);
    } else if (call.rpc == "SetSpeaker") {
      pb::SetSpeakerResponse r;
      unary(&pb::Gazecast::Stub::SetSpeaker, dynamic_cast<const pb::SetSpeakerRequest&>(m), &r);
    } else if (call.rpc == "EndConversation") {
      pb::EndConversationResponse r;
      unary(&pb::Gazecast::Stub::EndConversation,
            dynamic_cast<const pb::EndConversationRequest&>(m), &r);
    } else if (call.rpc == "DefineAction") {
      pb::DefineActionResponse r;
      unary(&pb::Gazecast::Stub::DefineAction, dynamic_cast<const pb::DefineActionRequest&>(m), &r);
    } else if (call.rpc == "StartAction") {
      pb::StartActionResponse r;
      unary(&pb::Gazecast::Stub::StartAction, dynamic_cast<const pb::StartActionRequest&>(m), &r);
    } else if (call.rpc == "AdvanceAction") {
      pb::AdvanceActionResponse r;
      unary(&pb::Gazecast::Stub::AdvanceAction, dynamic_cast<const pb::AdvanceActionRequest&>(m),
            &r);
    } else if (call.rpc == "StopAction") {
      pb::StopActionResponse r;
      unary(&pb::Gazecast::Stub::StopAction, dynamic_cast<const pb::StopActionRequest&>(m), &r);
    } else if (call.rpc == "Step") {
      pb::StepResponse r;
      unary(&pb::Gazecast::Stub::Step, dynamic_cast<const pb::StepRequest&>(m), &r);
      for (auto& t : *r.mutable_ticks()) ticks.push_back(std::move(t));
    } else {
      FAIL() << "no dispatch for " << call.rpc;
    }
  }

  std::string token_;
};

TEST_F(ReplayTest, EveryShippedSceneOverTheServiceEqualsTheSimulator) {
  int scenes = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(GAZECAST_SOURCE_DIR) + "/scenes")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().filename().string());
    auto loaded = loadSceneFile(entry.path().string());
    ASSERT_TRUE(std::holds_alternative<Scene>(loaded));
    const Scene& scene = std::get<Scene>(loaded);
    RunOptions options;
    options.warn = [](const std::string& w) { ADD_FAILURE() << w; };
    std::deque<StepResult> simulated;
    ASSERT_FALSE(runScene(scene, options, [&](const StepResult& r) { simulated.push_back(r); }));
    if (simulated.back().frames.empty()) simulated.pop_back();  // the closing CANCELLED events

    const RunSettings settings = std::get<RunSettings>(resolveRunSettings(scene, options));
    const std::string world = "replay-" + entry.path().stem().string();
    const std::vector<convert::Call> calls = app::sceneCalls(scene, settings, world);
    std::size_t next_call = 0;
    std::deque<pb::WorldTick> served;
    const testing::NextTick from_service = [&]() -> std::optional<std::string> {
      while (served.empty() && next_call < calls.size()) invoke(calls[next_call++], served);
      if (served.empty()) return std::nullopt;
      std::string text = served.front().ShortDebugString();
      served.pop_front();
      return text;
    };
    const testing::NextTick from_simulator = [&]() -> std::optional<std::string> {
      if (simulated.empty()) return std::nullopt;
      pb::WorldTick tick;
      service::toProto(simulated.front(), &tick);
      simulated.pop_front();
      return tick.ShortDebugString();
    };
    std::int64_t ticks = 0;
    EXPECT_TRUE(testing::inLockstep(from_simulator, from_service, &ticks));
    EXPECT_EQ(ticks, settings.last_tick + 1);
    ++scenes;
  }
  EXPECT_GE(scenes, 7);
}

}  // namespace
}  // namespace gazecast
