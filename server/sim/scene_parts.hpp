#pragma once
// The scene parser's parts shared by its files: scene.cpp (the scene and its script) and
// scene_actions.cpp (R33's templates and action steps). Errors are scene_json::Failure,
// naming the JSON pointer.

#include "scene_json.hpp"

#include "gazecast/action.hpp"
#include "gazecast/command.hpp"
#include "gazecast/types.hpp"

#include <set>
#include <string>
#include <string_view>

namespace gazecast::scene_parts {

Target parseTarget(const scene_json::Node& node);
/// "GLANCE", "GAZE" or "DONT_CARE", in any case.
Glance parseGlance(const scene_json::Node& node);

/// R33: {"name", "targets", "periods": [...], "duration_s"}.
ActionTemplate parseActionTemplate(const scene_json::Node& node);
/// R33: the define_action, start_action, advance_action and stop_action steps' commands.
Command parseActionStep(std::string_view kind, const scene_json::Node& body,
                        const std::string& character, const std::set<std::string>& characters);

}  // namespace gazecast::scene_parts
