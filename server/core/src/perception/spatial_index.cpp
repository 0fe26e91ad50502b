#include "perception/spatial_index.hpp"

#include "common/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

namespace gazecast {

double horizontalRadius(const Shape& shape) {
  if (const auto* s = std::get_if<Sphere>(&shape)) return s->radius_m;
  const Vec3 h = std::get<Box>(shape).half_extents_m;
  return std::sqrt(h.x * h.x + h.z * h.z);  // not hypot: these predicates are the hot path
}

namespace {

std::int64_t cellOf(double coordinate) {
  return static_cast<std::int64_t>(std::floor(coordinate / kCellSizeM));
}

int phaseOfCell(std::int64_t cx, std::int64_t cz) {
  return static_cast<int>((cx & 3) + 4 * (cz & 3));  // two's complement: & 3 is mod 4
}

// Horizontal distance from point p to the segment a-b.
double distanceToSegmentXZ(double px, double pz, const Vec3& a, const Vec3& b) {
  const double dx = b.x - a.x, dz = b.z - a.z;
  const double len2 = dx * dx + dz * dz;
  double s = len2 > 0.0 ? ((px - a.x) * dx + (pz - a.z) * dz) / len2 : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  const double ex = px - (a.x + s * dx), ez = pz - (a.z + s * dz);
  return std::sqrt(ex * ex + ez * ez);
}

// The exact occlusion predicate, shared by both indices.
bool blocks(const ObjectState& o, const Vec3& a, const Vec3& b, const ObjectState* target) {
  return &o != target && geom::segmentHitsShape(a, b, o.shape, o.position_m) &&
         !geom::containsPoint(o.shape, o.position_m, a);
}

class BruteForceIndex final : public SpatialIndex {
 public:
  void rebuild(std::span<const ObjectState> objects, bool occluders_only) override {
    objects_ = objects;
    selected_.clear();
    for (std::uint32_t i = 0; i < objects.size(); ++i) {
      if (!occluders_only || objects[i].occluder) selected_.push_back(i);
    }
  }
  void rebuildPeople(std::span<const ObjectState> people) override { people_ = people; }
  void query(const DiskQuery& q, Layers layers, std::vector<std::uint32_t>& out) const override {
    visit(
        layers, [&](const ObjectState& o) { return q.matches(o); }, out);
  }
  void query(const CorridorQuery& q, Layers layers,
             std::vector<std::uint32_t>& out) const override {
    visit(
        layers, [&](const ObjectState& o) { return q.matches(o); }, out);
  }
  bool segmentBlocked(const Vec3& a, const Vec3& b, const ObjectState* target) const override {
    for (const std::uint32_t i : selected_) {
      if (blocks(objects_[i], a, b, target)) return true;
    }
    return false;
  }

 private:
  template <typename Matches>
  void visit(Layers layers, Matches&& matches, std::vector<std::uint32_t>& out) const {
    for (const std::uint32_t i : selected_) {
      if (matches(objects_[i])) out.push_back(i);
    }
    if (layers != Layers::kObjectsAndPeople) return;
    for (std::uint32_t i = 0; i < people_.size(); ++i) {
      if (matches(people_[i])) out.push_back(i | kPersonBit);
    }
  }

  std::span<const ObjectState> objects_, people_;
  std::vector<std::uint32_t> selected_;
};

// A compact spatial hash: each layer's entries sorted by the hash slot of their centre's cell
// (a counting sort, so a rebuild is O(n) with no allocation once warm). Cells that share a
// slot only cost extra predicate tests, and may repeat an entry in the results.
class GridIndex final : public SpatialIndex {
 public:
  void rebuild(std::span<const ObjectState> objects, bool occluders_only) override {
    objects_ = objects;
    objects_layer_.rebuild(objects, occluders_only, 0);
  }
  void rebuildPeople(std::span<const ObjectState> people) override {
    people_layer_.rebuild(people, false, kPersonBit);
  }

  void query(const DiskQuery& q, Layers layers, std::vector<std::uint32_t>& out) const override {
    const double reach = q.radius_m + maxRadius(layers);
    visitCells(q.centre.x - reach, q.centre.x + reach, q.centre.z - reach, q.centre.z + reach,
               q.phase, layers, [&](const Entry& e) {
                 if (q.matches(e.x, e.z, e.radius_m, e.phase)) out.push_back(e.index);
               });
  }

