#pragma once
/// Scene files for the offline simulator: a world definition, objects, characters and a
/// timed script of requests and snapshot changes. The format is described in
/// scenes/README.md; the parser is strict (unknown keys, wrong types, out-of-range numbers
/// and dangling references are errors that name the JSON pointer of the offending value).

#include "gazecast/profile.hpp"
#include "gazecast/types.hpp"
#include "gazecast/world.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace gazecast {

/// Limits the scene format adds to the core's own.
inline constexpr double kSceneMinTickHz = 1.0;
inline constexpr double kSceneMaxTickHz = 1000.0;
inline constexpr double kSceneMaxDurationS = 1e6;  ///< keeps the tick count far from overflow
/// Slack when comparing a step's at_s with a tick's time, so that at_s = 0.1 applies at
/// tick 6 of 60 Hz although 6 / 60.0 is not exactly 0.1.
inline constexpr double kSceneTimeEpsilonS = 1e-9;

/// One timed step of a scene's script. Steps apply before the first tick n with
/// n / tick_hz >= at_s, in (at_s, file_index) order.
struct ScriptStep {
  struct Immediate {
    std::string character;
    Request request;
  };
  struct Monitor {
    std::string character;
    Request request;
  };
  struct Purge {
    std::string character;
    PurgeFilter filter;
  };
  struct SetObject {
    ObjectState object;  ///< the whole new state (an upsert)
  };
  struct RemoveObject {
    std::string id;
  };
  /// A partial body pose: only the fields given replace the current pose.
  struct SetBody {
    std::string character;
    std::optional<Vec3> position_m;  ///< when absent: the dead-reckoned current position
    std::optional<double> heading_deg;
    std::optional<Vec3> velocity_m_s;
    std::optional<double> eye_height_m;
    std::optional<double> ipd_m;
    /// `current` with the given fields replaced.
    BodyPose applyTo(BodyPose current) const;
  };
  /// Replaces a character's controllers (R17).
  struct SetControllers {
    std::string character;
    std::vector<ControllerSpec> controllers;
  };
  using Action =
      std::variant<Immediate, Monitor, Purge, SetObject, RemoveObject, SetBody, SetControllers>;

  double at_s = 0.0;           ///< [Limit: >= 0]
  std::size_t file_index = 0;  ///< index in the file's "script" array
  Action action;
};

struct Scene {
  std::string source;  ///< the name errors and warnings cite (usually the file path)
  WorldDef world;
  double duration_s = 30.0;  ///< [Limit: > 0]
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

/// The place a script step came from, for messages: "SOURCE: /script/N".
std::string stepPlace(const Scene& scene, const ScriptStep& step);

}  // namespace gazecast
