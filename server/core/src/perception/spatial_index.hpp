#pragma once
// Spatial queries of the world (issue: perception at crowd scale). Every query is an exact
// predicate on objects; an index only narrows down which objects it tests. GridIndex hashes
// objects by the horizontal cell of their centre; BruteForceIndex tests every object and is
// the reference the property tests compare the grid against. Both find the same set of
// object indices, which their callers put in ascending order, so a world behaves the same,
// bit for bit, with either.

#include "gazecast/types.hpp"
#include "gazecast/world_def.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace gazecast {

/// Horizontal cell size of the grid and of the periphery sweep's phases.
inline constexpr double kCellSizeM = 8.0;
/// The slow periphery sweep visits one phase of 16 (a 4 x 4 pattern of cells) per tick.
inline constexpr int kSweepPhases = 16;

/// Radius of the vertical cylinder around an object's centre that holds its shape,
/// measured in the horizontal plane.
double horizontalRadius(const Shape& shape);
/// The sweep phase of a horizontal position: which tick of kSweepPhases examines it.
int sweepPhase(const Vec3& position);

/// A horizontal disk, optionally restricted to objects whose centre is in one sweep phase.
struct DiskQuery {
  Vec3 centre{0.0};
  double radius_m = 0.0;
  int phase = -1;  ///< -1: every object; else only objects with sweepPhase(centre) == phase
  bool matches(const ObjectState& o) const;
  /// The same predicate on an object's centre (x, z), horizontalRadius and sweepPhase.
  bool matches(double x, double z, double object_radius_m, int object_phase) const {
    if (phase >= 0 && object_phase != phase) return false;
    const double dx = x - centre.x, dz = z - centre.z;
    const double reach = radius_m + object_radius_m;
    return dx * dx + dz * dz <= reach * reach;
  }
};

/// A horizontal rectangle from `origin` along unit `direction` (the path corridor, R17).
struct CorridorQuery {
  Vec3 origin{0.0};
  Vec3 direction{0.0, 0.0, 1.0};  ///< horizontal unit vector
  double length_m = 0.0;
  double half_width_m = 0.0;
  bool matches(const ObjectState& o) const;
  /// The same predicate on an object's centre (x, z) and horizontalRadius.
  bool matches(double x, double z, double object_radius_m) const {
    const double rx = x - origin.x, rz = z - origin.z;
    const double along = rx * direction.x + rz * direction.z;
    const double across = rx * direction.z - rz * direction.x;
    const double da = along - std::clamp(along, 0.0, length_m);
    const double dc = across - std::clamp(across, -half_width_m, half_width_m);
    return da * da + dc * dc <= object_radius_m * object_radius_m;
  }
};

/// R27 Characters perceive characters: perception indices with this bit set name the characters'
/// stand-ins (WorldView::perceived), those without it the world's objects.
inline constexpr std::uint32_t kPersonBit = 0x80000000u;

/// What a query looks among: the objects alone, or the characters' stand-ins too.
enum class Layers : std::uint8_t { kObjects, kObjectsAndPeople };

/// One index of what characters perceive, in two layers: the world's objects, rebuilt when
/// they change, and the characters' stand-ins (R27), rebuilt every tick on their own. A query
/// visits each cell once for both.
class SpatialIndex {
 public:
  virtual ~SpatialIndex() = default;
  /// Indexes `objects` (the world's array; indices refer to it), keeping those selected.
  virtual void rebuild(std::span<const ObjectState> objects, bool occluders_only) = 0;
  /// The stand-ins' layer (indices into `people`, marked with kPersonBit); the objects'
  /// layer stays as it is.
  virtual void rebuildPeople(std::span<const ObjectState> people) = 0;
  /// Appends the indices of matching objects (and stand-ins), in no set order and maybe
  /// repeated: a caller that asks several queries sorts and dedupes them all at once
  /// (perception, R16).
  virtual void query(const DiskQuery& q, Layers layers, std::vector<std::uint32_t>& out) const = 0;
  virtual void query(const CorridorQuery& q, Layers layers,
                     std::vector<std::uint32_t>& out) const = 0;
  /// R9 Request rejection, R16: true when the segment a-b passes through an indexed object other
  /// than `target`, ignoring objects that contain `a` (see WorldView::occluded). Objects only.
  virtual bool segmentBlocked(const Vec3& a, const Vec3& b, const ObjectState* target) const = 0;
};

std::unique_ptr<SpatialIndex> makeSpatialIndex(SpatialIndexKind kind);

}  // namespace gazecast
