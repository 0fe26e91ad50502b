#include "scene_calls.hpp"

#include "script_player.hpp"

#include <google/protobuf/util/json_util.h>

#include <algorithm>

namespace gazecast::app {

std::vector<convert::Call> sceneCalls(const Scene& scene, const RunSettings& settings,
                                      const std::string& world_id, std::uint32_t max_step_ticks) {
  std::vector<convert::Call> calls;
  auto create = std::make_shared<v1::CreateWorldRequest>();
  create->set_world_id(world_id);
  create->set_seed(settings.world.seed);
  create->set_tick_hz(settings.world.tick_hz);
  create->set_clock(v1::CLOCK_MODE_STEPPED);
  calls.push_back({"CreateWorld", create});
  for (const PlacedCommand& setup : setupCommands(scene)) {
    calls.push_back(convert::toCall(setup.command, world_id));
  }
  ScriptPlayer player(scene.script, settings.world.tick_hz);
  const std::int64_t end = settings.last_tick + 1;  // ticks 0..last_tick
  for (std::int64_t tick = 0; tick < end;) {
    for (const ScriptStep& step : player.dueBefore(tick)) {
      calls.push_back(convert::toCall(step.command, world_id));
    }
    std::int64_t until = std::min(end, tick + max_step_ticks);
    if (const auto due = player.nextDueTick()) until = std::min(until, *due);
    auto step = std::make_shared<v1::StepRequest>();
    step->set_world_id(world_id);
    step->set_ticks(static_cast<std::uint32_t>(until - tick));
    step->set_return_frames(true);
    calls.push_back({"Step", step});
    tick = until;
  }
  return calls;
}

std::string callJson(const convert::Call& call) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  std::string request;
  (void)google::protobuf::util::MessageToJsonString(*call.request, &request, options);
  return R"({"rpc":")" + call.rpc + R"(","request":)" + request + "}";
}

}  // namespace gazecast::app
