#include "scene.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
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

using Json = nlohmann::json;

// Thrown inside the parser only, so that deep helpers can give up at once; parseScene
// turns it into the error value.
struct Failure {
  std::string pointer;
  std::string problem;
};

std::string escapeToken(std::string_view token) {
  std::string out;
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string inQuotes(std::string_view s) { return "\"" + std::string(s) + "\""; }

template <typename Names>
std::string joined(const Names& names) {
  std::string out;
  for (std::string_view n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

// Builds the document like nlohmann's own DOM parser, but refuses duplicate keys, which
// nlohmann would resolve silently to the last value.
class StrictDomBuilder {
 public:
  bool null() { return put(Json(nullptr)); }
  bool boolean(bool value) { return put(Json(value)); }
  bool number_integer(Json::number_integer_t value) { return put(Json(value)); }
  bool number_unsigned(Json::number_unsigned_t value) { return put(Json(value)); }
  bool number_float(Json::number_float_t value, const Json::string_t& /*text*/) {
    return put(Json(value));
  }
  bool string(Json::string_t& value) { return put(Json(std::move(value))); }
  bool binary(Json::binary_t& /*value*/) { return false; }  // text JSON has no binary values
  bool start_object(std::size_t /*size*/) { return open(Json::object()); }
  bool end_object() { return close(); }
  bool start_array(std::size_t /*size*/) { return open(Json::array()); }
  bool end_array() { return close(); }
  bool key(Json::string_t& name) {
    const Level& top = stack_.back();
    if (top.value->contains(name)) {
      duplicate_ = Failure{top.pointer + "/" + escapeToken(name), "duplicate key"};
      return false;
    }
    key_ = name;
    return true;
  }
  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const Json::exception& error) {
    syntax_position_ = position;
    syntax_message_ = error.what();
    return false;
  }

  Json& root() { return root_; }
  const std::optional<Failure>& duplicate() const { return duplicate_; }
  std::size_t syntaxPosition() const { return syntax_position_; }
  const std::string& syntaxMessage() const { return syntax_message_; }

 private:
  struct Level {
    Json* value;
    std::string pointer;
  };

  // Stores a value where the parser is; returns the stored value and its pointer.
  Level store(Json value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      return {&root_, ""};
    }
    const Level& top = stack_.back();
    if (top.value->is_array()) {
      top.value->push_back(std::move(value));
      return {&top.value->back(), top.pointer + "/" + std::to_string(top.value->size() - 1)};
    }
    Json& slot = (*top.value)[key_];
    slot = std::move(value);
    return {&slot, top.pointer + "/" + escapeToken(key_)};
  }
  bool put(Json value) {
    store(std::move(value));
    return true;
  }
  bool open(Json container) {
    // Only the top container ever grows, so pointers to the open ones stay valid.
    stack_.push_back(store(std::move(container)));
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  Json root_;
  std::vector<Level> stack_;
  std::string key_;
  std::optional<Failure> duplicate_;
  std::size_t syntax_position_ = 0;
  std::string syntax_message_;
};

// "LINE:COLUMN" (both from 1) of the character nlohmann read last before failing.
std::string lineColumn(std::string_view text, std::size_t chars_read) {
  const std::size_t index = std::min(chars_read == 0 ? 0 : chars_read - 1, text.size());
  std::size_t line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < index; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return std::to_string(line) + ":" + std::to_string(index - line_start + 1);
}

// nlohmann's message without its "[json.exception...] parse error at line L, column C: "
// prefix, since the caller prints its own position.
std::string syntaxDetail(const std::string& what) {
  const std::size_t column = what.find("column ");
  if (column != std::string::npos) {
    const std::size_t colon = what.find(": ", column);
    if (colon != std::string::npos) return what.substr(colon + 2);
  }
  const std::size_t bracket = what.find("] ");
  return bracket == std::string::npos ? what : what.substr(bracket + 2);
}

// A value of the document and its JSON pointer, with checked accessors.
class Node {
 public:
  Node(const Json& value, std::string pointer) : value_(&value), pointer_(std::move(pointer)) {}

  const Json& json() const { return *value_; }
  const std::string& pointer() const { return pointer_; }

  [[noreturn]] void fail(std::string problem) const { throw Failure{pointer_, std::move(problem)}; }
  [[noreturn]] void failType(std::string_view expected) const {
    fail("expected " + std::string(expected) + ", got " + describe());
  }

  /// An object whose keys are all in `allowed`.
  void requireObject(std::initializer_list<std::string_view> allowed) const {
    if (!value_->is_object()) failType("an object");
    for (const auto& [name, value] : value_->items()) {
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        child(name).fail("unknown key (allowed: " + joined(allowed) + ")");
      }
    }
  }
  std::optional<Node> find(std::string_view name) const {
    const auto it = value_->find(name);
    if (it == value_->end()) return std::nullopt;
    return child(name);
  }
  Node get(std::string_view name) const {
    std::optional<Node> node = find(name);
    if (!node) fail("missing key " + inQuotes(name));
    return *node;
  }
  /// The elements of an array.
  std::vector<Node> elements() const {
    if (!value_->is_array()) failType("an array");
    std::vector<Node> out;
    out.reserve(value_->size());
    for (std::size_t i = 0; i < value_->size(); ++i) {
      out.emplace_back((*value_)[i], pointer_ + "/" + std::to_string(i));
    }
    return out;
  }
  /// The one key of `choices` that this object has (it must have exactly one).
  std::string_view oneOf(std::initializer_list<std::string_view> choices) const {
    std::optional<std::string_view> found;
    for (std::string_view c : choices) {
      if (!value_->contains(c)) continue;
      if (found)
        fail("has both " + inQuotes(*found) + " and " + inQuotes(c) + "; give one of " +
             joined(choices));
      found = c;
    }
    if (!found) fail("needs one of " + joined(choices));
    return *found;
  }

  double number() const {
    if (!value_->is_number()) failType("a number");
    const double v = value_->get<double>();
    if (!std::isfinite(v)) fail("not a finite number");
    return v;
  }
  double numberAtLeast(double min_value) const {
    const double v = number();
    if (v < min_value) fail("must be >= " + shortNumber(min_value));
    return v;
  }
  double numberAbove(double min_value) const {
    const double v = number();
    if (!(v > min_value)) fail("must be > " + shortNumber(min_value));
    return v;
  }
  double numberIn(double min_value, double max_value) const {
    const double v = number();
    if (v < min_value || v > max_value) {
      fail("must be in [" + shortNumber(min_value) + ", " + shortNumber(max_value) + "]");
    }
    return v;
  }
  std::uint64_t unsignedInteger() const {
    if (value_->is_number_unsigned()) return value_->get<std::uint64_t>();
    if (value_->is_number_integer()) fail("must be >= 0");
    failType("a non-negative integer");
  }
  int intAtLeast(int min_value) const {
    if (!value_->is_number_integer()) failType("an integer");
    if (value_->is_number_unsigned()) {
      const auto v = value_->get<std::uint64_t>();
      if (v > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) fail("too large");
      if (static_cast<std::int64_t>(v) < min_value) fail("must be >= " + std::to_string(min_value));
      return static_cast<int>(v);
    }
    const auto v = value_->get<std::int64_t>();
    if (v < min_value) fail("must be >= " + std::to_string(min_value));
    if (v > std::numeric_limits<int>::max()) fail("too large");
    return static_cast<int>(v);
  }
  int intIn(int min_value, int max_value) const {
    const int v = intAtLeast(min_value);
    if (v > max_value)
      fail("must be in [" + std::to_string(min_value) + ", " + std::to_string(max_value) + "]");
    return v;
  }
  bool boolean() const {
    if (!value_->is_boolean()) failType("true or false");
    return value_->get<bool>();
  }
  std::string string() const {
    if (!value_->is_string()) failType("a string");
    return value_->get<std::string>();
  }
  std::string nonEmptyString() const {
    std::string s = string();
    if (s.empty()) fail("must not be empty");
    return s;
  }
  Vec3 vec3() const {
    if (!value_->is_array() || value_->size() != 3) failType("an array of 3 numbers");
    const std::vector<Node> e = elements();
    return {e[0].number(), e[1].number(), e[2].number()};
  }

 private:
  Node child(std::string_view name) const {
    return Node(value_->at(std::string(name)), pointer_ + "/" + escapeToken(name));
  }
  std::string describe() const {
    if (value_->is_array() && value_->size() == 0) return "an empty array";
    if (value_->is_string()) return "string " + value_->dump();
    if (value_->is_number() || value_->is_boolean() || value_->is_null()) return value_->dump();
    return std::string(value_->is_object() ? "an object" : "an array");
  }
  static std::string shortNumber(double v) { return Json(v).dump(); }

  const Json* value_;
  std::string pointer_;
};

double optionalNumber(const Node& parent, std::string_view name, double fallback) {
  std::optional<Node> n = parent.find(name);
  return n ? n->number() : fallback;
}
Vec3 optionalVec3(const Node& parent, std::string_view name, Vec3 fallback) {
  std::optional<Node> n = parent.find(name);
  return n ? n->vec3() : fallback;
}
bool optionalBool(const Node& parent, std::string_view name, bool fallback) {
  std::optional<Node> n = parent.find(name);
  return n ? n->boolean() : fallback;
}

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
  if (std::optional<Node> tags = node.find("tags")) {
    if (!tags->json().is_object()) tags->failType("an object of tag name -> value in [0, 1]");
    for (const auto& [name, value] : tags->json().items()) {
      const Node tag = *tags->find(name);
      if (name.empty()) tag.fail("tag names must not be empty");
      object.tags.emplace_back(name, tag.numberIn(0.0, 1.0));
    }
  }
  return object;
}

