// The checks of World::apply's commands (ids, numbers, ranges): each names what is wrong and
// where, so that a refused command says why and changes nothing.

#include "world/world_impl.hpp"

#include <cmath>
#include <string>

namespace gazecast {
namespace {

constexpr const char* kPositionLimit = "position_m must be finite, within +-1000000 m";
constexpr const char* kVelocityLimit = "velocity_m_s must be finite, within +-10000 m/s";

// Finite, every component within +-limit (false for NaN).
bool within(const Vec3& v, double limit) {
  return std::abs(v.x) <= limit && std::abs(v.y) <= limit && std::abs(v.z) <= limit;
}

std::string quoted(const std::string& id) { return "'" + id + "'"; }
std::string characterPlace(const std::string& id) { return "character " + quoted(id) + ": "; }

}  // namespace

// Ids are bounded and plain, so they are safe to log, to route on and to use as file names.
Status checkId(std::string_view what, const std::string& id, bool may_be_empty) {
  if ((id.empty() && may_be_empty) || isId(id)) return {};
  const std::string shown = id.size() > 40 ? id.substr(0, 40) + "..." : id;
  return Status::invalid(std::string(what) + " '" + shown + "' must be 1-" +
                         std::to_string(kMaxIdBytes) + " letters, digits or . _ - : (got " +
                         std::to_string(id.size()) + " bytes)");
}

// What R7 and the tag controllers read of an object, or of a character (R27 Characters perceive
// characters).
Status checkInterestAndTags(double interest,
                            const std::vector<std::pair<std::string, double>>& tags,
                            const std::string& where) {
  if (!(interest >= 0.0 && interest <= 1.0))
    return Status::invalid(where + "interest must be in [0, 1]");
  for (const auto& [name, value] : tags) {
    if (Status s = checkId("tag name", name); !s.ok()) return s.prefixed(where);
    if (!(value >= 0.0 && value <= 1.0))
      return Status::invalid(where + "tag " + quoted(name) + " must be in [0, 1]");
  }
  return {};
}

Status checkObjectState(const ObjectState& o) {
  if (Status s = checkId("object id", o.id); !s.ok()) return s;
  const std::string where = "object " + quoted(o.id) + ": ";
  if (!within(o.position_m, kMaxCoordinateM)) return Status::invalid(where + kPositionLimit);
  if (!within(o.velocity_m_s, kMaxSpeedMS)) return Status::invalid(where + kVelocityLimit);
  if (const auto* s = std::get_if<Sphere>(&o.shape)) {
    if (!(s->radius_m > 0.0 && s->radius_m <= kMaxSizeM))
      return Status::invalid(where + "sphere radius_m must be in (0, 10000]");
  } else {
    const Vec3 h = std::get<Box>(o.shape).half_extents_m;
    if (!within(h, kMaxSizeM) || h.x <= 0.0 || h.y <= 0.0 || h.z <= 0.0) {
      return Status::invalid(where + "box half_extents_m must all be in (0, 10000]");
    }
  }
  return checkInterestAndTags(o.interest, o.tags, where);
}

Status checkBodyPose(const BodyPose& b, const std::string& character) {
  const std::string where = characterPlace(character);
  if (!within(b.position_m, kMaxCoordinateM)) return Status::invalid(where + kPositionLimit);
  if (!within(b.velocity_m_s, kMaxSpeedMS)) return Status::invalid(where + kVelocityLimit);
  if (!std::isfinite(b.heading_deg)) return Status::invalid(where + "heading_deg must be finite");
  if (!(std::isfinite(b.eye_height_m) && b.eye_height_m > 0.0 &&
        b.eye_height_m <= kMaxEyeHeightM)) {
    return Status::invalid(where + "eye_height_m must be in (0, 10]");
  }
  if (!(b.ipd_m >= 0.0 && b.ipd_m <= kMaxIpdM))
    return Status::invalid(where + "ipd_m must be in [0, 0.2]");
  return {};
}

Status checkTracking(const Tracking& t, const std::string& character) {
  const std::string where = characterPlace(character);
  if (t.eyes && !t.head)
    return Status::invalid(where + "tracking.eyes needs tracking.head (eyes are read in the head)");
  if (t.eye_privacy != EyePrivacy::kFiltered && t.eye_privacy != EyePrivacy::kRaw)
    return Status::invalid(where + "tracking.eye_privacy must be FILTERED or RAW");
  return {};
}

namespace {

bool nearUnit(double length) { return std::abs(length - 1.0) <= kUnitTolerance; }

}  // namespace

Status checkTrackedPose(const TrackedPose& p) {
  // The place, built only for a refusal: poses stream in at a headset's rate.
  const auto refused = [&](const std::string& what) {
    return Status::invalid(characterPlace(p.character) + "tracked pose: " + what);
  };
  if (!(std::isfinite(p.t_s) && p.t_s >= 0.0)) return refused("t_s must be finite and >= 0");
  if (!within(p.head_position_m, kMaxCoordinateM))
    return refused("head_position_m must be finite, within +-1000000 m");
  const Quat& q = p.head_orientation;
  const double q_length = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!(std::isfinite(q_length) && nearUnit(q_length))) {
    return refused("head_orientation must be a unit quaternion (x y z w), within 1e-3 (length " +
                   std::to_string(q_length) + ")");
  }
  for (const auto& [name, dir] :
       {std::pair{"left_eye_dir", &p.left_eye_dir}, std::pair{"right_eye_dir", &p.right_eye_dir}}) {
    if (*dir && !(within(**dir, 2.0) && nearUnit(glm::length(**dir))))
      return refused(std::string(name) + " must be a unit vector, within 1e-3");
  }
  for (const auto& [name, lid] :
       {std::pair{"left_lid", &p.left_lid}, std::pair{"right_lid", &p.right_lid}}) {
    if (*lid && !(**lid >= 0.0 && **lid <= 1.0))
      return refused(std::string(name) + " must be in [0, 1]");
  }
  return {};
}

