#include "gazecast/controllers.hpp"

#include "gazecast/profile.hpp"

#include <set>

namespace gazecast {

std::string_view toString(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kInterest:
      return "interest";
    case ControllerKind::kMoving:
      return "moving";
    case ControllerKind::kPath:
      return "path";
    case ControllerKind::kTag:
      return "tag";
  }
  return "?";
}

std::optional<ControllerKind> controllerKindNamed(std::string_view name) {
  for (const auto kind : {ControllerKind::kInterest, ControllerKind::kMoving, ControllerKind::kPath,
                          ControllerKind::kTag}) {
    if (toString(kind) == name) return kind;
  }
  return std::nullopt;
}

std::string ControllerSpec::name() const {
  if (kind == ControllerKind::kTag) return "tag:" + tag_name;
  return std::string(toString(kind));
}

std::vector<ControllerSpec> defaultControllers() {
  return {{ControllerKind::kInterest, {}, {}},
          {ControllerKind::kMoving, {}, {}},
          {ControllerKind::kPath, {}, {}}};
}

std::optional<std::string> validateControllers(const std::vector<ControllerSpec>& controllers) {
  std::set<std::string> names;
  for (const auto& c : controllers) {
    if (c.kind == ControllerKind::kTag && c.tag_name.empty()) {
      return "controller 'tag': a tag name is required";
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
