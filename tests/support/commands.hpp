#pragma once
// Short forms of World::apply for tests: one command each, returning what the test checks.

#include "gazecast/world.hpp"

#include <string>
#include <string_view>
#include <utility>

namespace gazecast::testing {

inline Status putObject(World& world, const ObjectState& object) {
  return world.apply(cmd::Snapshot::upserting(object)).status;
}
/// True when the object was there and is gone.
inline bool removeObject(World& world, const std::string& id) {
  const CommandResult r = world.apply(cmd::Snapshot::removing(id));
  return r.status.ok() && std::get<SnapshotResult>(r.value).removed == 1;
}
inline Status addCharacter(World& world, const CharacterDef& def) {
  return world.apply(cmd::AddCharacter{def, {}, {}}).status;
}
/// The whole pose, as a patch that names every field.
inline Status setBody(World& world, const std::string& character, const BodyPose& body) {
  return world
      .apply(cmd::Snapshot::posing({character, body.position_m, body.heading_deg, body.velocity_m_s,
                                    body.eye_height_m, body.ipd_m}))
      .status;
}
inline CommandResult submitImmediate(World& world, const std::string& character,
                                     const Request& request) {
  return world.apply(cmd::Immediate{character, request});
}
inline CommandResult submitMonitor(World& world, const std::string& character,
                                   const Request& request) {
  return world.apply(cmd::Monitor{character, request});
}
// Purge filters by name (brace-initialising PurgeFilter trips GCC 12's -Wmaybe-uninitialized).
inline PurgeFilter byRequest(std::string id, std::string purger = {}) {
  PurgeFilter f;
  f.by = PurgeFilter::By::kRequest;
  f.name = std::move(id);
  f.purger = std::move(purger);
  return f;
}
inline PurgeFilter byRequester(std::string requester) {
  PurgeFilter f;
  f.by = PurgeFilter::By::kRequester;
  f.name = std::move(requester);
  return f;
}
inline PurgeFilter byTarget(Target target) {
  PurgeFilter f;
  f.by = PurgeFilter::By::kTarget;
  f.target = std::move(target);
  return f;
}

/// "o" + 7 -> "o7", written so that GCC 12 sees no overlapping copy (its -Wrestrict
/// misfires on "literal" + std::to_string(n)).
inline std::string numbered(std::string_view prefix, std::size_t n) {
  std::string id(prefix);
  id += std::to_string(n);
  return id;
}

/// Monitors removed, or -1 when the purge was refused.
inline int purge(World& world, const std::string& character, const PurgeFilter& filter) {
  const CommandResult r = world.apply(cmd::Purge{character, filter});
  return r.status.ok() ? std::get<PurgeResult>(r.value).removed : -1;
}

}  // namespace gazecast::testing
