#include "scene.hpp"
#include "scene_json.hpp"
#include "scene_parts.hpp"

#include "gazecast/enum_names.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <set>
#include <utility>

namespace gazecast {
namespace {

using namespace scene_json;  // the parser below is written in its terms

Shape parseShape(const Node& node) {
  node.requireObject({"sphere", "box"});
  const std::string_view kind = node.oneOf({"sphere", "box"});
  const Node body = node.get(kind);
  if (kind == "sphere") {
    body.requireObject({"radius"});
    return Sphere{body.get("radius").numberAbove(0.0)};
  }
  body.requireObject({"half_extents"});
  const Node extents = body.get("half_extents");
  const Vec3 h = extents.vec3();
  for (int i = 0; i < 3; ++i) {
    if (!(h[i] > 0.0)) extents.elements()[static_cast<std::size_t>(i)].fail("must be > 0");
  }
  return Box{h};
}

ObjectState parseObject(const Node& node) {
  node.requireObject({"id", "position", "velocity", "shape", "occluder", "interest", "tags"});
  ObjectState object;
  object.id = node.get("id").nonEmptyString();
  object.position_m = node.get("position").vec3();
  object.velocity_m_s = optionalVec3(node, "velocity", Vec3(0.0));
  if (std::optional<Node> shape = node.find("shape")) object.shape = parseShape(*shape);
  object.occluder = optionalBool(node, "occluder", false);
  if (std::optional<Node> interest = node.find("interest")) {
    object.interest = interest->numberIn(0.0, 1.0);
  }
  object.tags = scene_parts::parseTags(node);
  return object;
}

}  // namespace

namespace scene_parts {

using namespace scene_json;

Target parseTarget(const Node& node) {
  node.requireObject({"object", "location", "local", "character", "part"});
  const std::string_view kind = node.oneOf({"object", "location", "local", "character"});
  const Node value = node.get(kind);
  const std::optional<Node> part = node.find("part");
  if (part && kind != "character") part->fail("a part is for character targets");
  if (kind == "character") {  // R26
    const std::optional<CharacterPart> which =
        part ? enumNamed<CharacterPart>(part->string()) : CharacterPart::kEyes;
    if (!which) part->fail("expected \"eyes\", \"head\" or \"body\"");
    return Target::character(value.nonEmptyString(), *which);
  }
  if (kind == "object") return Target::object(value.nonEmptyString());
  const Vec3 p = value.vec3();
  if (kind == "location") return Target::location(p);
  if (p == Vec3(0.0)) value.fail("a local target needs a non-zero direction");
  return Target::local(p);
}

Glance parseGlance(const Node& node) {
  std::string s = node.string();
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  if (const std::optional<Glance> glance = enumNamed<Glance>(s)) return *glance;
  node.fail("expected \"GLANCE\", \"GAZE\" or \"DONT_CARE\"");
}

}  // namespace scene_parts

namespace {

using namespace scene_parts;

// Immediate and monitor requests share one set of keys (the request parameters of
// docs/model.md); interval_s and max_times are validated on both but only a monitor
// uses them. A missing requester defaults to "scene".
Request parseRequest(const Node& node) {
  node.requireObject({"id", "requester", "target", "glance", "interval_s", "max_times",
                      "min_distance_m", "keep_head_still", "priority"});
  Request request;
  request.id = node.get("id").nonEmptyString();
  if (std::optional<Node> requester = node.find("requester")) {
    request.requester = requester->nonEmptyString();
  } else {
    request.requester = "scene";
  }
  request.target = parseTarget(node.get("target"));
  if (std::optional<Node> glance = node.find("glance")) request.glance = parseGlance(*glance);
  request.min_distance_m = optionalNumber(node, "min_distance_m", request.min_distance_m);
  request.keep_head_still = optionalBool(node, "keep_head_still", false);
  if (std::optional<Node> interval = node.find("interval_s")) {
    request.interval_s = interval->numberAtLeast(0.0);
  }
  if (std::optional<Node> max_times = node.find("max_times")) {
    request.max_times = max_times->intAtLeast(1);
  }
  // R31 (immediate requests only; a monitor carries it without use).
  if (std::optional<Node> priority = node.find("priority")) {
    request.priority = priority->intIn(-kMaxPriority, kMaxPriority);
  }
  return request;
}

PurgeFilter parsePurge(const Node& node) {
  node.requireObject({"request", "requester", "target", "by"});
  PurgeFilter filter;
  const std::string_view kind = node.oneOf({"request", "requester", "target"});
  if (kind == "request") {
    filter.by = PurgeFilter::By::kRequest;
    filter.name = node.get(kind).nonEmptyString();
  } else if (kind == "requester") {
    filter.by = PurgeFilter::By::kRequester;
    filter.name = node.get(kind).nonEmptyString();
  } else {
    filter.by = PurgeFilter::By::kTarget;
    filter.target = parseTarget(node.get(kind));
  }
  if (std::optional<Node> by = node.find("by")) filter.purger = by->nonEmptyString();
  return filter;
}

std::string knownCharacter(const Node& node, const std::set<std::string>& characters) {
  std::string id = node.nonEmptyString();
  if (characters.count(id) == 0) node.fail("unknown character " + inQuotes(id));
  return id;
}

PosePatch parseSetBody(const Node& node, const std::set<std::string>& characters) {
  node.requireObject({"character", "position", "heading_deg", "velocity", "eye_height_m", "ipd_m"});
  PosePatch body;
  body.character = knownCharacter(node.get("character"), characters);
  if (std::optional<Node> n = node.find("position")) body.position_m = n->vec3();
  if (std::optional<Node> n = node.find("heading_deg")) body.heading_deg = n->number();
  if (std::optional<Node> n = node.find("velocity")) body.velocity_m_s = n->vec3();
  if (std::optional<Node> n = node.find("eye_height_m")) body.eye_height_m = n->numberAbove(0.0);
  if (std::optional<Node> n = node.find("ipd_m")) body.ipd_m = n->numberIn(0.0, kMaxIpdM);
  return body;
}

// R36 Tracked characters: {"at_s", "character", "tracked_pose": {"t_s", "head_position_m",
// "head_orientation": [x, y, z, w], "left_eye_dir", "right_eye_dir", "left_lid", "right_lid"}};
// t_s defaults to at_s. The world checks the rest (a unit quaternion, unit directions).
TrackedPose parseTrackedPose(const Node& node, std::string character, double at_s) {
  node.requireObject({"t_s", "head_position_m", "head_orientation", "left_eye_dir", "right_eye_dir",
                      "left_lid", "right_lid"});
  TrackedPose pose;
  pose.character = std::move(character);
  pose.t_s = optionalNumber(node, "t_s", at_s);
  pose.head_position_m = node.get("head_position_m").vec3();
  const Node orientation = node.get("head_orientation");
  const std::vector<Node> q = orientation.elements();
  if (q.size() != 4) orientation.fail("must be an array of 4 numbers, x y z w");
  pose.head_orientation = {q[0].number(), q[1].number(), q[2].number(), q[3].number()};
  const double length = std::sqrt(pose.head_orientation.x * pose.head_orientation.x +
                                  pose.head_orientation.y * pose.head_orientation.y +
                                  pose.head_orientation.z * pose.head_orientation.z +
                                  pose.head_orientation.w * pose.head_orientation.w);
  if (std::abs(length - 1.0) > kUnitTolerance)
    orientation.fail("must be a unit quaternion (within 1e-3)");
  for (const auto& [name, dir] : {std::pair{"left_eye_dir", &pose.left_eye_dir},
                                  std::pair{"right_eye_dir", &pose.right_eye_dir}}) {
    if (std::optional<Node> n = node.find(name)) {
      *dir = n->vec3();
      if (std::abs(glm::length(**dir) - 1.0) > kUnitTolerance)
        n->fail("must be a unit vector (within 1e-3)");
    }
  }
  if (std::optional<Node> n = node.find("left_lid")) pose.left_lid = n->numberIn(0.0, 1.0);
  if (std::optional<Node> n = node.find("right_lid")) pose.right_lid = n->numberIn(0.0, 1.0);
  return pose;
}

// R29: {"conversation": {"id", "members", "speaker"}}, {"set_speaker": {"conversation",
// "speaker"}}, {"end_conversation": {"conversation"}}; "speaker" may be "" (nobody).
Command parseConversationStep(std::string_view action, const Node& body,
                              const std::set<std::string>& characters) {
  const auto speakerOf = [&](const Node& n) {
    std::optional<Node> speaker = n.find("speaker");
    if (!speaker || speaker->string().empty()) return std::string();
    return knownCharacter(*speaker, characters);
  };
  if (action == "conversation") {
    body.requireObject({"id", "members", "speaker"});
    cmd::StartConversation c;
    c.conversation = body.get("id").nonEmptyString();
    for (const Node& member : body.get("members").elements())
      c.members.push_back(knownCharacter(member, characters));
    c.speaker = speakerOf(body);
    return c;
  }
  if (action == "set_speaker") {
    body.requireObject({"conversation", "speaker"});
    return cmd::SetSpeaker{body.get("conversation").nonEmptyString(), speakerOf(body)};
  }
  body.requireObject({"conversation"});
  return cmd::EndConversation{body.get("conversation").nonEmptyString()};
}

ScriptStep parseStep(const Node& node, std::size_t index, const std::set<std::string>& characters) {
  const std::initializer_list<std::string_view> kActions = {
      "immediate",     "monitor",         "purge",          "set_object",  "remove_object",
      "set_body",      "set_controllers", "conversation",   "set_speaker", "end_conversation",
      "define_action", "start_action",    "advance_action", "stop_action", "tracked_pose"};
  node.requireObject({"at_s", "character", "immediate", "monitor", "purge", "set_object",
                      "remove_object", "set_body", "set_controllers", "conversation", "set_speaker",
                      "end_conversation", "define_action", "start_action", "advance_action",
                      "stop_action", "tracked_pose"});
  ScriptStep step;
  step.file_index = index;
  step.at_s = node.get("at_s").numberAtLeast(0.0);
  const std::string_view action = node.oneOf(kActions);
  const Node body = node.get(action);
  const bool acts =
      action == "start_action" || action == "advance_action" || action == "stop_action";
  const bool needs_character = action == "immediate" || action == "monitor" || action == "purge" ||
                               action == "tracked_pose" || acts;
  std::string character;
  if (needs_character) {
    character = knownCharacter(node.get("character"), characters);
  } else if (std::optional<Node> stray = node.find("character")) {
    stray->fail("unknown key for a " + std::string(action) + " step" +
                (action == "set_body" || action == "set_controllers"
                     ? " (it goes inside " + inQuotes(action) + ")"
                     : std::string()));
  }

  if (action == "immediate") {
    step.command = cmd::Immediate{character, parseRequest(body)};
  } else if (action == "monitor") {
    step.command = cmd::Monitor{character, parseRequest(body)};
  } else if (action == "purge") {
    step.command = cmd::Purge{character, parsePurge(body)};
  } else if (action == "set_object") {
    step.command = cmd::Snapshot::upserting(parseObject(body));
  } else if (action == "remove_object") {
    step.command = cmd::Snapshot::removing(body.nonEmptyString());
  } else if (action == "set_body") {
    step.command = cmd::Snapshot::posing(parseSetBody(body, characters));
  } else if (action == "tracked_pose") {
    step.command = cmd::Snapshot::tracking(parseTrackedPose(body, character, step.at_s));
  } else if (action == "set_controllers") {
    body.requireObject({"character", "controllers"});
    step.command = cmd::SetControllers{knownCharacter(body.get("character"), characters),
                                       parseControllers(body.get("controllers"))};
  } else if (acts || action == "define_action") {
    step.command = parseActionStep(action, body, character, characters);
  } else {
    step.command = parseConversationStep(action, body, characters);
  }
  return step;
}

Scene parseRoot(const Node& root) {
  root.requireObject(
      {"seed", "tick_hz", "duration_s", "actions", "objects", "characters", "script"});
  Scene scene;
  if (std::optional<Node> seed = root.find("seed")) scene.world.seed = seed->unsignedInteger();
  if (std::optional<Node> hz = root.find("tick_hz")) {
    if (hz->number() <= 0.0) hz->fail("must be > 0");
    scene.world.tick_hz = hz->numberIn(kMinTickHz, kMaxTickHz);
  }
  if (std::optional<Node> duration = root.find("duration_s")) {
    if (duration->number() <= 0.0) duration->fail("must be > 0");
    scene.duration_s = duration->numberIn(0.0, kSceneMaxDurationS);
  }

  if (std::optional<Node> actions = root.find("actions")) {  // R33
    for (const Node& node : actions->elements()) {
      ActionTemplate action = parseActionTemplate(node);
      for (const ActionTemplate& earlier : scene.actions) {
        if (earlier.name == action.name)
          node.get("name").fail("duplicate action " + inQuotes(action.name));
      }
      scene.actions.push_back(std::move(action));
    }
  }

  std::set<std::string> object_ids;
  if (std::optional<Node> objects = root.find("objects")) {
    for (const Node& node : objects->elements()) {
      ObjectState object = parseObject(node);
      if (!object_ids.insert(object.id).second) {
        node.get("id").fail("duplicate object id " + inQuotes(object.id));
      }
      scene.objects.push_back(std::move(object));
    }
  }

  std::set<std::string> character_ids;
  if (std::optional<Node> characters = root.find("characters")) {
    for (const Node& node : characters->elements()) {
      CharacterDef c = parseCharacter(node, object_ids);
      if (!character_ids.insert(c.id).second) {
        node.get("id").fail("duplicate character id " + inQuotes(c.id));
      }
      scene.characters.push_back(std::move(c));
    }
  }

  if (std::optional<Node> script = root.find("script")) {
    const std::vector<Node> steps = script->elements();
    for (std::size_t i = 0; i < steps.size(); ++i) {
      scene.script.push_back(parseStep(steps[i], i, character_ids));
    }
  }
  // Stable: steps at the same time keep their file order.
  std::stable_sort(scene.script.begin(), scene.script.end(),
                   [](const ScriptStep& a, const ScriptStep& b) { return a.at_s < b.at_s; });
  return scene;
}

}  // namespace

std::variant<Scene, std::string> parseScene(std::string_view json_text,
                                            std::string_view source_name) {
  const std::string source(source_name);
  std::variant<Json, std::string> document = parseStrict(json_text, source);
  if (auto* error = std::get_if<std::string>(&document)) return std::move(*error);
  try {
    Scene scene = parseRoot(Node(std::get<Json>(document), ""));
    scene.source = source;
    return scene;
  } catch (const Failure& failure) {
    return source + ": " + (failure.pointer.empty() ? "/" : failure.pointer) + ": " +
           failure.problem;
  }
}

std::variant<Scene, SceneFileError> loadSceneFile(const std::string& path) {
  const auto io_error = [&](int error) {
    return SceneFileError{SceneFileError::Kind::kIo,
                          path + ": cannot read: " + std::strerror(error)};
  };
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return io_error(errno);
  std::string text;
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) text.append(buffer, n);
  const bool failed = std::ferror(file) != 0;
  const int error = errno;
  std::fclose(file);
  if (failed) return io_error(error);

  std::variant<Scene, std::string> parsed = parseScene(text, path);
  if (auto* message = std::get_if<std::string>(&parsed)) {
    return SceneFileError{SceneFileError::Kind::kInvalid, std::move(*message)};
  }
  return std::get<Scene>(std::move(parsed));
}

std::string stepPlace(const Scene& scene, const ScriptStep& step) {
  return scene.source + ": /script/" + std::to_string(step.file_index);
}

std::vector<PlacedCommand> setupCommands(const Scene& scene) {
  std::vector<PlacedCommand> out;
  for (std::size_t i = 0; i < scene.actions.size(); ++i) {  // R33: before the react controllers
    out.push_back(
        {scene.source + ": /actions/" + std::to_string(i), cmd::DefineAction{scene.actions[i]}});
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    out.push_back({scene.source + ": /objects/" + std::to_string(i),
                   cmd::Snapshot::upserting(scene.objects[i])});
  }
  for (std::size_t i = 0; i < scene.characters.size(); ++i) {
    out.push_back({scene.source + ": /characters/" + std::to_string(i),
                   cmd::AddCharacter{scene.characters[i], {}, {}}});
  }
  return out;
}

}  // namespace gazecast
