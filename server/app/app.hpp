#pragma once
// The server process, as a library: flags to options, profile files to presets, a scene to
// a start-up world. main() only wires these to signals.

#include "scene.hpp"
#include "server.hpp"

#include <optional>
#include <string>

namespace gazecast::app {

/// The embedded columns scene (scenes/columns.json).
const char* defaultSceneJson();

/// Loads every *.json file of `directory` as a preset named after the file: a Profile in
/// the protobuf JSON mapping (canonical parameter names), applied over the defaults. An
/// optional "preset" key is not part of it: files hold parameters only.
std::optional<std::string> loadPresets(const std::string& directory,
                                       std::map<std::string, Profile>& presets);

/// Creates a world from a scene (objects, characters and their controllers; the script is
/// not played) and returns its access token (`token` if given), or why it could not.
std::variant<std::string, grpc::Status> createWorldFromScene(service::GazecastService& service,
                                                             const Scene& scene,
                                                             const std::string& world_id,
                                                             bool stepped,
                                                             const std::string& token = {});

}  // namespace gazecast::app
