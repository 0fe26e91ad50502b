// Property test: SerialMap answers like std::map under random inserts, erases (which shift
// probe runs back) and clears, with serials clustered so that probe runs wrap and collide.

#include "common/serial_map.hpp"

#include "common/rng.hpp"

#include <gtest/gtest.h>

#include <map>
#include <vector>

namespace gazecast {
namespace {

TEST(SerialMapTest, AnswersLikeAStdMapUnderRandomInsertsErasesAndClears) {
  Rng rng(7, "serial-map");
  SerialMap map;
  std::map<std::uint32_t, std::uint32_t> reference;
  for (int op = 0; op < 200000; ++op) {
    // Object serials from 0 and characters' with the person bit, few enough to collide.
    const auto serial =
        static_cast<std::uint32_t>(rng.index(300)) | (rng.bernoulli(0.3) ? 0x80000000u : 0u);
    const double what = rng.uniform(0.0, 1.0);
    if (what < 0.55) {
      const auto value = static_cast<std::uint32_t>(op);
      const auto [slot, added] = map.tryEmplace(serial, value);
      const auto [it, reference_added] = reference.try_emplace(serial, value);
      ASSERT_EQ(added, reference_added) << "op " << op;
      ASSERT_EQ(*slot, it->second) << "op " << op;
    } else if (what < 0.9999) {
      ASSERT_EQ(map.erase(serial), reference.erase(serial) == 1) << "op " << op;
    } else {
      map.clear();
      reference.clear();
    }
    ASSERT_EQ(map.size(), reference.size());
    const std::uint32_t probe = static_cast<std::uint32_t>(rng.index(300));
    const std::uint32_t* found = map.find(probe);
    const auto it = reference.find(probe);
    ASSERT_EQ(found != nullptr, it != reference.end()) << "op " << op;
    if (found != nullptr) {
      ASSERT_EQ(*found, it->second);
    }
  }
  std::vector<std::uint32_t> keys;
  for (const auto& [serial, value] : reference) keys.push_back(serial);
  EXPECT_EQ(map.sortedSerials(), keys);
}

TEST(SerialMapTest, TheEmptyMarkerIsNeverHeld) {
  SerialMap map;
  EXPECT_FALSE(map.insert(SerialMap::kEmpty));
  EXPECT_FALSE(map.contains(SerialMap::kEmpty));
  EXPECT_TRUE(map.insert(3));
  EXPECT_FALSE(map.contains(SerialMap::kEmpty));
  EXPECT_FALSE(map.erase(SerialMap::kEmpty));
  EXPECT_EQ(map.size(), 1u);
}

}  // namespace
}  // namespace gazecast
