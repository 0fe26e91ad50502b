// The scene parser, part two: R33's action templates (a scene's "actions", the
// define_action step, --actions-dir files) and the action steps.

#include "scene.hpp"
#include "scene_json.hpp"
#include "scene_parts.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace gazecast {
namespace {

using namespace scene_json;
using namespace scene_parts;

// R33: {"immediate" | "monitor" | "purge": {...}} on one of `targets`.
ActionRequest parseActionRequest(const Node& node, const std::vector<std::string>& targets) {
  if (!node.json().is_object() || node.json().size() != 1)
    node.failType("an object with one key (\"immediate\", \"monitor\" or \"purge\")");
  node.requireObject({"immediate", "monitor", "purge"});
  const std::string_view kind = node.oneOf({"immediate", "monitor", "purge"});
  const Node body = node.get(kind);
  ActionRequest r;
  if (kind == "purge") {
    r.kind = ActionRequest::Kind::kPurge;
    body.requireObject({"target"});
  } else if (kind == "monitor") {
    r.kind = ActionRequest::Kind::kMonitor;
    body.requireObject({"target", "glance", "keep_head_still", "interval_s", "max_times",
                        "min_distance_m", "length_s"});
  } else {
    body.requireObject(
        {"target", "glance", "keep_head_still", "min_distance_m", "priority", "length_s"});
  }
  if (std::optional<Node> target = body.find("target")) {
    r.target = target->nonEmptyString();
    if (std::find(targets.begin(), targets.end(), r.target) == targets.end())
      target->fail("unknown target " + inQuotes(r.target) + " (not in the action's \"targets\")");
  } else if (kind != "purge") {
    body.fail("missing key \"target\"");
  }
  if (std::optional<Node> glance = body.find("glance")) r.glance = parseGlance(*glance);
  r.keep_head_still = optionalBool(body, "keep_head_still", false);
  if (std::optional<Node> interval = body.find("interval_s"))
    r.interval_s = interval->numberAtLeast(0.0);
  if (std::optional<Node> max_times = body.find("max_times"))
    r.max_times = max_times->intIn(1, kMaxMonitorTimes);
  r.min_distance_m = optionalNumber(body, "min_distance_m", r.min_distance_m);
  if (std::optional<Node> priority = body.find("priority"))
    r.priority = priority->intIn(-kMaxPriority, kMaxPriority);
  if (std::optional<Node> length = body.find("length_s")) {
    r.length_s = length->numberAbove(0.0);
    if (*r.length_s > kMaxLookLengthS) length->fail("must be at most 3600");
  }
  return r;
}

// R33: "bindings": {"cup": "can", "companion": {"character": "ann"}}: a name is an object's
// or, when a character has it, the character's; an object spells out any target.
std::vector<std::pair<std::string, Target>> parseBindings(const Node& node,
                                                          const std::set<std::string>& characters) {
  std::vector<std::pair<std::string, Target>> bindings;
  if (!node.json().is_object()) node.failType("an object of target name -> target");
  for (const auto& [name, value] : node.json().items()) {
    const Node binding = *node.find(name);
    if (binding.json().is_string()) {
      std::string id = binding.nonEmptyString();
      bindings.emplace_back(name, characters.contains(id) ? Target::character(std::move(id))
                                                          : Target::object(std::move(id)));
    } else {
      bindings.emplace_back(name, parseTarget(binding));
    }
  }
  return bindings;
}

}  // namespace

