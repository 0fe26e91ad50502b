#pragma once
// Angles, frames and intersection tests of the attention core. Radians inside, degrees
// at the API boundary. Frames follow docs/model.md: +Z forward, +Y up, +X left.

#include "gazecast/types.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

namespace gazecast::geom {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr double kRadPerDeg = std::numbers::pi / 180.0;
inline double toRad(double deg) { return deg * kRadPerDeg; }
inline double toDeg(double rad) { return rad * kDegPerRad; }

/// Wraps an angle in degrees into (-180, 180].
double wrapDeg(double deg);

/// Yaw and pitch (degrees) of a direction given in some frame's local coordinates.
struct YawPitch {
  double yaw_deg = 0.0;
  double pitch_deg = 0.0;
};
YawPitch yawPitchOf(const Vec3& local_dir);
/// Its yaw alone, or its pitch alone (yawPitchOf's, without the other's atan2).
inline double yawOf(const Vec3& d) { return toDeg(std::atan2(d.x, d.z)); }
inline double pitchOf(const Vec3& d) {
  return toDeg(std::atan2(d.y, std::sqrt(d.x * d.x + d.z * d.z)));
}
/// Unit direction in a frame's local coordinates from yaw and pitch (degrees).
Vec3 directionOf(double yaw_deg, double pitch_deg);

/// An orthonormal frame turned by yaw about world +Y then pitched about its left axis.
struct Frame3 {
  Vec3 left, up, forward;
  static Frame3 fromYawPitch(double yaw_deg, double pitch_deg);
  Vec3 toLocal(const Vec3& world) const {
    return {glm::dot(world, left), glm::dot(world, up), glm::dot(world, forward)};
  }
  Vec3 toWorld(const Vec3& local) const {
    return left * local.x + up * local.y + forward * local.z;
  }
  /// This frame turned by `roll_deg` about its forward axis (right-handed about +Z: positive
  /// lifts the left axis toward up); the same frame, bit for bit, at 0.
  Frame3 rolled(double roll_deg) const;
};

/// A rotation's yaw about world +Y, then pitch about the turned left axis, then roll about
/// the face's forward axis (degrees): the order Frame3::fromYawPitch(yaw, pitch).rolled(roll)
/// composes. `q` must be a unit quaternion.
struct YawPitchRoll {
  double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;
};
YawPitchRoll yawPitchRollOf(const Quat& q);
/// `v` rotated by the unit quaternion `q`.
Vec3 rotate(const Quat& q, const Vec3& v);

/// Vertical extent (lowest, highest y) of a shape centred at `centre`.
void verticalExtent(const Shape& shape, const Vec3& centre, double& low_y, double& high_y);

/// Radius of the sphere that bounds a shape.
double boundingRadius(const Shape& shape);

/// True when the segment from a to b passes through the shape centred at `centre`.
bool segmentHitsShape(const Vec3& a, const Vec3& b, const Shape& shape, const Vec3& centre);

/// True when point p lies inside the shape centred at `centre`.
bool containsPoint(const Shape& shape, const Vec3& centre, const Vec3& p);

/// Angle in degrees between two non-zero vectors.
double angleBetweenDeg(const Vec3& a, const Vec3& b);

}  // namespace gazecast::geom
