#pragma once
// The scene parser's parts shared by its files: scene.cpp (the scene and its script),
// scene_characters.cpp (characters, controllers, tags) and scene_actions.cpp (R33's
// templates and action steps). Errors are scene_json::Failure, naming the JSON pointer.

#include "scene_json.hpp"

#include "gazecast/action.hpp"
#include "gazecast/command.hpp"
#include "gazecast/types.hpp"

#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gazecast::scene_parts {

Target parseTarget(const scene_json::Node& node);
/// "GLANCE", "GAZE" or "DONT_CARE", in any case.
Glance parseGlance(const scene_json::Node& node);

/// An object's or a character's (R27) "tags": name -> value in [0, 1] (scene_characters.cpp).
std::vector<std::pair<std::string, double>> parseTags(const scene_json::Node& node);
/// R17: [{"interest": {}}, {"tag": {"name": ...}}, {"react": {...}}, ...].
std::vector<ControllerSpec> parseControllers(const scene_json::Node& node);
/// A character of "characters"; `object_ids` are the scene's objects (for "aware_of").
CharacterDef parseCharacter(const scene_json::Node& node, const std::set<std::string>& object_ids);

/// R33: {"name", "targets", "periods": [...], "duration_s"}.
ActionTemplate parseActionTemplate(const scene_json::Node& node);
/// R33: the define_action, start_action, advance_action and stop_action steps' commands.
Command parseActionStep(std::string_view kind, const scene_json::Node& body,
                        const std::string& character, const std::set<std::string>& characters);

}  // namespace gazecast::scene_parts
