#pragma once
// Perception geometry (R16, R18, R19): the periphery test, time to contact, and the
// collision-course test. Pure functions of body and object states.

#include "gazecast/types.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <optional>

namespace gazecast {

/// R18 Time to contact: distance from the body (a vertical segment from the feet to the eyes) to
/// the object's surface, the speed at which it shrinks, and their ratio.
struct Contact {
  double distance_m = 0.0;         ///< <= 0 when touching
  double closing_speed_m_s = 0.0;  ///< > 0 when approaching (from relative velocities)
  double ttc_s = 0.0;              ///< distance / closing speed; infinity when not closing
};
Contact timeToContact(const BodyPose& body, const ObjectState& object);

/// R16 Peripheral field: the periphery of vision, from the eyes around the centre of vision.
class Periphery {
 public:
  Periphery(const Vec3& eye, const Vec3& centre_of_vision, double half_angle_deg, double range_m);
  /// The point lies within half_angle_deg of the centre of vision and range_m of the eyes
  /// (inline: perception asks it of every candidate).
  bool contains(const Vec3& point) const {
    const Vec3 to_point = point - eye_;
    const double dist2 = glm::dot(to_point, to_point);
    if (dist2 > range2_) return false;
    if (dist2 < 1e-12) return true;
    return glm::dot(to_point, vision_) >= cos_half_angle_ * std::sqrt(dist2);
  }

 private:
  Vec3 eye_, vision_;  // vision_ is a unit vector
  double cos_half_angle_, range2_;
};

inline bool inPeriphery(const Vec3& eye, const Vec3& centre_of_vision, double half_angle_deg,
                        double range_m, const Vec3& point) {
  return Periphery(eye, centre_of_vision, half_angle_deg, range_m).contains(point);
}

/// Closest-approach test in the horizontal plane: the time of first contact between the
/// body (a cylinder of body_radius_m) and the object's horizontal bounding circle, if
/// their vertical extents overlap and contact comes within horizon_s.
std::optional<double> collisionTime(const BodyPose& body, double body_radius_m,
                                    const ObjectState& object, double horizon_s);

}  // namespace gazecast
