#include "ground_grid.hpp"

#include <algorithm>
#include <cmath>

namespace gazecast::service {

GroundGrid::GroundGrid(const std::vector<Vec3>& positions) {
  if (positions.empty()) return;
  double max_x = positions[0].x, max_z = positions[0].z;
  min_x_ = max_x;
  min_z_ = max_z;
  for (const Vec3& p : positions) {
    if (!std::isfinite(p.x) || !std::isfinite(p.z)) return;
    min_x_ = std::min(min_x_, p.x);
    max_x = std::max(max_x, p.x);
    min_z_ = std::min(min_z_, p.z);
    max_z = std::max(max_z, p.z);
  }
  const double width = max_x - min_x_, depth = max_z - min_z_;
  const auto n = static_cast<double>(positions.size());
  // About four to a cell whether they fill a square or stand in a line; never fewer cells
  // than that would need, never more than there are characters (plus a row and a column).
  cell_m_ = std::max({2.0 * std::sqrt(width * depth / n), 4.0 * std::max(width, depth) / n, 1e-6});
  columns_ = static_cast<int>(width / cell_m_) + 1;
  rows_ = static_cast<int>(depth / cell_m_) + 1;
  const auto cellOf = [&](const Vec3& p) {
    const int column = std::min(columns_ - 1, static_cast<int>((p.x - min_x_) / cell_m_));
    const int row = std::min(rows_ - 1, static_cast<int>((p.z - min_z_) / cell_m_));
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(columns_) +
           static_cast<std::size_t>(column);
  };
  // Counting sort by cell.
  cell_begin_.assign(static_cast<std::size_t>(columns_) * static_cast<std::size_t>(rows_) + 1, 0);
  for (const Vec3& p : positions) ++cell_begin_[cellOf(p) + 1];
  for (std::size_t c = 1; c < cell_begin_.size(); ++c) cell_begin_[c] += cell_begin_[c - 1];
  points_.resize(positions.size());
  x_.resize(positions.size());
  z_.resize(positions.size());
  std::vector<std::uint32_t> next(cell_begin_.begin(), cell_begin_.end() - 1);
  for (std::uint32_t i = 0; i < positions.size(); ++i) {
    const std::uint32_t slot = next[cellOf(positions[i])]++;
    points_[slot] = i;
    x_[slot] = positions[i].x;
    z_[slot] = positions[i].z;
  }
  usable_ = true;
}

void GroundGrid::gather(const Vec3& centre, double radius_m, std::size_t at_least,
                        std::vector<Hit>& out) const {
  if (!usable_) return;
  const double r2 = radius_m * radius_m;
  // The centre's cell (the nearest cell when it stands outside the grid).
  const auto clampTo = [](double cells, int count) {
    if (!(cells > 0.0)) return 0;  // also NaN
    return cells >= count - 1 ? count - 1 : static_cast<int>(cells);
  };
  const int cx = clampTo((centre.x - min_x_) / cell_m_, columns_);
  const int cz = clampTo((centre.z - min_z_) / cell_m_, rows_);
  const int last_ring = std::max({cx, columns_ - 1 - cx, cz, rows_ - 1 - cz});
  const std::size_t first = out.size();
  const auto visit = [&](int column, int row) {
    if (column < 0 || column >= columns_ || row < 0 || row >= rows_) return;
    const std::size_t c = static_cast<std::size_t>(row) * static_cast<std::size_t>(columns_) +
                          static_cast<std::size_t>(column);
    for (std::uint32_t k = cell_begin_[c]; k < cell_begin_[c + 1]; ++k) {
      const double dx = x_[k] - centre.x, dz = z_[k] - centre.z;
      const double d2 = dx * dx + dz * dz;
      if (d2 <= r2) out.emplace_back(d2, points_[k]);
    }
  };
  for (int ring = 0; ring <= last_ring; ++ring) {
    if (ring == 0) {
      visit(cx, cz);
    } else {
      for (int column = cx - ring; column <= cx + ring; ++column) {
        visit(column, cz - ring);
        visit(column, cz + ring);
      }
      for (int row = cz - ring + 1; row <= cz + ring - 1; ++row) {
        visit(cx - ring, row);
        visit(cx + ring, row);
      }
    }
    // Every position nearer than `covered` has been seen now: a cell beyond the ring is
    // more than ring cells away from the centre's (half a cell less, against rounding).
    const double covered = (ring - 0.5) * cell_m_;
    if (covered >= radius_m) return;
    if (at_least > 0 && covered > 0.0) {
      const double covered2 = covered * covered;
      const auto near = static_cast<std::size_t>(
          std::count_if(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                        [&](const Hit& h) { return h.first <= covered2; }));
      if (near >= at_least) return;
    }
  }
}

}  // namespace gazecast::service
