#pragma once
/// A character's designer parameters (docs/model.md, "Designer parameters"). The field
/// names are the canonical parameter names: scene files, profile JSON and the proto use them.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gazecast {

/// R30 Target-dependent looks: a target-dependent look. The first rule of a profile that matches a
/// look's target overrides R10's glance probability and scales the look's length.
struct LookRule {
  enum class Match : std::uint8_t {
    kTag,        ///< objects and characters carrying the tag `name`
    kCharacter,  ///< every character
    kId,         ///< the object or character `name`
  };
  Match match = Match::kCharacter;
  std::string name;                ///< the tag or the id, for kTag and kId
  std::optional<double> p_glance;  ///< [Limit: 0..1]; absent: R10's own probabilities
  double length_scale = 1.0;       ///< [Limit: kMinLengthScale..kMaxLengthScale]
  bool operator==(const LookRule&) const = default;
};
inline constexpr double kMinLengthScale = 0.01;
inline constexpr double kMaxLengthScale = 100.0;
inline constexpr std::size_t kMaxLookRules = 32;

/// R32 Personality traits: high-level traits, each in [0, 1] and optional; traitParameters() and
/// traitLookRule() give what each stands for (the table in README.md, "Traits").
struct Traits {
  std::optional<double> curiosity;    ///< looks around more, at objects rather than nowhere
  std::optional<double> shyness;      ///< only glances at people, and briefly
  std::optional<double> alertness;    ///< wider, further, quicker peripheral vision
  std::optional<double> sociability;  ///< looks longer at people
  bool any() const { return curiosity || shyness || alertness || sociability; }
  bool operator==(const Traits&) const = default;
};

struct Profile {
  double glance_mean_s = 0.35;               ///< glance length mean (log-normal, R10) [Limit: > 0]
  double glance_sd_s = 0.15;                 ///< glance length standard deviation [Limit: >= 0]
  double gaze_mean_s = 1.8;                  ///< gaze length mean (log-normal, R10) [Limit: > 0]
  double gaze_sd_s = 0.8;                    ///< gaze length standard deviation [Limit: >= 0]
  double p_look_around = 0.5;                ///< undirected: look around vs default direction (R6)
  double p_random_location = 0.2;            ///< looking around: random direction vs object (R7)
  double max_object_tries = 15;              ///< R7 [Limit: integer 1..1000]
  double preferred_pitch_deg = -10;          ///< preferred vertical gaze angle (R8, R11) [-60..60]
  double p_keep_preferred_pitch = 0.7;       ///< R8 Random direction, R11
  double random_pitch_min_deg = -30;         ///< R8 [-60..60]
  double random_pitch_max_deg = 20;          ///< R8 [-60..60], >= random_pitch_min_deg
  double near_preferred_deg = 20;            ///< R10 [0..180]
  double p_glance_near = 0.3;                ///< R10 Look length
  double p_glance_far = 0.7;                 ///< R10 Look length
  double eye_only_range_deg = 30;            ///< keep-head-still limit (R9) [0..90]
  double head_window_yaw_deg = 15;           ///< R12 [0..90]
  double head_window_pitch_deg = 10;         ///< R12 [0..90]
  double shoulder_threshold_yaw_deg = 60;    ///< R12 [0..180]
  double eye_range_yaw_deg = 40;             ///< ocular motor range, yaw [1..60]
  double eye_range_pitch_deg = 35;           ///< ocular motor range, pitch [1..60]
  double max_vergence_deg = 20;              ///< convergence limit [0..60]
  double head_range_yaw_deg = 80;            ///< neck limit, yaw [0..120]
  double head_range_pitch_deg = 50;          ///< neck limit, pitch [0..90]
  double head_speed_deg_s = 180;             ///< R13 [1..1000]
  double shoulder_speed_deg_s = 60;          ///< R13 [1..1000]
  double peripheral_half_angle_deg = 90;     ///< R16 [0..180]
  double perception_range_m = 30;            ///< R16 [0..10000]
  double imminent_ttc_s = 1.5;               ///< R18 [0..60]
  double p_monitor_peripheral = 0.5;         ///< R18 Time to contact
  double peripheral_monitor_interval_s = 3;  ///< R18 [0..3600]
  double moving_speed_threshold_m_s = 0.2;   ///< R17 [0..1000]
  double path_half_width_m = 0.6;            ///< R17 [0..100]
  double path_length_m = 8;                  ///< R17 [0..1000]
  // Extensions beyond the design table, for the collision-course output (R19 Awareness list).
  double collision_horizon_s = 3;  ///< look-ahead of the collision-course test [0..60]
  double body_radius_m = 0.3;      ///< the body as a vertical cylinder of this radius [0..5]
  // Lifelike eyes (docs/model.md R20-R25); the `paper` preset turns each off.
  double blink_rate_per_min = 17;     ///< R20 spontaneous blinks [0..120]
  double blink_duration_s = 0.2;      ///< R20 one blink, closing faster than opening [0.05..2]
  double gaze_evoked_blink_deg = 30;  ///< R20 shifts larger than this may bring a blink [0..360]
  double p_gaze_evoked_blink = 0.9;   ///< R20 Blinks and lids
  double lid_pitch_follow = 0.01;     ///< R20 closure per degree the eyes look down [0..0.05]
  double blinks_occlude = 0;          ///< R20 1: no perception while the lids are shut [0, 1]
  double microsaccade_rate_hz = 1.5;  ///< R21 [0..10]
  double refixation_range_deg = 4;    ///< R21 [0..30]
  double head_alignment = 0.4;        ///< R22 the head's share of a shift [0..1]; 1: R12
  double eye_margin_deg = 10;         ///< R22 eyes kept this far inside their range [0..30]
  double pursuit_max_deg_s = 100;     ///< R25 smooth pursuit speed [1..1000]
  double drop_passed_objects = 1;     ///< R24 1: an undirected look ends at what is passed [0, 1]
  double eye_contact_tolerance_m = 0.1;  ///< R28 fixation this near the other's eyes [0..2]
  double coordinated_shifts = 1;   ///< R23, R25 1: eyes, head, shoulders as one movement [0, 1]
  double perceive_characters = 1;  ///< R27 1: other characters are perceived like objects [0, 1]
  double perception_hz = 20;       ///< R41 peripheral perception a second; 0: every tick [0..1000]
  double tracking_timeout_s = 0.25;  ///< R38 the model takes tracked eyes after this [0.01..10]
  double handover_s = 0.15;          ///< R38 returning samples take the eyes back over this [0..2]
  /// R30 Target-dependent looks: the profile's own look rules, tried before the one its traits
  /// make.
  std::vector<LookRule> look_rules;
  /// R32 Personality traits: the traits the profile was made with (their parameters are already set
  /// above).
  Traits traits;
  bool operator==(const Profile&) const = default;
};

