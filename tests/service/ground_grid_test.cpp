// GroundGrid (areas of interest): what it gathers against measuring every position.

#include "ground_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

namespace gazecast::service {
namespace {

double groundDistanceSquared(const Vec3& a, const Vec3& b) {
  return (a.x - b.x) * (a.x - b.x) + (a.z - b.z) * (a.z - b.z);
}

// What gather promises: hits within the radius, each once, with their true distance, and
// every position as near as the at_least-th nearest within the radius (all when at_least
// is 0 or more than there are).
void expectGathered(const std::vector<Vec3>& positions, const Vec3& centre, double radius,
                    std::size_t at_least) {
  const GroundGrid grid(positions);
  ASSERT_TRUE(grid.usable());
  std::vector<GroundGrid::Hit> hits;
  grid.gather(centre, radius, at_least, hits);
  std::set<std::uint32_t> seen;
  for (const auto& [d2, i] : hits) {
    ASSERT_LT(i, positions.size());
    EXPECT_TRUE(seen.insert(i).second) << "position " << i << " gathered twice";
    EXPECT_EQ(d2, groundDistanceSquared(positions[i], centre));
    EXPECT_LE(d2, radius * radius);
  }
  std::vector<double> within;
  for (const Vec3& p : positions) {
    const double d2 = groundDistanceSquared(p, centre);
    if (d2 <= radius * radius) within.push_back(d2);
  }
  std::sort(within.begin(), within.end());
  const double bound = at_least == 0 || at_least > within.size()
                           ? std::numeric_limits<double>::infinity()
                           : within[at_least - 1];
  for (std::uint32_t i = 0; i < positions.size(); ++i) {
    const double d2 = groundDistanceSquared(positions[i], centre);
    if (d2 <= radius * radius && d2 <= bound) {
      EXPECT_TRUE(seen.contains(i))
          << "position " << i << " at " << std::sqrt(d2) << " m was missed (centre " << centre.x
          << ", " << centre.z << ", radius " << radius << ", at least " << at_least << ")";
    }
  }
}

TEST(GroundGridTest, GathersWhatMeasuringEveryPositionWouldFind) {
  std::mt19937 random(15);
  std::uniform_real_distribution<double> in_square(-50.0, 50.0), anywhere(-80.0, 80.0);
  std::vector<Vec3> square(1000), line(300), clusters(500);
  for (Vec3& p : square) p = {in_square(random), 0.0, in_square(random)};
  for (std::size_t i = 0; i < line.size(); ++i) line[i] = {0.5 * static_cast<double>(i), 0, 3};
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    // Five tight clusters far apart, some positions repeated exactly.
    const double cx = 200.0 * static_cast<double>(i % 5);
    clusters[i] = {cx + in_square(random) * 0.01 * static_cast<double>(i % 3), 1.0, -cx};
  }
  for (const auto* positions : {&square, &line, &clusters}) {
    for (int trial = 0; trial < 60; ++trial) {
      const Vec3 centre{anywhere(random) * (trial % 4 == 0 ? 10.0 : 1.0), 0.0, anywhere(random)};
      for (const double radius : {0.7, 5.0, 30.0, 1e6}) {
        for (const std::size_t at_least : std::vector<std::size_t>{0, 1, 7, 50, 5000}) {
          expectGathered(*positions, centre, radius, at_least);
        }
      }
    }
  }
}

TEST(GroundGridTest, OnePositionAndEqualDistances) {
  expectGathered({{3, 0, 4}}, {0, 0, 0}, 10.0, 1);
  expectGathered({{3, 0, 4}}, {0, 0, 0}, 4.9, 0);
  // A ring of positions all 5 m from the centre: asked for one, it finds every one.
  std::vector<Vec3> ring;
  for (const auto& [x, z] : std::vector<std::pair<double, double>>{
           {5, 0}, {-5, 0}, {0, 5}, {0, -5}, {3, 4}, {-3, 4}, {3, -4}, {-4, -3}}) {
    ring.push_back({x, 0, z});
  }
  ring.push_back({40, 0, 40});
  const GroundGrid grid(ring);
  std::vector<GroundGrid::Hit> hits;
  grid.gather({0, 0, 0}, 100.0, 1, hits);
  std::size_t at_five = 0;
  for (const auto& hit : hits) at_five += hit.first == 25.0;
  EXPECT_EQ(at_five, 8U);
}

TEST(GroundGridTest, NotFinitePositionsLeaveItUnusable) {
  EXPECT_FALSE(GroundGrid({}).usable());
  EXPECT_FALSE(GroundGrid({{0, 0, 0}, {std::nan(""), 0, 1}}).usable());
  EXPECT_FALSE(GroundGrid({{0, 0, std::numeric_limits<double>::infinity()}}).usable());
  std::vector<GroundGrid::Hit> hits;
  GroundGrid({{0, 0, std::nan("")}}).gather({0, 0, 0}, 1.0, 1, hits);
  EXPECT_TRUE(hits.empty());
}

}  // namespace
}  // namespace gazecast::service
