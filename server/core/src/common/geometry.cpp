#include "common/geometry.hpp"

#include <algorithm>
#include <variant>

namespace gazecast::geom {

double wrapDeg(double deg) {
  double w = std::fmod(deg + 180.0, 360.0);
  if (w <= 0.0) w += 360.0;
  return w - 180.0;
}

YawPitch yawPitchOf(const Vec3& d) { return {yawOf(d), pitchOf(d)}; }

Vec3 directionOf(double yaw_deg, double pitch_deg) {
  const double y = toRad(yaw_deg), p = toRad(pitch_deg);
  return {std::cos(p) * std::sin(y), std::sin(p), std::cos(p) * std::cos(y)};
}

Frame3 Frame3::fromYawPitch(double yaw_deg, double pitch_deg) {
  const double y = toRad(yaw_deg);
  Frame3 f;
  f.forward = directionOf(yaw_deg, pitch_deg);
  f.left = Vec3(std::cos(y), 0.0, -std::sin(y));
  f.up = glm::cross(f.forward, f.left);
  return f;
}

Frame3 Frame3::rolled(double roll_deg) const {
  if (roll_deg == 0.0) return *this;
  const double r = toRad(roll_deg);
  const double c = std::cos(r), s = std::sin(r);
  return {left * c + up * s, up * c - left * s, forward};
}

Vec3 rotate(const Quat& q, const Vec3& v) {
  // v + 2 w (u x v) + 2 u x (u x v), u the vector part.
  const Vec3 u(q.x, q.y, q.z);
  const Vec3 t = 2.0 * glm::cross(u, v);
  return v + q.w * t + glm::cross(u, t);
}

YawPitchRoll yawPitchRollOf(const Quat& q) {
  const Vec3 forward = rotate(q, Vec3(0.0, 0.0, 1.0));
  const Vec3 up = rotate(q, Vec3(0.0, 1.0, 0.0));
  YawPitchRoll a;
  // Facing straight up or down the yaw is the up axis's (the face turned that way).
  const bool vertical = std::hypot(forward.x, forward.z) < 1e-9;
  a.yaw_deg = vertical ? yawOf(forward.y > 0.0 ? -up : up) : yawOf(forward);
  a.pitch_deg = pitchOf(forward);
  const Frame3 unrolled = Frame3::fromYawPitch(a.yaw_deg, a.pitch_deg);
  a.roll_deg = toDeg(std::atan2(-glm::dot(up, unrolled.left), glm::dot(up, unrolled.up)));
  return a;
}

void verticalExtent(const Shape& shape, const Vec3& centre, double& low_y, double& high_y) {
  const double half = std::holds_alternative<Sphere>(shape) ? std::get<Sphere>(shape).radius_m
                                                            : std::get<Box>(shape).half_extents_m.y;
  low_y = centre.y - half;
  high_y = centre.y + half;
}

double boundingRadius(const Shape& shape) {
  if (const auto* s = std::get_if<Sphere>(&shape)) return s->radius_m;
  return glm::length(std::get<Box>(shape).half_extents_m);
}

namespace {

// Slab test of the segment a + s (b - a), s in [0, 1], against an axis-aligned box.
bool segmentHitsBox(const Vec3& a, const Vec3& b, const Vec3& lo, const Vec3& hi) {
  const Vec3 d = b - a;
  double s_min = 0.0, s_max = 1.0;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(d[axis]) < 1e-12) {
      if (a[axis] < lo[axis] || a[axis] > hi[axis]) return false;
      continue;
    }
    double s1 = (lo[axis] - a[axis]) / d[axis];
    double s2 = (hi[axis] - a[axis]) / d[axis];
    if (s1 > s2) std::swap(s1, s2);
    s_min = std::max(s_min, s1);
    s_max = std::min(s_max, s2);
    if (s_min > s_max) return false;
  }
  return true;
}

bool segmentHitsSphere(const Vec3& a, const Vec3& b, const Vec3& c, double r) {
  const Vec3 d = b - a;
  const double len2 = glm::dot(d, d);
  const double s = len2 > 0.0 ? std::clamp(glm::dot(c - a, d) / len2, 0.0, 1.0) : 0.0;
  const Vec3 closest = a + d * s;
  return glm::dot(closest - c, closest - c) <= r * r;
}

}  // namespace

bool segmentHitsShape(const Vec3& a, const Vec3& b, const Shape& shape, const Vec3& centre) {
  if (const auto* s = std::get_if<Sphere>(&shape))
    return segmentHitsSphere(a, b, centre, s->radius_m);
  const Vec3 h = std::get<Box>(shape).half_extents_m;
  return segmentHitsBox(a, b, centre - h, centre + h);
}

bool containsPoint(const Shape& shape, const Vec3& centre, const Vec3& p) {
  if (const auto* s = std::get_if<Sphere>(&shape)) {
    return glm::dot(p - centre, p - centre) <= s->radius_m * s->radius_m;
  }
  const Vec3 h = std::get<Box>(shape).half_extents_m;
  const Vec3 d = glm::abs(p - centre);
  return d.x <= h.x && d.y <= h.y && d.z <= h.z;
}

double angleBetweenDeg(const Vec3& a, const Vec3& b) {
  const double c = glm::dot(a, b) / (glm::length(a) * glm::length(b));
  return toDeg(std::acos(std::clamp(c, -1.0, 1.0)));
}

}  // namespace gazecast::geom
