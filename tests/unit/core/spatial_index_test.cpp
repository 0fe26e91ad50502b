// Property test: the grid index answers every query exactly as the brute-force reference,
// on random worlds (negative coordinates, large and small shapes, occluders).

#include "perception/spatial_index.hpp"
#include "commands.hpp"

#include "common/rng.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace gazecast {
namespace {

std::vector<ObjectState> randomWorld(Rng& rng, int count) {
  std::vector<ObjectState> objects;
  for (int i = 0; i < count; ++i) {
    ObjectState o;
    o.id = testing::numbered("o", static_cast<std::size_t>(i));
    o.position_m = {rng.uniform(-70, 70), rng.uniform(0, 4), rng.uniform(-70, 70)};
    const bool large = rng.bernoulli(0.05);
    if (rng.bernoulli(0.5)) {
      o.shape = Sphere{large ? rng.uniform(2, 9) : rng.uniform(0.05, 1)};
    } else {
      o.shape = Box{{large ? rng.uniform(2, 9) : rng.uniform(0.05, 1), rng.uniform(0.1, 2),
                     rng.uniform(0.05, 1)}};
    }
    o.occluder = rng.bernoulli(0.3);
    objects.push_back(o);
  }
  return objects;
}

// A query's results as a set, in ascending order (the grid's come in cell order, repeated
// when two cells share a slot; the brute force's ascending).
std::vector<std::uint32_t> ascending(std::vector<std::uint32_t> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

Vec3 randomPoint(Rng& rng) {
  return {rng.uniform(-80, 80), rng.uniform(0, 3), rng.uniform(-80, 80)};
}

TEST(SpatialIndexTest, GridAgreesWithBruteForceOnRandomWorlds) {
  Rng rng(7, "spatial-index-property");
  int non_empty = 0, blocked = 0, with_people = 0;
  for (int world = 0; world < 20; ++world) {
    const auto objects = randomWorld(rng, 50 + static_cast<int>(rng.index(400)));
    auto grid = makeSpatialIndex(SpatialIndexKind::kGrid);
    auto brute = makeSpatialIndex(SpatialIndexKind::kBruteForce);
    auto grid_occ = makeSpatialIndex(SpatialIndexKind::kGrid);
    auto brute_occ = makeSpatialIndex(SpatialIndexKind::kBruteForce);
    grid->rebuild(objects, false);
    brute->rebuild(objects, false);
    // R27: stand-ins of characters in a layer of their own, rebuilt apart from the objects'.
    const auto people = randomWorld(rng, static_cast<int>(rng.index(200)));
    grid->rebuildPeople(people);
    brute->rebuildPeople(people);
    grid_occ->rebuild(objects, true);
    brute_occ->rebuild(objects, true);
    for (int q = 0; q < 200; ++q) {
      std::vector<std::uint32_t> a, b;
      const DiskQuery disk{randomPoint(rng), rng.uniform(0, 40),
                           rng.bernoulli(0.5) ? static_cast<int>(rng.index(kSweepPhases)) : -1};
      const Layers layers = rng.bernoulli(0.5) ? Layers::kObjectsAndPeople : Layers::kObjects;
      grid->query(disk, layers, a);
      brute->query(disk, layers, b);
      ASSERT_EQ(ascending(a), ascending(b)) << "disk query " << q << " in world " << world;
      non_empty += !a.empty();
      with_people +=
          std::any_of(a.begin(), a.end(), [](std::uint32_t i) { return (i & kPersonBit) != 0; });

      a.clear();
      b.clear();
      const double heading = rng.uniform(-3.2, 3.2);
      const CorridorQuery corridor{randomPoint(rng), Vec3(std::sin(heading), 0, std::cos(heading)),
                                   rng.uniform(0, 30), rng.uniform(0, 3)};
      grid->query(corridor, layers, a);
      brute->query(corridor, layers, b);
      ASSERT_EQ(ascending(a), ascending(b)) << "corridor query " << q << " in world " << world;

      const Vec3 from = randomPoint(rng), to = randomPoint(rng);
      const ObjectState* target = &objects[rng.index(objects.size())];
      const bool g = grid_occ->segmentBlocked(from, to, target);
      ASSERT_EQ(g, brute_occ->segmentBlocked(from, to, target)) << "segment " << q;
      blocked += g;
    }
  }
  // The queries exercised both outcomes, so agreement means something.
  EXPECT_GT(non_empty, 1000);
  EXPECT_GT(with_people, 200);  // the people's layer answered too
  EXPECT_GT(blocked, 200);
  EXPECT_LT(blocked, 3800);
}

// Segments and queries across the whole world (coordinates reach 1e6 m) answer as the brute
// force does, and at once: a world-spanning segment's box holds some 6e10 cells, which the
// grid once walked one by one, stalling a world for hours (found by the request fuzzer: an
// object sent at 6.5 km/s). Unfixed, this test runs into ctest's timeout.
TEST(SpatialIndexTest, WorldSpanningSegmentsAndQueriesAreAnsweredLikeTheBruteForce) {
  Rng rng(11, "spatial-index-far");
  auto objects = randomWorld(rng, 300);
  objects[0].position_m = {-9e5, 1, 9e5};  // one far away, so the grid's cells spread out
  objects[0].occluder = true;
  auto grid = makeSpatialIndex(SpatialIndexKind::kGrid);
  auto brute = makeSpatialIndex(SpatialIndexKind::kBruteForce);
  grid->rebuild(objects, true);
  brute->rebuild(objects, true);
  const double far = kMaxCoordinateM;
  int blocked = 0;
  for (int q = 0; q < 50; ++q) {
    const Vec3 from = q % 2 == 0 ? Vec3(-far, 1.6, -far) : randomPoint(rng);
    const Vec3 to = {rng.uniform(-far, far), rng.uniform(0, 3), rng.uniform(-far, far)};
    const bool g = grid->segmentBlocked(from, to, nullptr);
    ASSERT_EQ(g, brute->segmentBlocked(from, to, nullptr)) << "segment " << q;
    blocked += g;
    std::vector<std::uint32_t> a, b;
    const DiskQuery disk{from, 3e4, -1};  // the threat radius of an object at 1e4 m/s
    grid->query(disk, Layers::kObjects, a);
    brute->query(disk, Layers::kObjects, b);
    ASSERT_EQ(ascending(a), b) << "disk query " << q;
  }
  EXPECT_GT(blocked, 0);  // from inside the crowd, some far segments cross an occluder
}

}  // namespace
}  // namespace gazecast