Status checkTarget(const Target& t, const std::string& where) {
  switch (t.kind) {
    case TargetKind::kObject:
      return checkId("target object id", t.object_id).prefixed(where);
    case TargetKind::kLocation:
      if (!within(t.point, kMaxCoordinateM))
        return Status::invalid(where + "target location must be finite, within +-1000000 m");
      return {};
    case TargetKind::kLocal:
      if (!within(t.point, kMaxCoordinateM) || glm::length(t.point) < 1e-9) {
        return Status::invalid(where + "target local direction must be non-zero, within +-1000000");
      }
      return {};
    case TargetKind::kCharacter:
      return checkId("target character id", t.character_id).prefixed(where);
  }
  return Status::invalid(where + "unknown target kind");
}

Status checkRequest(const Request& r) {
  if (Status s = checkId("request id", r.id); !s.ok()) return s;
  const std::string where = "request " + quoted(r.id) + ": ";
  if (Status s = checkId("requester", r.requester, true); !s.ok()) return s.prefixed(where);
  if (Status s = checkTarget(r.target, where); !s.ok()) return s;
  if (!(std::isfinite(r.interval_s) && r.interval_s >= 0.0))
    return Status::invalid(where + "interval_s must be >= 0");
  if (std::isnan(r.min_distance_m))
    return Status::invalid(where + "min_distance_m must be a number");
  if (r.max_times && (*r.max_times < 1 || *r.max_times > kMaxMonitorTimes))
    return Status::invalid(where + "max_times must be in [1, " + std::to_string(kMaxMonitorTimes) +
                           "]");
  if (r.priority < -kMaxPriority || r.priority > kMaxPriority) {
    return Status::invalid(where + "priority must be in [-" + std::to_string(kMaxPriority) + ", " +
                           std::to_string(kMaxPriority) + "]");
  }
  if (r.length_s && !(*r.length_s > 0.0 && *r.length_s <= kMaxLookLengthS))
    return Status::invalid(where + "length_s must be in (0, 3600]");
  return {};
}

Status checkControllers(const std::vector<ControllerSpec>& list, const std::string& character) {
  for (const auto& c : list) {
    if (c.kind != ControllerKind::kTag) continue;
    if (Status s = checkId("controller tag name", c.tag_name); !s.ok())
      return s.prefixed(characterPlace(character));
  }
  if (auto e = validateControllers(list)) return Status::invalid(characterPlace(character) + *e);
  return {};
}

}  // namespace gazecast
