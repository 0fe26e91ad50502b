// The scene parser, part three: a scene's characters (R17 Peripheral controllers, R27 tags,
// R30 Target-dependent looks, R32 Personality traits) and the tags objects share with them.

#include "scene_json.hpp"
#include "scene_parts.hpp"

#include "gazecast/enum_names.hpp"
#include "gazecast/profile.hpp"

#include <algorithm>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace gazecast {
namespace {

using namespace scene_json;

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

// R32: {"curiosity": 0.8, ...}, each trait in [0, 1].
Traits parseTraits(const Node& node) {
  node.requireObject({"curiosity", "shyness", "alertness", "sociability"});
  Traits traits;
  const auto read = [&](std::string_view name, std::optional<double>& out) {
    if (std::optional<Node> n = node.find(name)) out = n->numberIn(0.0, 1.0);
  };
  read("curiosity", traits.curiosity);
  read("shyness", traits.shyness);
  read("alertness", traits.alertness);
  read("sociability", traits.sociability);
  return traits;
}

// R30: [{"match": {"tag": "x" | "character": true | "id": "bob"}, "p_glance": p,
// "length_scale": k}, ...].
std::vector<LookRule> parseLookRules(const Node& node) {
  std::vector<LookRule> rules;
  const std::vector<Node> elements = node.elements();
  if (elements.size() > kMaxLookRules)
    node.fail("at most " + std::to_string(kMaxLookRules) + " rules");
  for (const Node& element : elements) {
    element.requireObject({"match", "p_glance", "length_scale"});
    LookRule rule;
    const Node match = element.get("match");
    match.requireObject({"tag", "character", "id"});
    const std::string_view kind = match.oneOf({"tag", "character", "id"});
    if (kind == "character") {
      rule.match = LookRule::Match::kCharacter;
      if (!match.get("character").boolean()) match.get("character").fail("must be true");
    } else {
      rule.match = kind == "tag" ? LookRule::Match::kTag : LookRule::Match::kId;
      rule.name = match.get(kind).nonEmptyString();
    }
    if (std::optional<Node> p = element.find("p_glance")) rule.p_glance = p->numberIn(0.0, 1.0);
    if (std::optional<Node> k = element.find("length_scale"))
      rule.length_scale = k->numberIn(kMinLengthScale, kMaxLengthScale);
    if (auto error = checkLookRules({rule})) element.fail(error->substr(error->find(": ") + 2));
    rules.push_back(std::move(rule));
  }
  return rules;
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
    // R32: traits first, so that a parameter given beside them wins.
    if (std::optional<Node> traits = overrides->find("traits")) {
      ProfileChange change;
      change.traits = parseTraits(*traits);
      if (std::optional<std::string> error = applyProfileChange(profile, change))
        traits->fail(*error);
    }
    std::vector<Pending> pending;
    for (const auto& [name, value] : overrides->json().items()) {
      if (name == "traits" || name == "look_rules") continue;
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
    if (std::optional<Node> rules = overrides->find("look_rules")) {
      profile.look_rules = parseLookRules(*rules);  // R30
    }
  }
  if (std::optional<std::string> error = validateProfile(profile)) character.fail(*error);
  return profile;
}

}  // namespace

namespace scene_parts {

using namespace scene_json;

// An object's or a character's (R27) "tags": name -> value in [0, 1].
std::vector<std::pair<std::string, double>> parseTags(const Node& node) {
  std::vector<std::pair<std::string, double>> list;
  std::optional<Node> tags = node.find("tags");
  if (!tags) return list;
  if (!tags->json().is_object()) tags->failType("an object of tag name -> value in [0, 1]");
  for (const auto& [name, value] : tags->json().items()) {
    const Node tag = *tags->find(name);
    if (name.empty()) tag.fail("tag names must not be empty");
    list.emplace_back(name, tag.numberIn(0.0, 1.0));
  }
  return list;
}

std::vector<ControllerSpec> parseControllers(const Node& node) {
  const std::initializer_list<std::string_view> kKinds = {"interest", "moving", "path", "tag",
                                                          "react"};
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
      const bool react = spec.kind == ControllerKind::kReact;
      if (key == "name" && spec.kind == ControllerKind::kTag) {
        spec.tag_name = field.nonEmptyString();
      } else if (react && key == "tag") {  // R34: {"tag", "action", "within_m"}
        spec.tag_name = field.nonEmptyString();
      } else if (react && key == "action") {
        spec.action = field.nonEmptyString();
      } else if (react && key == "within_m") {
        spec.within_m = field.numberAbove(0.0);
        if (spec.within_m > kMaxReactDistanceM) field.fail("must be at most 1000");
      } else {
        spec.overrides.emplace_back(key, parseOverride(field, key));
      }
    }
    if (spec.kind == ControllerKind::kTag && spec.tag_name.empty())
      body.fail("missing key \"name\"");
    if (spec.kind == ControllerKind::kReact && spec.tag_name.empty())
      body.fail("missing key \"tag\"");
    if (spec.kind == ControllerKind::kReact && spec.action.empty())
      body.fail("missing key \"action\"");
    for (const ControllerSpec& earlier : out) {
      if (earlier.name() == spec.name()) {
        entry.fail(spec.kind == ControllerKind::kTag || spec.kind == ControllerKind::kReact
                       ? "duplicate " + kind + " controller " + inQuotes(spec.tag_name)
                       : "duplicate controller " + inQuotes(kind));
      }
    }
    out.push_back(std::move(spec));
  }
  return out;
}

CharacterDef parseCharacter(const Node& node, const std::set<std::string>& object_ids) {
  node.requireObject({"id", "preset", "profile", "position", "heading_deg", "velocity",
                      "eye_height_m", "ipd_m", "aware_of", "controllers", "interest", "tags",
                      "tracking"});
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
  if (std::optional<Node> interest = node.find("interest"))
    def.interest = interest->numberIn(0.0, 1.0);
  def.tags = parseTags(node);
  if (std::optional<Node> tracking = node.find("tracking")) {  // R36 Tracked characters
    tracking->requireObject({"head", "eyes", "eye_privacy"});
    def.tracking.head = optionalBool(*tracking, "head", false);
    def.tracking.eyes = optionalBool(*tracking, "eyes", false);
    if (def.tracking.eyes && !def.tracking.head)
      tracking->get("eyes").fail("needs \"head\": true (eyes are read in the tracked head)");
    if (std::optional<Node> privacy = tracking->find("eye_privacy")) {
      const std::string name = privacy->string();
      const auto value = enumNamed<EyePrivacy>(name);
      if (!value) privacy->fail("must be \"FILTERED\" or \"RAW\"");
      def.tracking.eye_privacy = *value;
    }
  }
  return def;
}

}  // namespace scene_parts
}  // namespace gazecast
