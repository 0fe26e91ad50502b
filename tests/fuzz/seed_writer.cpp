// Writes the fuzz targets' seed corpora (committed in corpus/): every shipped scene for the
// scene fuzzer; for the request fuzzer, the calls that replay each scene (its first byte
// picking the path, as request_paths.hpp orders them), a saved world's payload and an
// ImportWorld of it; for the sequence fuzzer, random byte strings of a few lengths.
//   seed_writer SCENES_DIR CORPUS_DIR

#include "common/rng.hpp"
#include "request_paths.hpp"
#include "scene_calls.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

namespace {

namespace fs = std::filesystem;
using gazecast::fuzz::requestPaths;

void write(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// The request fuzzer's input for `rpc`'s message `bytes`.
std::string requestInput(const std::string& rpc, const std::string& bytes) {
  const auto& paths = requestPaths();
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (paths[i].rpc == rpc) return std::string(1, static_cast<char>(i)) + bytes;
  }
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: seed_writer SCENES_DIR CORPUS_DIR\n";
    return 2;
  }
  const fs::path scenes = argv[1], corpus = argv[2];
  for (const char* target : {"scene_fuzzer", "request_fuzzer", "sequence_fuzzer"}) {
    fs::remove_all(corpus / target);
    fs::create_directories(corpus / target);
  }
  std::set<std::string> written;
  std::map<std::string, int> per_rpc;  // a few of each kind: Step calls repeat
  std::set<fs::path> scene_files;
  for (const auto& entry : fs::directory_iterator(scenes)) {
    if (entry.path().extension() == ".json") scene_files.insert(entry.path());
  }
  // Scenes past this size (a generated script of poses) are left out of the scene fuzzer's
  // seeds: libFuzzer's inputs would grow to their size, and a hundred times slower.
  constexpr std::uintmax_t kLargestSceneSeed = 16 * 1024;
  for (const fs::path& file : scene_files) {
    if (fs::file_size(file) <= kLargestSceneSeed)
      fs::copy_file(file, corpus / "scene_fuzzer" / file.filename());
    auto loaded = gazecast::loadSceneFile(file.string());
    const auto& scene = std::get<gazecast::Scene>(loaded);
    auto settings = gazecast::resolveRunSettings(scene, {});
    for (const auto& call :
         gazecast::app::sceneCalls(scene, std::get<gazecast::RunSettings>(settings), "w")) {
      const std::string input = requestInput(call.rpc, call.request->SerializeAsString());
      if (input.empty() || per_rpc[call.rpc] >= 6 || !written.insert(input).second) continue;
      write(corpus / "request_fuzzer" / (call.rpc + "-" + std::to_string(per_rpc[call.rpc]++)),
            input);
    }
  }
  // R36: a small scene with people in headsets and their poses, for the scene fuzzer.
  write(corpus / "scene_fuzzer" / "tracked.json", R"({"seed": 3, "tick_hz": 30, "duration_s": 1,
  "objects": [{"id": "cup", "position": [0, 1, 2], "shape": {"sphere": {"radius": 0.1}}}],
  "characters": [
    {"id": "ann", "position": [0, 0, 0], "tracking": {"head": true, "eyes": true, "eye_privacy": "RAW"}},
    {"id": "bo", "position": [1, 0, 2], "heading_deg": 180, "tracking": {"head": true}}
  ],
  "script": [
    {"at_s": 0, "character": "ann", "tracked_pose": {"head_position_m": [0, 1.6, 0],
     "head_orientation": [0, 0.2588, 0, 0.9659], "left_eye_dir": [0, 0, 1],
     "right_eye_dir": [0.6, 0, 0.8], "left_lid": 0.1}},
    {"at_s": 0.5, "character": "bo", "tracked_pose": {"t_s": 0.5, "head_position_m": [1, 1.7, 2],
     "head_orientation": [0, 1, 0, 0]}},
    {"at_s": 0.6, "character": "ann", "immediate": {"id": "look", "target": {"character": "bo"}}}
  ]})");
  // Calls on the fuzzers' own world (request_paths.hpp: c0, c1, o0..o3), one of each kind
  // the scenes do not make.
  namespace pb = gazecast::v1;
  const auto seed = [&](const std::string& rpc, const google::protobuf::Message& message) {
    write(corpus / "request_fuzzer" / (rpc + "-own"),
          requestInput(rpc, message.SerializeAsString()));
  };
  pb::ImmediateRequest immediate;
  immediate.set_world_id("w");
  immediate.set_character_id("c0");
  immediate.set_request_id("i1");
  immediate.set_requester("nav");
  immediate.mutable_target()->set_object_id("o1");
  immediate.set_glance(pb::GLANCE_GLANCE);
  seed("Immediate", immediate);
  pb::MonitorRequest monitor;
  monitor.set_world_id("w");
  monitor.set_character_id("c1");
  monitor.set_request_id("m1");
  monitor.mutable_target()->mutable_location_m()->set_z(4);
  seed("Monitor", monitor);
  pb::PurgeRequest purge;
  purge.set_world_id("w");
  purge.set_character_id("c1");
  purge.set_request_id("m0");
  seed("Purge", purge);
  pb::UpdateProfileRequest profile;
  profile.set_world_id("w");
  profile.set_character_id("c0");
  profile.set_preset("default");
  seed("UpdateProfile", profile);
  pb::RemoveCharacterRequest remove;
  remove.set_world_id("w");
  remove.set_character_id("c1");
  seed("RemoveCharacter", remove);
  pb::StreamSnapshotsRequest streamed;
  streamed.mutable_snapshot()->set_world_id("w");
  streamed.mutable_snapshot()->add_removed_object_ids("o2");
  auto* cup = streamed.mutable_snapshot()->add_objects();
  cup->set_id("o0");
  cup->mutable_position_m()->set_z(3);
  cup->mutable_shape()->mutable_sphere()->set_radius_m(0.1);
  seed("StreamSnapshots", streamed);
  // R36: poses for the base world's people in headsets: p0 with its eyes, p1 its head alone.
  pb::PushSnapshotRequest posed;
  posed.set_world_id("w");
  posed.set_kind(pb::SNAPSHOT_KIND_DELTA);
  for (const char* id : {"p0", "p1"}) {
    auto* pose = posed.add_tracked_poses();
    pose->set_character_id(id);
    pose->set_t_s(0.5);
    pose->mutable_head_position_m()->set_y(1.6);
    pose->mutable_head_orientation()->set_y(0.2588190451);
    pose->mutable_head_orientation()->set_w(0.9659258263);
    if (id[1] == '0') {
      pose->mutable_left_eye_dir()->set_z(1.0);
      pose->mutable_right_eye_dir()->set_x(0.6);
      pose->mutable_right_eye_dir()->set_z(0.8);
      pose->set_left_lid(0.2);
    }
  }
  write(corpus / "request_fuzzer" / "PushSnapshot-tracked",
        requestInput("PushSnapshot", posed.SerializeAsString()));
  pb::StreamSnapshotsRequest streamed_pose;
  *streamed_pose.mutable_snapshot() = posed;
  write(corpus / "request_fuzzer" / "StreamSnapshots-tracked",
        requestInput("StreamSnapshots", streamed_pose.SerializeAsString()));
  pb::AddCharacterRequest person;
  person.set_world_id("w");
  person.set_character_id("p2");
  person.mutable_tracking()->set_head(true);
  person.mutable_tracking()->set_eyes(true);
  person.mutable_tracking()->set_eye_privacy(pb::EYE_PRIVACY_RAW);
  write(corpus / "request_fuzzer" / "AddCharacter-tracked",
        requestInput("AddCharacter", person.SerializeAsString()));
  pb::GetWorldRequest get;
  get.set_world_id("w");
  get.set_include_state(true);
  seed("GetWorld", get);
  pb::DeleteWorldRequest deleted;
  deleted.set_world_id("w");
  seed("DeleteWorld", deleted);
  seed("ListWorlds", pb::ListWorldsRequest());
  pb::ExportWorldRequest exported;
  exported.set_world_id("w");
  seed("ExportWorld", exported);
  pb::WatchRequest watch;
  watch.set_world_id("w");
  watch.add_character_ids("c0");
  watch.add_requesters("nav");
  watch.set_rate_hz(30);
  seed("Watch", watch);

  pb::StartActionRequest act;  // R33: the base world's "look" on c0
  act.set_world_id("w");
  act.set_character_id("c0");
  act.set_action_id("look");
  (*act.mutable_bindings())["it"].set_object_id("o2");
  seed("StartAction", act);
  pb::AdvanceActionRequest advance;
  advance.set_world_id("w");
  advance.set_character_id("c1");
  advance.set_action_id("look");
  seed("AdvanceAction", advance);
  pb::StopActionRequest stop;
  stop.set_world_id("w");
  stop.set_character_id("c1");
  stop.set_action_id("look");
  seed("StopAction", stop);

  // A saved world: its payload for "restore", and as a checkpoint for ImportWorld.
  const std::string& saved = gazecast::fuzz::baseWorld();
  write(corpus / "request_fuzzer" / "restore-0",
        requestInput("restore", saved.substr(16, saved.size() - 24)));
  gazecast::v1::ImportWorldRequest import;
  import.set_checkpoint(gazecast::service::encodeCheckpoint(
      {"w", "token", gazecast::service::ClockMode::kStepped, saved}));
  write(corpus / "request_fuzzer" / "ImportWorld-0",
        requestInput("ImportWorld", import.SerializeAsString()));

  gazecast::Rng rng(1, "fuzz-seeds");
  for (std::size_t length : {8, 16, 32, 64, 128, 256, 512}) {
    for (int n = 0; n < 3; ++n) {
      std::string bytes(length, '\0');
      for (char& b : bytes) b = static_cast<char>(rng.next() & 0xff);
      write(corpus / "sequence_fuzzer" / (std::to_string(length) + "-" + std::to_string(n)), bytes);
    }
  }
  std::cout << "seeds written to " << corpus << "\n";
  return 0;
}
