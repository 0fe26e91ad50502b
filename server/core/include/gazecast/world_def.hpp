#pragma once
/// What a world is made with (its seed, tick rate, spatial index and limits), apart from
/// the World facade: the core's own parts read it without including world.hpp.

#include "gazecast/status.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>

namespace gazecast {

/// How spatial queries find objects: a uniform grid (the default), or by testing every
/// object (the reference implementation, for tests and benchmarks). Both give identical
/// results.
enum class SpatialIndexKind : std::uint8_t { kGrid, kBruteForce };

inline constexpr double kMinTickHz = 1.0;
inline constexpr double kMaxTickHz = 1000.0;

/// Sizes a world refuses to grow past (StatusCode::kExhausted).
struct WorldLimits {
  std::size_t max_characters = std::numeric_limits<std::size_t>::max();
  std::size_t max_objects = std::numeric_limits<std::size_t>::max();
};

struct WorldDef {
  std::uint64_t seed = 1;  ///< world seed; each character's generator mixes it with its id
  double tick_hz = 60.0;   ///< [Limit: kMinTickHz..kMaxTickHz]
  SpatialIndexKind spatial_index = SpatialIndexKind::kGrid;
  WorldLimits limits = {};
};

inline WorldDef defaultWorldDef() { return {}; }

/// kInvalid naming tick_hz when it is out of its range; World's constructor needs an ok def.
Status checkWorldDef(const WorldDef& def);

/// The world's state behind the facade (world/world_impl.hpp).
struct WorldImpl;

}  // namespace gazecast