  void query(const CorridorQuery& q, Layers layers,
             std::vector<std::uint32_t>& out) const override {
    const Vec3 end = q.origin + q.direction * q.length_m;
    const double reach = q.half_width_m + maxRadius(layers);
    visitCells(std::min(q.origin.x, end.x) - reach, std::max(q.origin.x, end.x) + reach,
               std::min(q.origin.z, end.z) - reach, std::max(q.origin.z, end.z) + reach, -1, layers,
               [&](const Entry& e) {
                 if (q.matches(e.x, e.z, e.radius_m)) out.push_back(e.index);
               });
  }

  bool segmentBlocked(const Vec3& a, const Vec3& b, const ObjectState* target) const override {
    const Layer& layer = objects_layer_;
    if (layer.entries.empty()) return false;
    // Cells whose square lies within max_radius of the segment (horizontally) can hold a
    // centre of a blocking object.
    const double reach = layer.max_radius;
    const double cell_half_diagonal = kCellSizeM * 0.70710678118654757;
    const std::int64_t x0 = cellOf(std::min(a.x, b.x) - reach),
                       x1 = cellOf(std::max(a.x, b.x) + reach);
    const std::int64_t z0 = cellOf(std::min(a.z, b.z) - reach),
                       z1 = cellOf(std::max(a.z, b.z) + reach);
    // A long segment's box can hold billions of cells (coordinates reach 1e6 m: one look
    // across the world would stall it for hours). Past as many cells as there are objects,
    // testing each object is cheaper, and the same answer.
    if (static_cast<std::uint64_t>(x1 - x0 + 1) * static_cast<std::uint64_t>(z1 - z0 + 1) >
        layer.entries.size()) {
      return std::any_of(layer.entries.begin(), layer.entries.end(),
                         [&](const Entry& e) { return blocks(objects_[e.index], a, b, target); });
    }
    for (std::int64_t cx = x0; cx <= x1; ++cx) {
      for (std::int64_t cz = z0; cz <= z1; ++cz) {
        const double mid_x = (static_cast<double>(cx) + 0.5) * kCellSizeM;
        const double mid_z = (static_cast<double>(cz) + 0.5) * kCellSizeM;
        if (distanceToSegmentXZ(mid_x, mid_z, a, b) > reach + cell_half_diagonal) continue;
        for (const Entry& e : layer.cell(cellHash(cx, cz))) {
          if (blocks(objects_[e.index], a, b, target)) return true;
        }
      }
    }
    return false;
  }

 private:
  static constexpr std::uint32_t kNotIndexed = 0xFFFFFFFFu;
  // What the disk and corridor predicates read of an object, stored in the grid's order so
  // that a cell's objects are tested from one run of memory, not from the objects' states.
  struct Entry {
    double x, z;          // the centre's horizontal position
    double radius_m;      // horizontalRadius(shape)
    std::uint32_t index;  // with kPersonBit in the people's layer
    int phase;            // sweepPhase(centre)
  };

  static std::uint64_t cellHash(std::int64_t cx, std::int64_t cz) {
    const auto h = static_cast<std::uint64_t>(cx) * 0x9E3779B97F4A7C15ULL ^
                   static_cast<std::uint64_t>(cz) * 0xC2B2AE3D27D4EB4FULL;
    return h ^ (h >> 29);
  }

  // One layer: its entries grouped by slot, a cell's in the slot of its hash.
  struct Layer {
    std::vector<std::uint32_t> slot_start, fill, slot_of;
    std::vector<Entry> entries;
    std::uint64_t mask = 63;
    double max_radius = 0.0;

