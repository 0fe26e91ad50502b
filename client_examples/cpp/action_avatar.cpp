// action_avatar: an avatar client playing its own animation (R33). It defines a "drink"
// action whose periods are tagged with looks (reach for the cup, lift it, sip with the head
// still, lower it with a glance at the companion), starts it on its character with the cup
// and the companion bound, and plays each period's motion clip when the stream says the
// period started. The eyes and head follow the action's requests (requester "action:drink")
// without the client asking for a single look. It exits when the action ends (0), is
// cancelled (3), or after --timeout-s (3, stopping it first).
//
//   action_avatar --server 127.0.0.1:50051 --world drink --token demo --character drinker
//                 --cup can --companion friend [--requester avatar] [--timeout-s 15]

#include <gazecast/client/client.hpp>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>

namespace ex = gazecast::client;
namespace pb = gazecast::v1;

namespace {

constexpr const char* kAction = "drink";

pb::ActionPeriod* addPeriod(pb::ActionTemplate& action, const char* name, double at_s,
                            bool keep_head_still) {
  pb::ActionPeriod* period = action.add_periods();
  period->set_name(name);
  period->set_at_s(at_s);
  period->set_keep_head_still(keep_head_still);
  return period;
}

pb::ActionRequest* addLook(pb::ActionPeriod* period, const char* target, pb::Glance glance) {
  pb::ActionRequest* look = period->add_requests();
  look->set_kind(pb::ACTION_REQUEST_KIND_IMMEDIATE);
  look->set_target(target);
  look->set_glance(glance);
  return look;
}

// The template an animator would tag: each period starts where its clip does.
pb::ActionTemplate drinkTemplate() {
  pb::ActionTemplate action;
  action.set_name(kAction);
  action.add_targets("cup");
  action.add_targets("companion");
  action.set_duration_s(5.5);
  // A set length, so the reach's look is over (the lock free, R3) before the sip's.
  addLook(addPeriod(action, "reach", 0.0, false), "cup", pb::GLANCE_GAZE)->set_length_s(1.0);
  addPeriod(action, "lift", 1.0, false);  // a clip with no look of its own
  addLook(addPeriod(action, "sip", 2.0, true), "cup", pb::GLANCE_GAZE)->set_length_s(2.5);
  // The sip's gaze may still hold the lock at 4.5 s: priority 1 takes it over (R31).
  pb::ActionRequest* glance =
      addLook(addPeriod(action, "lower", 4.5, true), "companion", pb::GLANCE_GLANCE);
  glance->set_keep_head_still(true);
  glance->set_priority(1);
  return action;
}

std::string reasonSuffix(pb::Reason reason) {
  if (reason == pb::REASON_UNSPECIFIED) return "";
  return " (" + ex::shortName(pb::Reason_Name(reason), "REASON_") + ")";
}

}  // namespace

