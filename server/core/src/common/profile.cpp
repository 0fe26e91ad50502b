#include "gazecast/profile.hpp"

#include "gazecast/types.hpp"

#include <array>
#include <cmath>
#include <sstream>
#include <utility>

namespace gazecast {
namespace {

// The design table of docs/model.md, with the valid range of each parameter.
constexpr std::array kParameters = {
    ParameterInfo{"glance_mean_s", &Profile::glance_mean_s, 0.01, 60, false,
                  "glance length mean (R10)"},
    ParameterInfo{"glance_sd_s", &Profile::glance_sd_s, 0, 60, false,
                  "glance length standard deviation (R10)"},
    ParameterInfo{"gaze_mean_s", &Profile::gaze_mean_s, 0.01, 600, false, "gaze length mean (R10)"},
    ParameterInfo{"gaze_sd_s", &Profile::gaze_sd_s, 0, 600, false,
                  "gaze length standard deviation (R10)"},
    ParameterInfo{"p_look_around", &Profile::p_look_around, 0, 1, false,
                  "undirected: look around rather than ahead (R6)"},
    ParameterInfo{"p_random_location", &Profile::p_random_location, 0, 1, false,
                  "looking around: a random direction rather than an object (R7)"},
    ParameterInfo{"max_object_tries", &Profile::max_object_tries, 1, 1000, true,
                  "object picks before a random direction (R7)"},
    ParameterInfo{"preferred_pitch_deg", &Profile::preferred_pitch_deg, -60, 60, false,
                  "preferred vertical gaze angle (R8, R11)"},
    ParameterInfo{"p_keep_preferred_pitch", &Profile::p_keep_preferred_pitch, 0, 1, false,
                  "probability of keeping the preferred pitch (R8, R11)"},
    ParameterInfo{"random_pitch_min_deg", &Profile::random_pitch_min_deg, -60, 60, false,
                  "random direction pitch, lowest (R8)"},
    ParameterInfo{"random_pitch_max_deg", &Profile::random_pitch_max_deg, -60, 60, false,
                  "random direction pitch, highest (R8)"},
    ParameterInfo{"near_preferred_deg", &Profile::near_preferred_deg, 0, 180, false,
                  "near the preferred direction (R10)"},
    ParameterInfo{"p_glance_near", &Profile::p_glance_near, 0, 1, false,
                  "glance probability near the preferred direction (R10)"},
    ParameterInfo{"p_glance_far", &Profile::p_glance_far, 0, 1, false,
                  "glance probability away from it (R10)"},
    ParameterInfo{"eye_only_range_deg", &Profile::eye_only_range_deg, 0, 90, false,
                  "keep-head-still limit (R9)"},
    ParameterInfo{"head_window_yaw_deg", &Profile::head_window_yaw_deg, 0, 90, false,
                  "head window, yaw (R12)"},
    ParameterInfo{"head_window_pitch_deg", &Profile::head_window_pitch_deg, 0, 90, false,
                  "head window, pitch (R12)"},
    ParameterInfo{"shoulder_threshold_yaw_deg", &Profile::shoulder_threshold_yaw_deg, 0, 180, false,
                  "shoulder turn threshold (R12)"},
    ParameterInfo{"eye_range_yaw_deg", &Profile::eye_range_yaw_deg, 1, 60, false,
                  "ocular motor range, yaw (R12)"},
    ParameterInfo{"eye_range_pitch_deg", &Profile::eye_range_pitch_deg, 1, 60, false,
                  "ocular motor range, pitch (R12)"},
    ParameterInfo{"max_vergence_deg", &Profile::max_vergence_deg, 0, 60, false,
                  "convergence limit (R12)"},
    ParameterInfo{"head_range_yaw_deg", &Profile::head_range_yaw_deg, 0, 120, false,
                  "neck limit, yaw (R12)"},
    ParameterInfo{"head_range_pitch_deg", &Profile::head_range_pitch_deg, 0, 90, false,
                  "neck limit, pitch (R12)"},
    ParameterInfo{"head_speed_deg_s", &Profile::head_speed_deg_s, 1, 1000, false,
                  "head rotation speed (R13)"},
    ParameterInfo{"shoulder_speed_deg_s", &Profile::shoulder_speed_deg_s, 1, 1000, false,
                  "shoulder rotation speed (R13)"},
    ParameterInfo{"peripheral_half_angle_deg", &Profile::peripheral_half_angle_deg, 0, 180, false,
                  "periphery half angle (R16)"},
    ParameterInfo{"perception_range_m", &Profile::perception_range_m, 0, 10000, false,
                  "perception range (R16)"},
    ParameterInfo{"imminent_ttc_s", &Profile::imminent_ttc_s, 0, 60, false,
                  "time to contact that makes a capture immediate (R18)"},
    ParameterInfo{"p_monitor_peripheral", &Profile::p_monitor_peripheral, 0, 1, false,
                  "probability a capture becomes a monitor (R18)"},
    ParameterInfo{"peripheral_monitor_interval_s", &Profile::peripheral_monitor_interval_s, 0, 3600,
                  false, "interval of peripheral monitors (R18)"},
    ParameterInfo{"moving_speed_threshold_m_s", &Profile::moving_speed_threshold_m_s, 0, 1000,
                  false, "speed above which an object is moving (R17)"},
    ParameterInfo{"path_half_width_m", &Profile::path_half_width_m, 0, 100, false,
                  "half width of the path corridor (R17)"},
    ParameterInfo{"path_length_m", &Profile::path_length_m, 0, 1000, false,
                  "length of the path corridor (R17)"},
    ParameterInfo{"collision_horizon_s", &Profile::collision_horizon_s, 0, 60, false,
                  "look-ahead of the collision-course test"},
    ParameterInfo{"body_radius_m", &Profile::body_radius_m, 0, 5, false,
                  "radius of the body for the collision-course test"},
    ParameterInfo{"blink_rate_per_min", &Profile::blink_rate_per_min, 0, 120, false,
                  "spontaneous blinks a minute (R20)"},
    ParameterInfo{"blink_duration_s", &Profile::blink_duration_s, 0.05, 2, false,
                  "length of one blink (R20)"},
    ParameterInfo{"gaze_evoked_blink_deg", &Profile::gaze_evoked_blink_deg, 0, 360, false,
                  "gaze shifts larger than this may bring a blink (R20)"},
    ParameterInfo{"p_gaze_evoked_blink", &Profile::p_gaze_evoked_blink, 0, 1, false,
                  "probability of a blink with a large gaze shift (R20)"},
    ParameterInfo{"lid_pitch_follow", &Profile::lid_pitch_follow, 0, 0.05, false,
                  "lid closure per degree the eyes look down (R20)"},
    ParameterInfo{"blinks_occlude", &Profile::blinks_occlude, 0, 1, true,
                  "1: the character perceives nothing while its lids are shut (R20)"},
    ParameterInfo{"microsaccade_rate_hz", &Profile::microsaccade_rate_hz, 0, 10, false,
                  "microsaccades a second while fixating (R21)"},
    ParameterInfo{"refixation_range_deg", &Profile::refixation_range_deg, 0, 30, false,
                  "refixations within this of the target (R21)"},
    ParameterInfo{"head_alignment", &Profile::head_alignment, 0, 1, false,
                  "the head's share of a gaze shift; 1 points the head (R22)"},
    ParameterInfo{"eye_margin_deg", &Profile::eye_margin_deg, 0, 30, false,
                  "eyes kept this far inside their range (R22)"},
    ParameterInfo{"pursuit_max_deg_s", &Profile::pursuit_max_deg_s, 1, 1000, false,
                  "smooth pursuit speed, beyond it catch-up saccades (R25)"},
    ParameterInfo{"drop_passed_objects", &Profile::drop_passed_objects, 0, 1, true,
                  "1: an undirected look at an object ends when it falls behind (R24)"},
    ParameterInfo{"eye_contact_tolerance_m", &Profile::eye_contact_tolerance_m, 0, 2, false,
                  "eye contact: fixation within this of the other's eyes (R28)"},
    ParameterInfo{"coordinated_shifts", &Profile::coordinated_shifts, 0, 1, true,
                  "1: eyes, head and shoulders shift as one movement, pursuit capped (R23, R25)"},
    ParameterInfo{"perceive_characters", &Profile::perceive_characters, 0, 1, true,
                  "1: other characters are perceived like objects (R27)"},
    ParameterInfo{"perception_hz", &Profile::perception_hz, 0, 1000, false,
                  "peripheral perception a second, staggered; 0: every tick (R41)"},
    ParameterInfo{"tracking_timeout_s", &Profile::tracking_timeout_s, 0.01, 10, false,
                  "tracked eyes without a sample this long are the model's (R38)"},
    ParameterInfo{"handover_s", &Profile::handover_s, 0, 2, false,
                  "returning eye samples take the eyes back over this (R38)"},
};

// A preset: the default profile with a few parameters changed.
struct Preset {
  std::string_view name;
  std::array<std::pair<double Profile::*, double>, 11> changes;
  std::size_t count;
};

// What the `paper` preset changes: the values that switch R20-R25 and R27 off, and R41's
// perception every tick.
constexpr std::array<std::pair<double Profile::*, double>, 11> kPaperChanges = {{
    {&Profile::blink_rate_per_min, 0},
    {&Profile::p_gaze_evoked_blink, 0},
    {&Profile::lid_pitch_follow, 0},
    {&Profile::microsaccade_rate_hz, 0},
    {&Profile::refixation_range_deg, 0},
    {&Profile::head_alignment, 1},
    {&Profile::drop_passed_objects, 0},
    {&Profile::blinks_occlude, 0},
    {&Profile::coordinated_shifts, 0},
    {&Profile::perceive_characters, 0},
    {&Profile::perception_hz, 0},
}};

constexpr std::array kPresets = {
    Preset{"default", {}, 0},
    // Figures 5-6: looks about, level.
    Preset{"looks-around",
           {{{&Profile::p_look_around, 0.8},
             {&Profile::preferred_pitch_deg, -3},
             {&Profile::p_keep_preferred_pitch, 0.5},
             {&Profile::p_glance_far, 0.5}}},
           4},
    // Figure 7: gazes at the ground ahead, only glances aside.
    Preset{"looks-ahead",
           {{{&Profile::p_look_around, 0.15},
             {&Profile::preferred_pitch_deg, -20},
             {&Profile::p_keep_preferred_pitch, 0.9},
             {&Profile::p_glance_far, 0.9}}},
           4},
    // The paper's eyes (R1-R19 only): every rule R20-R25 and R27 switched off.
    Preset{"paper", kPaperChanges, kPaperChanges.size()},
};

constexpr std::array<std::string_view, kPresets.size()> kPresetNames = {
    kPresets[0].name, kPresets[1].name, kPresets[2].name, kPresets[3].name};

// R32 Personality traits: what each trait stands for, a parameter going linearly from `at_0` (trait
// 0) to `at_1` (trait 1); integers are rounded. README.md, "Traits", has this table.
struct TraitMapping {
  std::optional<double> Traits::*trait;
  std::string_view parameter;
  double at_0, at_1;
};
constexpr std::array kTraitMappings = {
    TraitMapping{&Traits::curiosity, "p_look_around", 0.2, 0.8},
    TraitMapping{&Traits::curiosity, "p_random_location", 0.4, 0.05},
    TraitMapping{&Traits::curiosity, "max_object_tries", 5, 25},
    TraitMapping{&Traits::alertness, "peripheral_half_angle_deg", 60, 100},
    TraitMapping{&Traits::alertness, "perception_range_m", 15, 45},
    TraitMapping{&Traits::alertness, "imminent_ttc_s", 1.0, 2.5},
    TraitMapping{&Traits::alertness, "p_monitor_peripheral", 0.2, 0.9},
};
// The people rule: shyness makes glances likelier and looks shorter, sociability looks
// longer (and, without shyness, gazes likelier).
constexpr double kShyPGlanceAt0 = 0.3, kShyPGlanceAt1 = 1.0;
constexpr double kShyLengthAt0 = 1.3, kShyLengthAt1 = 0.5;
constexpr double kSociablePGlanceAt0 = 0.6, kSociablePGlanceAt1 = 0.1;
constexpr double kSociableLengthAt0 = 0.6, kSociableLengthAt1 = 1.6;

double lerp(double at_0, double at_1, double t) { return at_0 + (at_1 - at_0) * t; }

}  // namespace

std::optional<std::string> checkLookRules(const std::vector<LookRule>& rules) {
  if (rules.size() > kMaxLookRules) {
    return "look_rules: at most " + std::to_string(kMaxLookRules) + " rules";
  }
  for (std::size_t i = 0; i < rules.size(); ++i) {
    const LookRule& r = rules[i];
    const std::string where = "look_rules[" + std::to_string(i) + "]: ";
    if (r.match == LookRule::Match::kCharacter) {
      if (!r.name.empty()) return where + "a character match names nothing";
    } else if (!isId(r.name)) {
      return where + (r.match == LookRule::Match::kTag ? "tag" : "id") +
             " must be 1 to 128 letters, digits or . _ - :";
    }
    if (r.p_glance && !(*r.p_glance >= 0.0 && *r.p_glance <= 1.0))
      return where + "p_glance must be in [0, 1]";
    if (!(r.length_scale >= kMinLengthScale && r.length_scale <= kMaxLengthScale))
      return where + "length_scale must be in [0.01, 100]";
  }
  return std::nullopt;
}

std::optional<std::string> checkTraits(const Traits& traits) {
  const std::pair<std::string_view, const std::optional<double>*> all[] = {
      {"curiosity", &traits.curiosity},
      {"shyness", &traits.shyness},
      {"alertness", &traits.alertness},
      {"sociability", &traits.sociability}};
  for (const auto& [name, value] : all) {
    if (*value && !(**value >= 0.0 && **value <= 1.0))
      return "trait '" + std::string(name) + "' must be in [0, 1]";
  }
  return std::nullopt;
}

std::vector<std::pair<std::string, double>> traitParameters(const Traits& traits) {
  std::vector<std::pair<std::string, double>> list;
  for (const auto& m : kTraitMappings) {
    const std::optional<double>& t = traits.*(m.trait);
    if (!t) continue;
    double value = lerp(m.at_0, m.at_1, *t);
    if (findParameter(m.parameter)->integer) value = std::round(value);
    list.emplace_back(std::string(m.parameter), value);
  }
  return list;
}

std::optional<LookRule> traitLookRule(const Traits& traits) {
  if (!traits.shyness && !traits.sociability) return std::nullopt;
  LookRule rule;
  rule.match = LookRule::Match::kCharacter;
  if (traits.shyness) {
    rule.p_glance = lerp(kShyPGlanceAt0, kShyPGlanceAt1, *traits.shyness);
    rule.length_scale *= lerp(kShyLengthAt0, kShyLengthAt1, *traits.shyness);
  } else {
    rule.p_glance = lerp(kSociablePGlanceAt0, kSociablePGlanceAt1, *traits.sociability);
  }
  if (traits.sociability) {
    rule.length_scale *= lerp(kSociableLengthAt0, kSociableLengthAt1, *traits.sociability);
  }
  return rule;
}

std::vector<LookRule> effectiveLookRules(const Profile& profile) {
  std::vector<LookRule> rules = profile.look_rules;
  if (auto rule = traitLookRule(profile.traits)) rules.push_back(*rule);
  return rules;
}

std::optional<std::string> applyProfileChange(Profile& profile, const ProfileChange& change) {
  Profile candidate = profile;
  if (change.traits) {
    if (auto e = checkTraits(*change.traits)) return e;
    // The traits given replace those of the profile; the others stay.
    const Traits& given = *change.traits;
    for (auto field :
         {&Traits::curiosity, &Traits::shyness, &Traits::alertness, &Traits::sociability}) {
      if (given.*field) candidate.traits.*field = given.*field;
    }
    for (const auto& [name, value] : traitParameters(given))
      candidate.*(findParameter(name)->field) = value;
  }
  if (change.look_rules) {
    if (auto e = checkLookRules(*change.look_rules)) return e;
    candidate.look_rules = *change.look_rules;
  }
  if (auto e = applyParameters(candidate, change.parameters)) return e;
  profile = std::move(candidate);
  return std::nullopt;
}

std::span<const ParameterInfo> profileParameters() { return kParameters; }

const ParameterInfo* findParameter(std::string_view name) {
  for (const auto& p : kParameters) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::optional<std::string> setParameter(Profile& profile, std::string_view name, double value) {
  const ParameterInfo* info = findParameter(name);
  if (info == nullptr) return "unknown parameter '" + std::string(name) + "'";
  std::ostringstream problem;
  if (!std::isfinite(value)) {
    problem << "parameter '" << name << "' must be a finite number";
  } else if (value < info->min_value || value > info->max_value) {
    problem << "parameter '" << name << "' = " << value << " is out of range [" << info->min_value
            << ", " << info->max_value << "]";
  } else if (info->integer && value != std::floor(value)) {
    problem << "parameter '" << name << "' = " << value << " must be a whole number";
  } else {
    Profile candidate = profile;
    candidate.*(info->field) = value;
    if (auto relation = validateProfile(candidate)) return relation;
    profile = candidate;
    return std::nullopt;
  }
  return problem.str();
}

std::optional<std::string> validateProfile(const Profile& profile) {
  for (const auto& p : kParameters) {
    const double v = profile.*(p.field);
    if (!std::isfinite(v) || v < p.min_value || v > p.max_value ||
        (p.integer && v != std::floor(v))) {
      std::ostringstream problem;
      problem << "parameter '" << p.name << "' = " << v << " is out of range [" << p.min_value
              << ", " << p.max_value << "]" << (p.integer ? " or not a whole number" : "");
      return problem.str();
    }
  }
  if (profile.random_pitch_min_deg > profile.random_pitch_max_deg) {
    return "parameter 'random_pitch_min_deg' must not exceed 'random_pitch_max_deg'";
  }
  if (auto e = checkLookRules(profile.look_rules)) return e;
  return checkTraits(profile.traits);
}

std::optional<std::string> applyParameters(
    Profile& profile, const std::vector<std::pair<std::string, double>>& parameters) {
  Profile candidate = profile;
  for (const auto& [name, value] : parameters) {
    const ParameterInfo* info = findParameter(name);
    if (info == nullptr) return "unknown parameter '" + name + "'";
    candidate.*(info->field) = value;
  }
  if (auto error = validateProfile(candidate)) return error;
  profile = candidate;
  return std::nullopt;
}

bool overlayPreset(Profile& profile, std::string_view name) {
  for (const auto& preset : kPresets) {
    if (preset.name != name) continue;
    for (std::size_t i = 0; i < preset.count; ++i)
      profile.*(preset.changes[i].first) = preset.changes[i].second;
    return true;
  }
  return false;
}

std::optional<Profile> presetProfile(std::string_view name) {
  Profile p;
  if (!overlayPreset(p, name)) return std::nullopt;
  return p;
}

std::span<const std::string_view> presetNames() { return kPresetNames; }

}  // namespace gazecast