    std::span<const Entry> cell(std::uint64_t hash) const {
      const std::uint64_t s = hash & mask;
      return std::span<const Entry>(entries).subspan(slot_start[s],
                                                     slot_start[s + 1] - slot_start[s]);
    }
    void rebuild(std::span<const ObjectState> objects, bool occluders_only,
                 std::uint32_t index_bit) {
      std::size_t count = 0;
      max_radius = 0.0;
      for (const auto& o : objects) {
        if (occluders_only && !o.occluder) continue;
        ++count;
        max_radius = std::max(max_radius, horizontalRadius(o.shape));
      }
      std::size_t slots = 64;
      while (slots < 2 * count) slots *= 2;
      mask = slots - 1;
      slot_start.assign(slots + 1, 0);
      slot_of.resize(objects.size());
      for (std::uint32_t i = 0; i < objects.size(); ++i) {
        if (occluders_only && !objects[i].occluder) {
          slot_of[i] = kNotIndexed;
          continue;
        }
        const Vec3& p = objects[i].position_m;
        slot_of[i] = static_cast<std::uint32_t>(cellHash(cellOf(p.x), cellOf(p.z)) & mask);
        ++slot_start[slot_of[i] + 1];
      }
      for (std::size_t s = 0; s < slots; ++s) slot_start[s + 1] += slot_start[s];
      entries.resize(count);
      fill.assign(slot_start.begin(), slot_start.end() - 1);
      for (std::uint32_t i = 0; i < objects.size(); ++i) {
        if (slot_of[i] == kNotIndexed) continue;
        const Vec3& p = objects[i].position_m;
        entries[fill[slot_of[i]]++] = {p.x, p.z, horizontalRadius(objects[i].shape), i | index_bit,
                                       sweepPhase(p)};
      }
    }
  };

  double maxRadius(Layers layers) const {
    return layers == Layers::kObjectsAndPeople
               ? std::max(objects_layer_.max_radius, people_layer_.max_radius)
               : objects_layer_.max_radius;
  }

  template <typename Visit>
  void visitCells(double min_x, double max_x, double min_z, double max_z, int phase, Layers layers,
                  Visit&& visit) const {
    const bool people = layers == Layers::kObjectsAndPeople && !people_layer_.entries.empty();
    if (objects_layer_.entries.empty() && !people) return;
    const std::int64_t x0 = cellOf(min_x), x1 = cellOf(max_x);
    const std::int64_t z0 = cellOf(min_z), z1 = cellOf(max_z);
    // With a phase, only cells of that phase: every fourth column and row.
    const std::int64_t step = phase < 0 ? 1 : 4;
    const std::int64_t start_x = phase < 0 ? x0 : x0 + (((phase & 3) - (x0 & 3)) & 3);
    const std::int64_t start_z = phase < 0 ? z0 : z0 + (((phase >> 2) - (z0 & 3)) & 3);
    // A huge query would visit more cells than there are slots: walk the entries instead.
    const auto columns = static_cast<std::size_t>((x1 - start_x) / step + 1);
    const auto rows = static_cast<std::size_t>((z1 - start_z) / step + 1);
    const std::size_t slots =
        objects_layer_.slot_start.size() + (people ? people_layer_.slot_start.size() : 0);
    if (columns * rows > slots) {
      for (const Entry& e : objects_layer_.entries) visit(e);
      if (people) {
        for (const Entry& e : people_layer_.entries) visit(e);
      }
      return;
    }
    for (std::int64_t cx = start_x; cx <= x1; cx += step) {
      for (std::int64_t cz = start_z; cz <= z1; cz += step) {
        const std::uint64_t hash = cellHash(cx, cz);
        if (!objects_layer_.entries.empty()) {
          for (const Entry& e : objects_layer_.cell(hash)) visit(e);
        }
        if (people) {
          for (const Entry& e : people_layer_.cell(hash)) visit(e);
        }
      }
    }
  }

  std::span<const ObjectState> objects_;
  Layer objects_layer_, people_layer_;
};

}  // namespace

int sweepPhase(const Vec3& position) { return phaseOfCell(cellOf(position.x), cellOf(position.z)); }

bool DiskQuery::matches(const ObjectState& o) const {
  return matches(o.position_m.x, o.position_m.z, horizontalRadius(o.shape),
                 phase >= 0 ? sweepPhase(o.position_m) : -1);
}

bool CorridorQuery::matches(const ObjectState& o) const {
  return matches(o.position_m.x, o.position_m.z, horizontalRadius(o.shape));
}

std::unique_ptr<SpatialIndex> makeSpatialIndex(SpatialIndexKind kind) {
  if (kind == SpatialIndexKind::kBruteForce) return std::make_unique<BruteForceIndex>();
  return std::make_unique<GridIndex>();
}

}  // namespace gazecast