Target parseTarget(const Node& node) {
  node.requireObject({"object", "location", "local", "character", "part"});
  const std::string_view kind = node.oneOf({"object", "location", "local", "character"});
  const Node value = node.get(kind);
  const std::optional<Node> part = node.find("part");
  if (part && kind != "character") part->fail("a part is for character targets");
  if (kind == "character") {  // R26
    CharacterPart which = CharacterPart::kEyes;
    if (part) {
      const std::string name = part->string();
      if (name == "eyes") {
        which = CharacterPart::kEyes;
      } else if (name == "head") {
        which = CharacterPart::kHead;
      } else if (name == "body") {
        which = CharacterPart::kBody;
      } else {
        part->fail("expected \"eyes\", \"head\" or \"body\"");
      }
    }
    return Target::character(value.nonEmptyString(), which);
  }
  if (kind == "object") return Target::object(value.nonEmptyString());
  const Vec3 p = value.vec3();
  if (kind == "location") return Target::location(p);
  if (p == Vec3(0.0)) value.fail("a local target needs a non-zero direction");
  return Target::local(p);
}

Glance parseGlance(const Node& node) {
  const std::string s = node.string();
  if (s == "GLANCE") return Glance::kGlance;
  if (s == "GAZE") return Glance::kGaze;
  if (s == "DONT_CARE") return Glance::kDontCare;
  node.fail("expected \"GLANCE\", \"GAZE\" or \"DONT_CARE\"");
}