int main(int argc, char** argv) {
  std::string server = "127.0.0.1:50051", world = "drink", token, character = "drinker",
              cup = "can", companion = "friend", requester = "avatar";
  double timeout_s = 15.0;
  CLI::App cli{"action_avatar: start a drink action (R33) and play its clips as its periods start"};
  cli.add_option("--server", server, "HOST:PORT of gazecast-server")->capture_default_str();
  cli.add_option("--world", world, "the world of the character")->capture_default_str();
  cli.add_option("--token", token, "the world's access token")->required();
  cli.add_option("--character", character, "the avatar's character")->capture_default_str();
  cli.add_option("--cup", cup, "object id bound to the target \"cup\"")->capture_default_str();
  cli.add_option("--companion", companion, "character id bound to the target \"companion\"")
      ->capture_default_str();
  cli.add_option("--requester", requester, "who hears the action's own events (\"\": action:drink)")
      ->capture_default_str();
  cli.add_option("--timeout-s", timeout_s, "give up (and stop the action) after this long")
      ->check(CLI::Range(0.5, 3600.0));
  CLI11_PARSE(cli, argc, argv);

  ex::Client client(server);
  client.useWorld(world, token);
  const std::string action_requester = std::string("action:") + kAction;

  // Watch first, and wait for its initial state: events from then on are never lost, so
  // the ACTION_STARTED of the StartAction below reaches us.
  pb::WatchRequest watch;
  watch.set_world_id(world);
  watch.add_character_ids(character);
  // The action's own events go to the requester ("" : action:drink), its looks' to action:drink.
  if (!requester.empty()) watch.add_requesters(requester);
  watch.add_requesters(action_requester);
  watch.set_rate_hz(20.0);  // frames are not needed; events all arrive
  auto context = client.context(std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)));
  auto reader = client.stub().Watch(context.get(), watch);
  pb::WatchResponse message;
  if (!reader->Read(&message)) {
    const grpc::Status status = reader->Finish();
    std::cerr << "action_avatar: Watch: " << status.error_message() << "\n";
    return 1;
  }

  try {
    pb::DefineActionRequest define;
    define.set_world_id(world);
    *define.mutable_action() = drinkTemplate();
    const auto defined = client.call("DefineAction", &pb::Gazecast::Stub::DefineAction, define);
    std::printf("defined %s%s at tick %lld\n", kAction, defined.replaced() ? " (replaced)" : "",
                static_cast<long long>(defined.applies_at_tick()));

    pb::StartActionRequest start;
    start.set_world_id(world);
    start.set_character_id(character);
    start.set_action_id(kAction);
    start.set_requester(requester);
    auto& bindings = *start.mutable_bindings();
    bindings["cup"].set_object_id(cup);
    bindings["companion"].mutable_character()->set_character_id(companion);  // R26: its eyes
    const auto started = client.call("StartAction", &pb::Gazecast::Stub::StartAction, start);
    std::printf("started %s on %s at tick %lld: cup=%s, companion=%s\n", kAction, character.c_str(),
                static_cast<long long>(started.applies_at_tick()), cup.c_str(), companion.c_str());
  } catch (const std::exception& e) {
    context->TryCancel();
    reader->Finish();
    std::cerr << "action_avatar: " << e.what() << "\n";
    return 1;
  }

  int result = -1;  // set by the action's terminal event
  do {
    for (const auto& e : message.tick().events()) {
      const auto tick = static_cast<long long>(e.tick());
      if (e.request_id().empty() && e.action_id() == kAction) {  // the action's own event
        switch (e.event()) {
          case pb::EVENT_KIND_ACTION_STARTED:
            // Where a real avatar starts its motion clip (here: the whole action's).
            std::printf("play animation %s at tick %lld\n", kAction, tick);
            break;
          case pb::EVENT_KIND_PERIOD_STARTED:
            std::printf("play animation %s/%s at tick %lld\n", kAction, e.period().c_str(), tick);
            break;
          case pb::EVENT_KIND_ACTION_ENDED:
            std::printf("action %s ended at tick %lld\n", kAction, tick);
            result = 0;
            break;
          case pb::EVENT_KIND_ACTION_CANCELLED:
            std::printf("action %s cancelled at tick %lld%s\n", kAction, tick,
                        reasonSuffix(e.reason()).c_str());
            result = 3;
            break;
          default:
            break;
        }
      } else if (e.requester() == action_requester) {  // one of the action's looks
        std::printf("  look %s: %s%s at tick %lld\n", e.request_id().c_str(),
                    ex::eventName(e.event()).c_str(), reasonSuffix(e.reason()).c_str(), tick);
      }
    }
  } while (result < 0 && reader->Read(&message));
  std::fflush(stdout);

  context->TryCancel();
  const grpc::Status status = reader->Finish();
  if (result >= 0) return result;
  if (status.error_code() != grpc::StatusCode::DEADLINE_EXCEEDED) {
    std::cerr << "action_avatar: Watch: " << status.error_message() << "\n";
    return 1;
  }
  // Not over in time: stop it, so the character does not keep the action (ALREADY_EXISTS).
  std::printf("timed out after %.1f s: stopping %s\n", timeout_s, kAction);
  pb::StopActionRequest stop;
  stop.set_world_id(world);
  stop.set_character_id(character);
  stop.set_action_id(kAction);
  pb::StopActionResponse stopped;
  client.stub().StopAction(client.context().get(), stop, &stopped);  // it may have just ended
  return 3;
}