/// A change to a profile: traits first (each one given replaces the profile's and sets its
/// parameters; the others stay), then parameters by name (so an explicit value wins over its
/// trait, R32), then the look rules (replaced when given, R30).
struct ProfileChange {
  std::optional<Traits> traits;
  std::vector<std::pair<std::string, double>> parameters;
  std::optional<std::vector<LookRule>> look_rules;
};

/// Description of one parameter: its canonical name, valid range and where it lives.
struct ParameterInfo {
  std::string_view name;
  double Profile::*field;
  double min_value;
  double max_value;
  bool integer;
  std::string_view meaning;
};

/// Every parameter, in the order of the design table.
std::span<const ParameterInfo> profileParameters();

/// Looks a parameter up by canonical name; nullptr when there is none.
const ParameterInfo* findParameter(std::string_view name);

/// Sets one parameter by name. Returns an error message naming the parameter (unknown
/// name, non-finite, out of range, not an integer) and leaves the profile unchanged on error.
std::optional<std::string> setParameter(Profile& profile, std::string_view name, double value);

/// Checks the relations between parameters (e.g. random_pitch_min_deg <= max).
std::optional<std::string> validateProfile(const Profile& profile);

/// Sets every (name, value) pair, then checks the profile as a whole (so a related pair
/// such as random_pitch_min/max may move together). Returns an error naming the first
/// unknown or refused parameter and leaves the profile unchanged on error.
std::optional<std::string> applyParameters(
    Profile& profile, const std::vector<std::pair<std::string, double>>& parameters);

/// R30 Target-dependent looks: what is wrong with the rules (a bad name, a number out of range), or
/// nothing.
std::optional<std::string> checkLookRules(const std::vector<LookRule>& rules);
/// R32 Personality traits: a trait out of [0, 1], or nothing.
std::optional<std::string> checkTraits(const Traits& traits);
/// R32 Personality traits: the parameters the given traits stand for.
std::vector<std::pair<std::string, double>> traitParameters(const Traits& traits);
/// R32 Personality traits: the look rule for people that shyness and sociability make, when either
/// is given.
std::optional<LookRule> traitLookRule(const Traits& traits);
/// R30 Target-dependent looks, R32: the rules a character follows: its own, then its traits' rule.
std::vector<LookRule> effectiveLookRules(const Profile& profile);
/// Applies the change (see ProfileChange), checking it whole; on error the profile is
/// unchanged and the message names what was refused.
std::optional<std::string> applyProfileChange(Profile& profile, const ProfileChange& change);

/// The named presets: "default", "looks-around" (Figures 5-6), "looks-ahead" (Figure 7),
/// "paper" (the paper's eyes: R20-R25 off).
std::optional<Profile> presetProfile(std::string_view name);
/// Applies what preset `name` changes from the default on top of `profile` (so "paper" over
/// "looks-around" gives looks-around with the paper's eyes); false for an unknown name.
bool overlayPreset(Profile& profile, std::string_view name);
std::span<const std::string_view> presetNames();

}  // namespace gazecast
