#pragma once
// Where each character stands on the ground plane (x, z), bucketed once a tick in square
// cells, so that each of a thousand areas of interest finds its nearest characters by
// looking at a few cells around its centre instead of measuring every character.

#include "gazecast/world.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace gazecast::service {

class GroundGrid {
 public:
  /// (squared ground distance, index into the positions).
  using Hit = std::pair<double, std::uint32_t>;

  /// Cells of about four characters each. A position that is not finite leaves the grid
  /// unusable (usable() false): the caller measures every character instead.
  explicit GroundGrid(const std::vector<Vec3>& positions);
  bool usable() const { return usable_; }

  /// Appends to `out` positions within `radius_m` of `centre` on the ground: at least every
  /// one as near as the `at_least`-th nearest of them (all of them when there are fewer,
  /// or when `at_least` is 0), in no particular order.
  void gather(const Vec3& centre, double radius_m, std::size_t at_least,
              std::vector<Hit>& out) const;

 private:
  bool usable_ = false;
  double min_x_ = 0.0, min_z_ = 0.0, cell_m_ = 1.0;
  int columns_ = 0, rows_ = 0;
  std::vector<std::uint32_t> cell_begin_;  // cell c's points: points_[cell_begin_[c], [c + 1])
  std::vector<std::uint32_t> points_;      // position indices, by cell
  std::vector<double> x_, z_;              // their coordinates, in the same order
};

}  // namespace gazecast::service
