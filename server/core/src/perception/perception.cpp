#include "perception/perception.hpp"

#include "common/geometry.hpp"
#include "perception/spatial_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

namespace gazecast {

Contact timeToContact(const BodyPose& body, const ObjectState& object) {
  const double feet_y = body.position_m.y;
  const double eye_y = feet_y + body.eye_height_m;
  const Vec3& c = object.position_m;
  // Vector from the nearest point of the body to the nearest point of the object.
  Vec3 gap;
  double surface_offset = 0.0;
  if (const auto* sphere = std::get_if<Sphere>(&object.shape)) {
    gap = Vec3(c.x - body.position_m.x, c.y - std::clamp(c.y, feet_y, eye_y),
               c.z - body.position_m.z);
    surface_offset = sphere->radius_m;
  } else {
    const Vec3 h = std::get<Box>(object.shape).half_extents_m;
    const double low = c.y - h.y, high = c.y + h.y;
    gap.x = std::clamp(body.position_m.x, c.x - h.x, c.x + h.x) - body.position_m.x;
    gap.z = std::clamp(body.position_m.z, c.z - h.z, c.z + h.z) - body.position_m.z;
    gap.y = eye_y < low ? low - eye_y : (feet_y > high ? high - feet_y : 0.0);
  }
  const double length = glm::length(gap);
  Contact contact;
  contact.distance_m = length - surface_offset;
  if (contact.distance_m <= 0.0 || length < 1e-12) {
    contact.ttc_s = 0.0;
    return contact;
  }
  const Vec3 relative_velocity = object.velocity_m_s - body.velocity_m_s;
  contact.closing_speed_m_s = -glm::dot(gap / length, relative_velocity);
  contact.ttc_s = contact.closing_speed_m_s > 1e-9 ? contact.distance_m / contact.closing_speed_m_s
                                                   : std::numeric_limits<double>::infinity();
  return contact;
}

Periphery::Periphery(const Vec3& eye, const Vec3& centre_of_vision, double half_angle_deg,
                     double range_m)
    : eye_(eye),
      vision_(glm::normalize(centre_of_vision)),
      cos_half_angle_(std::cos(geom::toRad(half_angle_deg))),
      range2_(range_m * range_m) {}

std::optional<double> collisionTime(const BodyPose& body, double body_radius_m,
                                    const ObjectState& object, double horizon_s) {
  double low = 0.0, high = 0.0;
  geom::verticalExtent(object.shape, object.position_m, low, high);
  if (high < body.position_m.y || low > body.position_m.y + body.eye_height_m) return std::nullopt;
  const double px = object.position_m.x - body.position_m.x;
  const double pz = object.position_m.z - body.position_m.z;
  const double vx = object.velocity_m_s.x - body.velocity_m_s.x;
  const double vz = object.velocity_m_s.z - body.velocity_m_s.z;
  const double reach = body_radius_m + horizontalRadius(object.shape);
  const double p2 = px * px + pz * pz;
  if (p2 <= reach * reach) return 0.0;
  const double a = vx * vx + vz * vz;
  const double b = px * vx + pz * vz;
  if (a < 1e-12 || b >= 0.0) return std::nullopt;  // not moving relative, or moving apart
  const double discriminant = b * b - a * (p2 - reach * reach);
  if (discriminant < 0.0) return std::nullopt;  // the closest approach misses
  const double t = (-b - std::sqrt(discriminant)) / a;
  if (t > horizon_s) return std::nullopt;
  return t;
}

}  // namespace gazecast
