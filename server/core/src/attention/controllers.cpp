#include "gazecast/controllers.hpp"

#include "gazecast/enum_names.hpp"
#include "gazecast/profile.hpp"

#include <set>

namespace gazecast {

// R17 Peripheral controllers: the kinds' names are enum_names.hpp's table.
std::string_view toString(ControllerKind kind) { return enumName(kind); }

std::optional<ControllerKind> controllerKindNamed(std::string_view name) {
  return enumNamed<ControllerKind>(name);
}

std::string ControllerSpec::name() const {
  if (kind == ControllerKind::kTag) return "tag:" + tag_name;
  if (kind == ControllerKind::kReact) return "react:" + tag_name;
  return std::string(toString(kind));
}

std::vector<ControllerSpec> defaultControllers() {
  return {ControllerSpec(ControllerKind::kInterest), ControllerSpec(ControllerKind::kMoving),
          ControllerSpec(ControllerKind::kPath)};
}

std::optional<std::string> validateControllers(const std::vector<ControllerSpec>& controllers) {
  std::set<std::string> names;
  for (const auto& c : controllers) {
    const bool tagged = c.kind == ControllerKind::kTag || c.kind == ControllerKind::kReact;
    if (tagged && c.tag_name.empty()) {
      return "controller '" + std::string(toString(c.kind)) + "': a tag name is required";
    }
    if (c.kind == ControllerKind::kReact) {
      if (c.action.empty()) return "controller '" + c.name() + "': an action is required";
      if (!(c.within_m > 0.0 && c.within_m <= kMaxReactDistanceM))
        return "controller '" + c.name() + "': within_m must be in (0, 1000]";
    }
    if (!names.insert(c.name()).second) return "controller '" + c.name() + "' is listed twice";
    Profile scratch;
    for (const auto& [parameter, value] : c.overrides) {
      if (auto error = setParameter(scratch, parameter, value)) {
        return "controller '" + c.name() + "': " + *error;
      }
    }
  }
  return std::nullopt;
}

}  // namespace gazecast
