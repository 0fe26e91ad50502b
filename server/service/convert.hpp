#pragma once
// Conversion between the wire contract (gazecast.v1) and the core's types: the one file
// that includes both. Conversions from the network check what the core cannot (missing
// oneofs, unspecified enums) and leave ranges and finiteness to the core's own validation;
// every error names the field.

#include "gazecast/v1/types.pb.h"
#include "gazecast/world.hpp"

#include <optional>
#include <string>

namespace gazecast::convert {

namespace pb = ::gazecast::v1;

using Problem = std::optional<std::string>;  // an error message, or nothing

Vec3 toCore(const pb::Vec3& v);
void toProto(const Vec3& v, pb::Vec3* out);

/// Shapes, tags and poses have no structure the core cannot check: its own validation
/// (World::checkObject, World::checkBody) judges the values.
void toCore(const pb::ObjectState& in, ObjectState& out);
void toProto(const ObjectState& in, pb::ObjectState* out);
/// Overrides the fields of `out` that `in` carries (eye height and ipd only when set).
void toCore(const pb::BodyPose& in, BodyPose& out);
void toProto(const BodyPose& in, pb::BodyPose* out);
Problem toCore(const pb::Target& in, Target& out, const std::string& where);
Glance toCore(pb::Glance glance);
void toProto(const Target& in, pb::Target* out);
pb::Glance toProto(Glance glance);
Problem toCore(const pb::ControllerSpec& in, ControllerSpec& out, const std::string& where);

/// Applies every field that is set in `in` over `profile`, by canonical name; names the
/// first parameter refused.
Problem applyProfile(const pb::Profile& in, Profile& profile, const std::string& where);
void toProto(const Profile& profile, pb::Profile* out);
/// The fields set in `in`, as (canonical name, value) pairs, for controller overrides.
std::vector<std::pair<std::string, double>> setParameters(const pb::Profile& in);

pb::Reason toProto(Reason reason);
pb::EventKind toProto(EventKind kind);
void toProto(const Frame& frame, pb::CharacterFrame* out);
void toProto(const Event& event, pb::RequestEvent* out);
void toProto(const AwarenessChange& change, pb::AwarenessChange* out);

}  // namespace gazecast::convert
