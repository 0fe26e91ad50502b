#pragma once
// A scene as the gRPC calls that run it through a STEPPED world, so any client can replay
// a scene over the service and get the simulator's output: the service tests do it
// in-process, client_examples/python/record_stepped.py through gazecast-scene-calls.
// The timing is ScriptPlayer's, the messages are convert's: nothing here decides either.

#include "convert.hpp"
#include "runner.hpp"
#include "scene.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gazecast::app {

/// CreateWorld (STEPPED, the run's seed and tick rate), the scene's setup (one PushSnapshot
/// per object, one AddCharacter per character), then ticks 0..last_tick as Step calls with
/// return_frames of at most `max_step_ticks` ticks each, every script step's call placed
/// before the tick the simulator applies it in. No DeleteWorld: the caller ends the world.
std::vector<convert::Call> sceneCalls(const Scene& scene, const RunSettings& settings,
                                      const std::string& world_id,
                                      std::uint32_t max_step_ticks = 600);

/// One call as a JSON line: {"rpc":"Immediate","request":{...}} (the protobuf JSON mapping,
/// proto field names).
std::string callJson(const convert::Call& call);

}  // namespace gazecast::app