// Immediate and monitor requests share one set of keys (the request parameters of
// attention-model.md); interval_s and max_times are validated on both but only a monitor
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

// A known parameter name with a number; the range is setParameter's to check.
double parameterValue(const Node& node, const std::string& name) {
  if (findParameter(name) == nullptr) node.fail("unknown parameter");
  return node.number();
}

// A controller's override of a profile parameter, checked on its own against the defaults.
double parseOverride(const Node& node, const std::string& name) {
  const double value = parameterValue(node, name);
  Profile scratch;
  if (std::optional<std::string> error = setParameter(scratch, name, value)) node.fail(*error);
  return value;
}

std::vector<ControllerSpec> parseControllers(const Node& node) {
  const std::initializer_list<std::string_view> kKinds = {"interest", "moving", "path", "tag"};
  std::vector<ControllerSpec> out;
  for (const Node& entry : node.elements()) {
    if (!entry.json().is_object() || entry.json().size() != 1) {
      entry.failType("an object with one key (" + joined(kKinds) + ")");
    }
    entry.requireObject(kKinds);
    const std::string kind = entry.json().begin().key();
    ControllerSpec spec;
    spec.kind = *controllerKindNamed(kind);
    const Node body = entry.get(kind);
    if (!body.json().is_object()) body.failType("an object");
    for (const auto& [key, value] : body.json().items()) {
      const Node field = *body.find(key);
      if (key == "name" && spec.kind == ControllerKind::kTag) {
        spec.tag_name = field.nonEmptyString();
      } else {
        spec.overrides.emplace_back(key, parseOverride(field, key));
      }
    }
    if (spec.kind == ControllerKind::kTag && spec.tag_name.empty())
      body.fail("missing key \"name\"");
    for (const ControllerSpec& earlier : out) {
      if (earlier.name() == spec.name()) {
        entry.fail(spec.kind == ControllerKind::kTag
                       ? "duplicate tag controller " + inQuotes(spec.tag_name)
                       : "duplicate controller " + inQuotes(kind));
      }
    }
    out.push_back(std::move(spec));
  }
  return out;
}

