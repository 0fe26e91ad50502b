#pragma once
/// Scene files for the offline simulator: a world definition, objects, characters and a
/// timed script of requests and snapshot changes. The format is described in
/// scenes/README.md; the parser is strict (unknown keys, wrong types, out-of-range numbers
/// and dangling references are errors that name the JSON pointer of the offending value).

#include "gazecast/action.hpp"
#include "gazecast/command.hpp"
#include "gazecast/profile.hpp"
#include "gazecast/types.hpp"
#include "gazecast/world.hpp"

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace gazecast {

/// Limits the scene format adds to the core's own.
inline constexpr double kSceneMaxDurationS = 1e6;  ///< keeps the tick count far from overflow
/// Slack when comparing a step's at_s with a tick's time, so that at_s = 0.1 applies at
/// tick 6 of 60 Hz although 6 / 60.0 is not exactly 0.1.
inline constexpr double kSceneTimeEpsilonS = 1e-9;

/// One timed step of a scene's script: a core command. Steps apply before the first tick
/// n with n / tick_hz >= at_s, in (at_s, file_index) order (ScriptPlayer). The scene's
/// actions map to commands: immediate, monitor and purge to their own; set_object,
/// remove_object and set_body to a delta Snapshot; set_controllers to SetControllers.
struct ScriptStep {
  double at_s = 0.0;           ///< [Limit: >= 0]
  std::size_t file_index = 0;  ///< index in the file's "script" array
  Command command;
};

struct Scene {
  std::string source;  ///< the name errors and warnings cite (usually the file path)
  WorldDef world;
  double duration_s = 30.0;             ///< [Limit: > 0]
  std::vector<ActionTemplate> actions;  ///< R33: defined before anything else
  std::vector<ObjectState> objects;
  std::vector<CharacterDef> characters;
  std::vector<ScriptStep> script;  ///< sorted by (at_s, file_index)
};

/// Parses a scene. On error returns "SOURCE: /json/pointer: problem", or
/// "SOURCE:LINE:COLUMN: invalid JSON: detail" for text that is not JSON.
std::variant<Scene, std::string> parseScene(std::string_view json_text,
                                            std::string_view source_name);

/// Why loadSceneFile failed: the file could not be read, or its content is not a valid scene.
struct SceneFileError {
  enum class Kind { kIo, kInvalid } kind = Kind::kInvalid;
  std::string message;
};

/// Reads and parses a scene file; errors cite the path as given.
std::variant<Scene, SceneFileError> loadSceneFile(const std::string& path);

/// R33: action templates from JSON text: one template object, or an array of them (the
/// format of a scene's "actions"). Errors as parseScene's.
std::variant<std::vector<ActionTemplate>, std::string> parseActionTemplates(
    std::string_view json_text, std::string_view source_name);

/// The *.json files of `directory`, in name order, or an error naming the `what` directory
/// (--actions-dir, the server's --profiles-dir).
std::variant<std::vector<std::filesystem::path>, std::string> jsonFilesIn(
    const std::string& directory, std::string_view what);

/// R33: every *.json file of `directory`, in name order, as parseActionTemplates reads it;
/// a name defined twice is an error naming both files.
std::variant<std::vector<ActionTemplate>, std::string> loadActionsDir(const std::string& directory);

/// The place a script step came from, for messages: "SOURCE: /script/N".
std::string stepPlace(const Scene& scene, const ScriptStep& step);

/// A command that builds a scene's world, with the place in the scene it came from.
struct PlacedCommand {
  std::string place;  ///< "SOURCE: /objects/N" or "SOURCE: /characters/N"
  Command command;
};

/// The commands that build the scene's world before its first tick: one DefineAction per
/// action, one delta Snapshot per object, then one AddCharacter per character, in file order.
std::vector<PlacedCommand> setupCommands(const Scene& scene);

}  // namespace gazecast
