#pragma once
// The request fuzzer's paths, one per request type, in the order the input's first byte
// picks them; the seed writer (seed_writer.cpp) makes its seeds with the same table.

#include "checkpoint.hpp"
#include "command_stream.hpp"
#include "convert.hpp"
#include "raw_calls.hpp"

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace gazecast::fuzz {

namespace pb = ::gazecast::v1;
using namespace gazecast::testing;  // NOLINT: the test helpers

// The live world every input starts from: two characters, four objects (one moving, one
// tagged), a live immediate request and a monitor, and two people in headsets (R36: p0's
// eyes tracked, p1's head only), each with a pose; saved once, restored per input.
inline const std::string& baseWorld() {
  static const std::string saved = [] {
    World world(WorldDef{11, 60.0});
    (void)putObject(world, sphereAt("o0", {0, 1.5, 5}));
    ObjectState moving = sphereAt("o1", {2, 1.2, 8});
    moving.velocity_m_s = {0, 0, -2};
    (void)putObject(world, moving);
    ObjectState tagged = sphereAt("o2", {-3, 1, 6});
    tagged.tags = {{"ball", 1.0}};
    (void)putObject(world, tagged);
    (void)putObject(world, sphereAt("o3", {1, 0.5, 3}));
    for (const char* id : {"c0", "c1"}) {
      CharacterDef def;
      def.id = id;
      def.controllers = defaultControllers();
      (void)addCharacter(world, def);
    }
    for (const char* id : {"p0", "p1"}) {
      CharacterDef def;
      def.id = id;
      def.body.position_m = {id[1] == '0' ? 1.0 : -1.0, 0, 0};
      def.tracking = {true, id[1] == '0', EyePrivacy::kFiltered};
      (void)addCharacter(world, def);
      TrackedPose pose;
      pose.character = id;
      pose.head_position_m = def.body.position_m + Vec3(0, 1.6, 0);
      if (def.tracking.eyes) pose.left_eye_dir = pose.right_eye_dir = Vec3(0, 0, 1);
      (void)world.apply(cmd::Snapshot::tracking(pose));
    }
    (void)submitImmediate(world, "c0", objectRequest("i0", "o0"));
    (void)submitMonitor(world, "c1", objectRequest("m0", "o1"));
    // R33: an action "look" (target "it"), under way on c1, waiting for AdvanceAction.
    ActionRequest gaze;
    gaze.target = "it";
    ActionTemplate look{"look", {"it"}, {}, std::nullopt};
    look.periods = {{"see", 0.0, false, {gaze}}, {"hold", std::nullopt, true, {gaze}}};
    (void)world.apply(cmd::DefineAction{look});
    (void)world.apply(cmd::StartAction{"c1", "look", "act", {{"it", Target::object("o3")}}});
    for (int tick = 0; tick < 5; ++tick) world.step();
    return world.save();
  }();
  return saved;
}

inline World freshWorld() { return std::get<World>(World::restore(baseWorld())); }

template <typename Message>
bool parsed(const std::string& bytes, Message& message) {
  grpc::Slice slice(bytes);
  const grpc::ByteBuffer buffer(&slice, 1);
  return service::parseMessage(buffer, message).ok();
}

// Applies what a request converts to, as the service's handler does, and steps once.
template <typename Request, typename Convert>
void applyRequest(const std::string& bytes, Convert convert) {
  Request request;
  if (!parsed(bytes, request)) return;
  World world = freshWorld();
  auto command = convert(request);
  if (auto* c = std::get_if<0>(&command)) (void)world.apply(std::move(*c));
  world.step();
}

template <typename Request>
void parseOnly(const std::string& bytes) {
  Request request;
  (void)parsed(bytes, request);
}

// The profile a preset names, as the service looks it up ("" is the default).
inline std::optional<Profile> presetOf(const std::string& name) {
  return convert::namedPreset(name);
}

inline void restoreAndStep(std::string_view saved) {
  auto restored = World::restore(saved);
  if (auto* world = std::get_if<World>(&restored)) {
    for (int tick = 0; tick < 3; ++tick) world->step();
    (void)world->end(Reason::kShutdown);
  }
}

/// One request type's path: the RPC it is the request of ("restore" for a saved world's
/// payload), and what is done with the message bytes.
struct RequestPath {
  std::string rpc;
  std::function<void(const std::string&)> run;
};

inline const std::vector<RequestPath>& requestPaths() {
  static const std::vector<RequestPath> all = {
      {"AddCharacter",
       [](const std::string& b) {
         applyRequest<pb::AddCharacterRequest>(b, [](const pb::AddCharacterRequest& r) {
           const auto base = presetOf(r.preset());
           return base ? convert::toCommand(r, *base)
                       : convert::Converted<cmd::AddCharacter>(Status::invalid("preset"));
         });
       }},
      {"UpdateProfile",
       [](const std::string& b) {
         applyRequest<pb::UpdateProfileRequest>(b, [](const pb::UpdateProfileRequest& r) {
           std::optional<Profile> base;
           if (!r.preset().empty()) base = presetOf(r.preset());
           return r.preset().empty() || base
                      ? convert::toCommand(r, base)
                      : convert::Converted<cmd::SetProfile>(Status::invalid("preset"));
         });
       }},
      {"SetControllers",
       [](const std::string& b) {
         applyRequest<pb::SetControllersRequest>(
             b, [](const pb::SetControllersRequest& r) { return convert::toCommand(r); });
       }},
      {"RemoveCharacter",
       [](const std::string& b) {
         applyRequest<pb::RemoveCharacterRequest>(
             b, [](const pb::RemoveCharacterRequest& r) { return convert::toCommand(r); });
       }},
      {"PushSnapshot",
       [](const std::string& b) {
         applyRequest<pb::PushSnapshotRequest>(
             b, [](const pb::PushSnapshotRequest& r) { return convert::toCommand(r); });
       }},
      {"StreamSnapshots",
       [](const std::string& b) {
         applyRequest<pb::StreamSnapshotsRequest>(b, [](const pb::StreamSnapshotsRequest& r) {
           return convert::toCommand(r.snapshot());
         });
       }},
      {"Immediate",
       [](const std::string& b) {
         applyRequest<pb::ImmediateRequest>(
             b, [](const pb::ImmediateRequest& r) { return convert::toCommand(r); });
       }},
      {"Monitor",
       [](const std::string& b) {
         applyRequest<pb::MonitorRequest>(
             b, [](const pb::MonitorRequest& r) { return convert::toCommand(r); });
       }},
      {"Purge",
       [](const std::string& b) {
         applyRequest<pb::PurgeRequest>(
             b, [](const pb::PurgeRequest& r) { return convert::toCommand(r); });
       }},
      {"ImportWorld",
       [](const std::string& b) {
         pb::ImportWorldRequest request;
         if (!parsed(b, request)) return;
         auto checkpoint = service::decodeCheckpoint(request.checkpoint());
         if (auto* c = std::get_if<service::Checkpoint>(&checkpoint)) restoreAndStep(c->world);
       }},
      {"restore",
       [](const std::string& payload) {
         // World::save's layout: magic and version (8 bytes), size, payload, checksum.
         std::string saved = baseWorld().substr(0, 8);
         const auto size = static_cast<std::uint64_t>(payload.size());
         saved.append(reinterpret_cast<const char*>(&size), sizeof size);
         saved += payload;
         const std::uint64_t checksum = checksum64(payload);
         saved.append(reinterpret_cast<const char*>(&checksum), sizeof checksum);
         restoreAndStep(saved);
       }},
      {"CreateWorld", [](const std::string& b) { parseOnly<pb::CreateWorldRequest>(b); }},
      {"DeleteWorld", [](const std::string& b) { parseOnly<pb::DeleteWorldRequest>(b); }},
      {"GetWorld", [](const std::string& b) { parseOnly<pb::GetWorldRequest>(b); }},
      {"ListWorlds", [](const std::string& b) { parseOnly<pb::ListWorldsRequest>(b); }},
      {"ExportWorld", [](const std::string& b) { parseOnly<pb::ExportWorldRequest>(b); }},
      {"Step", [](const std::string& b) { parseOnly<pb::StepRequest>(b); }},
      {"Watch", [](const std::string& b) { parseOnly<pb::WatchRequest>(b); }},
      // Later additions go last, so the seeds' first bytes keep naming the same paths.
      {"StartConversation",
       [](const std::string& b) {
         applyRequest<pb::StartConversationRequest>(
             b, [](const pb::StartConversationRequest& r) { return convert::toCommand(r); });
       }},
      {"SetSpeaker",
       [](const std::string& b) {
         applyRequest<pb::SetSpeakerRequest>(
             b, [](const pb::SetSpeakerRequest& r) { return convert::toCommand(r); });
       }},
      {"EndConversation",
       [](const std::string& b) {
         applyRequest<pb::EndConversationRequest>(
             b, [](const pb::EndConversationRequest& r) { return convert::toCommand(r); });
       }},
      {"DefineAction",
       [](const std::string& b) {
         applyRequest<pb::DefineActionRequest>(
             b, [](const pb::DefineActionRequest& r) { return convert::toCommand(r); });
       }},
      {"StartAction",
       [](const std::string& b) {
         applyRequest<pb::StartActionRequest>(
             b, [](const pb::StartActionRequest& r) { return convert::toCommand(r); });
       }},
      {"AdvanceAction",
       [](const std::string& b) {
         applyRequest<pb::AdvanceActionRequest>(
             b, [](const pb::AdvanceActionRequest& r) { return convert::toCommand(r); });
       }},
      {"StopAction",
       [](const std::string& b) {
         applyRequest<pb::StopActionRequest>(
             b, [](const pb::StopActionRequest& r) { return convert::toCommand(r); });
       }},
  };
  return all;
}

}  // namespace gazecast::fuzz