Profile parseProfile(const Node& character) {
  std::string preset_name = "default";
  if (std::optional<Node> preset = character.find("preset")) {
    preset_name = preset->string();
    if (!presetProfile(preset_name)) {
      preset->fail("unknown preset " + inQuotes(preset_name) + " (known: " + joined(presetNames()) +
                   ")");
    }
  }
  Profile profile = *presetProfile(preset_name);
  if (std::optional<Node> overrides = character.find("profile")) {
    if (!overrides->json().is_object()) overrides->failType("an object of parameter -> number");
    struct Pending {
      Node node;
      std::string name;
      double value;
    };
    std::vector<Pending> pending;
    for (const auto& [name, value] : overrides->json().items()) {
      const Node node = *overrides->find(name);
      pending.push_back({node, name, parameterValue(node, name)});
    }
    // setParameter refuses a value that breaks a relation with the current profile (e.g.
    // random_pitch_max_deg below the preset's minimum), so one key may only fit after
    // another: apply in passes until all fit, and report the first one that never does.
    while (!pending.empty()) {
      std::vector<Pending> refused;
      std::optional<std::pair<Node, std::string>> first_error;
      for (Pending& p : pending) {
        if (std::optional<std::string> error = setParameter(profile, p.name, p.value)) {
          if (!first_error) first_error.emplace(p.node, *error);
          refused.push_back(std::move(p));
        }
      }
      if (refused.size() == pending.size()) first_error->first.fail(first_error->second);
      pending = std::move(refused);
    }
  }
  if (std::optional<std::string> error = validateProfile(profile)) character.fail(*error);
  return profile;
}

CharacterDef parseCharacter(const Node& node, const std::set<std::string>& object_ids) {
  node.requireObject({"id", "preset", "profile", "position", "heading_deg", "velocity",
                      "eye_height_m", "ipd_m", "aware_of", "controllers"});
  CharacterDef def;
  def.id = node.get("id").nonEmptyString();
  def.profile = parseProfile(node);
  def.body.position_m = node.get("position").vec3();
  def.body.heading_deg = optionalNumber(node, "heading_deg", 0.0);
  def.body.velocity_m_s = optionalVec3(node, "velocity", Vec3(0.0));
  if (std::optional<Node> eye = node.find("eye_height_m"))
    def.body.eye_height_m = eye->numberAbove(0.0);
  if (std::optional<Node> ipd = node.find("ipd_m")) def.body.ipd_m = ipd->numberIn(0.0, kMaxIpdM);
  if (std::optional<Node> aware = node.find("aware_of")) {
    for (const Node& id_node : aware->elements()) {
      std::string id = id_node.nonEmptyString();
      if (object_ids.count(id) == 0) id_node.fail("unknown object " + inQuotes(id));
      if (std::find(def.aware_of.begin(), def.aware_of.end(), id) != def.aware_of.end()) {
        id_node.fail("object " + inQuotes(id) + " listed twice");
      }
      def.aware_of.push_back(std::move(id));
    }
  }
  if (std::optional<Node> controllers = node.find("controllers")) {
    def.controllers = parseControllers(*controllers);
  }
  return def;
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

ScriptStep parseStep(const Node& node, std::size_t index, const std::set<std::string>& characters) {
  const std::initializer_list<std::string_view> kActions = {
      "immediate",     "monitor",  "purge",          "set_object",
      "remove_object", "set_body", "set_controllers"};
  node.requireObject({"at_s", "character", "immediate", "monitor", "purge", "set_object",
                      "remove_object", "set_body", "set_controllers"});
  ScriptStep step;
  step.file_index = index;
  step.at_s = node.get("at_s").numberAtLeast(0.0);
  const std::string_view action = node.oneOf(kActions);
  const Node body = node.get(action);
  const bool needs_character = action == "immediate" || action == "monitor" || action == "purge";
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
  } else {
    body.requireObject({"character", "controllers"});
    step.command = cmd::SetControllers{knownCharacter(body.get("character"), characters),
                                       parseControllers(body.get("controllers"))};
  }
  return step;
}

Scene parseRoot(const Node& root) {
  root.requireObject({"seed", "tick_hz", "duration_s", "objects", "characters", "script"});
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
  StrictDomBuilder builder;
  if (!Json::sax_parse(json_text.begin(), json_text.end(), &builder)) {
    if (const std::optional<Failure>& dup = builder.duplicate()) {
      return source + ": " + dup->pointer + ": " + dup->problem;
    }
    return source + ":" + lineColumn(json_text, builder.syntaxPosition()) +
           ": invalid JSON: " + syntaxDetail(builder.syntaxMessage());
  }
  try {
    Scene scene = parseRoot(Node(builder.root(), ""));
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
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    out.push_back({scene.source + ": /objects/" + std::to_string(i),
                   cmd::Snapshot::upserting(scene.objects[i])});
  }
  for (std::size_t i = 0; i < scene.characters.size(); ++i) {
    out.push_back({scene.source + ": /characters/" + std::to_string(i),
                   cmd::AddCharacter{scene.characters[i], {}}});
  }
  return out;
}

}  // namespace gazecast