namespace scene_parts {

// R33: {"name", "targets", "periods": [{"name", "at_s", "keep_head_still", "requests"}],
// "duration_s"}; what the core would refuse is named here by its JSON pointer.
ActionTemplate parseActionTemplate(const Node& node) {
  node.requireObject({"name", "targets", "periods", "duration_s"});
  ActionTemplate t;
  t.name = node.get("name").nonEmptyString();
  if (std::optional<Node> targets = node.find("targets")) {
    for (const Node& target : targets->elements()) {
      std::string name = target.nonEmptyString();
      if (std::find(t.targets.begin(), t.targets.end(), name) != t.targets.end())
        target.fail("target " + inQuotes(name) + " listed twice");
      t.targets.push_back(std::move(name));
    }
  }
  std::optional<double> last_at;
  for (const Node& period_node : node.get("periods").elements()) {
    period_node.requireObject({"name", "at_s", "keep_head_still", "requests"});
    ActionPeriod p;
    p.name = period_node.get("name").nonEmptyString();
    for (const ActionPeriod& earlier : t.periods) {
      if (earlier.name == p.name) period_node.get("name").fail("period name used twice");
    }
    if (std::optional<Node> at = period_node.find("at_s")) {
      p.at_s = at->numberIn(0.0, kMaxActionTimeS);
      if (last_at && *p.at_s < *last_at)
        at->fail("before the period before it (periods are listed in the order they start)");
      last_at = p.at_s;
    }
    p.keep_head_still = optionalBool(period_node, "keep_head_still", false);
    if (std::optional<Node> requests = period_node.find("requests")) {
      for (const Node& r : requests->elements())
        p.requests.push_back(parseActionRequest(r, t.targets));
    }
    t.periods.push_back(std::move(p));
  }
  if (std::optional<Node> duration = node.find("duration_s")) {
    t.duration_s = duration->numberAbove(0.0);
    if (*t.duration_s > kMaxActionTimeS) duration->fail("must be at most 3600");
    if (last_at && *t.duration_s < *last_at) duration->fail("ends before the last period starts");
  }
  if (Status s = checkActionTemplate(t); !s.ok()) node.fail(s.message());
  return t;
}

// R33: start_action {"action", "requester", "bindings"}; advance_action and stop_action
// {"action"} or the action's name alone. "action_id" is taken for "action".
Command parseActionStep(std::string_view kind, const Node& body, const std::string& character,
                        const std::set<std::string>& characters) {
  if (kind == "define_action") return cmd::DefineAction{parseActionTemplate(body)};
  const auto nameOf = [](const Node& n) {
    n.requireObject({"action", "action_id", "requester", "bindings"});
    const std::string_view key = n.oneOf({"action", "action_id"});
    return n.get(key).nonEmptyString();
  };
  if (kind == "start_action") {
    body.requireObject({"action", "action_id", "requester", "bindings"});
    cmd::StartAction c;
    c.character = character;
    c.action = nameOf(body);
    if (std::optional<Node> requester = body.find("requester"))
      c.requester = requester->nonEmptyString();
    if (std::optional<Node> bindings = body.find("bindings"))
      c.bindings = parseBindings(*bindings, characters);
    return c;
  }
  std::string name;
  if (body.json().is_string()) {
    name = body.nonEmptyString();
  } else {
    body.requireObject({"action", "action_id"});
    name = nameOf(body);
  }
  if (kind == "advance_action") return cmd::AdvanceAction{character, name};
  return cmd::StopAction{character, name};
}
}  // namespace scene_parts

using namespace scene_json;
using scene_parts::parseActionTemplate;

std::variant<std::vector<ActionTemplate>, std::string> parseActionTemplates(
    std::string_view json_text, std::string_view source_name) {
  const std::string source(source_name);
  std::variant<Json, std::string> document = parseStrict(json_text, source);
  if (auto* error = std::get_if<std::string>(&document)) return std::move(*error);
  try {
    const Node root(std::get<Json>(document), "");
    std::vector<ActionTemplate> list;
    if (root.json().is_array()) {
      for (const Node& node : root.elements()) list.push_back(parseActionTemplate(node));
    } else {
      list.push_back(parseActionTemplate(root));
    }
    return list;
  } catch (const Failure& failure) {
    return source + ": " + (failure.pointer.empty() ? "/" : failure.pointer) + ": " +
           failure.problem;
  }
}

std::variant<std::vector<std::filesystem::path>, std::string> jsonFilesIn(
    const std::string& directory, std::string_view what) {
  std::error_code error;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  if (error) return std::string(what) + " directory '" + directory + "': " + error.message();
  std::sort(files.begin(), files.end());
  return files;
}

std::variant<std::vector<ActionTemplate>, std::string> loadActionsDir(
    const std::string& directory) {
  auto listed = jsonFilesIn(directory, "actions");
  if (auto* error = std::get_if<std::string>(&listed)) return *error;
  const auto& files = std::get<std::vector<std::filesystem::path>>(listed);
  std::vector<ActionTemplate> all;
  std::map<std::string, std::string> defined_in;
  for (const auto& path : files) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in && !in.eof()) return path.string() + ": cannot read";
    auto parsed = parseActionTemplates(text.str(), path.string());
    if (auto* e = std::get_if<std::string>(&parsed)) return std::move(*e);
    for (ActionTemplate& action : std::get<std::vector<ActionTemplate>>(parsed)) {
      const auto [it, fresh] = defined_in.emplace(action.name, path.string());
      if (!fresh)
        return path.string() + ": action " + inQuotes(action.name) + " is also defined in " +
               it->second;
      all.push_back(std::move(action));
    }
  }
  return all;
}
}  // namespace gazecast
