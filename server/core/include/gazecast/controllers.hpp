#pragma once
/// Peripheral controllers (R17 Peripheral controllers): what in the periphery of vision matters to
/// a character's task. Each has a kind, for `tag` the tag it looks for, and optional overrides of
/// the profile's parameters that apply to it alone (e.g. its own imminent_ttc_s).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gazecast {

inline constexpr double kMaxReactDistanceM = 1000.0;  ///< ControllerSpec::within_m limit

enum class ControllerKind : std::uint8_t {
  kInterest,  ///< objects of interest > 0 join the awareness list, no request (R17)
  kMoving,    ///< objects faster than moving_speed_threshold_m_s
  kPath,      ///< objects in the corridor along the body's velocity
  kTag,       ///< objects carrying the tag `tag_name`; its value scales p_monitor_peripheral
  /// R34 Reactive actions: a tag controller that also starts `action` on a tagged object once it is
  /// on a collision course and within `within_m`, the object bound to the action's first target.
  kReact,
};

struct ControllerSpec {
  ControllerSpec() = default;
  ControllerSpec(ControllerKind kind_, std::string tag_name_ = {},
                 std::vector<std::pair<std::string, double>> overrides_ = {})
      : kind(kind_), tag_name(std::move(tag_name_)), overrides(std::move(overrides_)) {}

  ControllerKind kind = ControllerKind::kInterest;
  std::string tag_name;   ///< for kTag and kReact: not empty
  std::string action;     ///< for kReact: a defined action with a target
  double within_m = 1.5;  ///< for kReact: distance from the body to the object [Limit: (0, 1000]]
  /// Profile parameters overridden for this controller, by canonical name.
  std::vector<std::pair<std::string, double>> overrides;

  /// The requester name of the controller's requests: "interest", "moving", "path",
  /// "tag:NAME" or "react:NAME".
  std::string name() const;
  bool operator==(const ControllerSpec&) const = default;
};

/// "interest", "moving", "path", "tag", "react" -> the kind.
std::optional<ControllerKind> controllerKindNamed(std::string_view name);
std::string_view toString(ControllerKind kind);

/// The walking task's controllers, which every character starts with: interest, moving, path.
std::vector<ControllerSpec> defaultControllers();

/// Checks a controller list: tag names present, no kind twice (tags: no name twice), every
/// override a known parameter in range. The message names the controller and the problem.
std::optional<std::string> validateControllers(const std::vector<ControllerSpec>& controllers);

}  // namespace gazecast
