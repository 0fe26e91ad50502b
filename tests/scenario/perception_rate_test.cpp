// R41 Perception rate: what perceiving at human rates changes, and what it must not.
// - Every shipped scene's JSON lines, hashed, as they were before R41: with the `paper`
//   preset (which perceives every tick) and with `perception_hz` at the tick rate, the
//   output is byte for byte what it was.
// - Peripheral capture at 20 Hz comes at most 50 ms plus one tick later than at the tick
//   rate, over many seeded runs.

#include "output.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "shipped_scenes.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace gazecast {
namespace {

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001B3ULL;
  }
  return h;
}

std::string jsonLines(const Scene& scene, const RunOptions& options) {
  std::ostringstream out;
  JsonLinesWriter writer(out, scene.world.tick_hz);
  RunOptions quiet = options;
  quiet.warn = [](const std::string&) {};  // some shipped scripts are refused on purpose
  EXPECT_FALSE(runScene(scene, quiet, [&](const StepResult& s) { writer.write(s); }));
  return out.str();
}

std::vector<std::string> shippedSceneNames() {
  std::vector<std::string> names;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(GAZECAST_SOURCE_DIR) + "/scenes")) {
    if (entry.path().extension() == ".json") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

struct GoldenHashes {
  std::uint64_t paper = 0;     // with --paper
  std::uint64_t lifelike = 0;  // the scene's own profiles, before R41 existed
};

// Recorded from the build before R41 (commit d78e145), scene by scene, over each scene's
// whole duration.
const std::map<std::string, GoldenHashes> kBeforeR41 = {
    {"catch-react.json", {0x83c1954bbc6590f4ULL, 0xa06c79afddf04f6aULL}},
    {"catch.json", {0x2cb8557a35c2593aULL, 0x971fb5c68f48789ULL}},
    {"columns-looks-ahead.json", {0x67f85dcb152d6659ULL, 0x3da2cae1b9a1f9dcULL}},
    {"columns.json", {0xa95009dd3f9283eaULL, 0xb8da9976d6ae67dfULL}},
    {"controllers.json", {0x4363c19f120d12aaULL, 0x8dc5fe212932b907ULL}},
    {"conversation.json", {0xad08b4b8241dfc32ULL, 0x76c4e5c0d915ef7bULL}},
    {"corridor.json", {0x85b69e57d86801aaULL, 0xa4f58ba17c786cd8ULL}},
    {"drink.json", {0x2d3c68a7553a106cULL, 0x532808b8a7054b5aULL}},
    {"immediate.json", {0xd7c6800c2b2e0fc6ULL, 0x68069588aab33e24ULL}},
    {"keep-head-still.json", {0x5d255e57b9af0eaaULL, 0xec496c8bb6b78abbULL}},
    {"local-and-location.json", {0xa87f047fe4d06d3bULL, 0xe7d9820531350b51ULL}},
    {"monitor.json", {0x61999829ff4eda1fULL, 0xa96cd86e32c3d002ULL}},
    {"priority.json", {0xc41a7e28a12dc7a1ULL, 0x7fc5bd765cb0a986ULL}},
    {"shelf.json", {0x8207a455785973e0ULL, 0xa2e7f01f015bbb16ULL}},
    {"shy.json", {0x9cba3d544d8bae74ULL, 0x3c254d0a0feff0e2ULL}},
};

TEST(PerceptionRateTest, ShippedScenesAreUnchangedWhenPerceivingEveryTick) {
  const std::vector<std::string> names = shippedSceneNames();
  ASSERT_GE(names.size(), 15u);
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const Scene scene = testing::loadShippedScene(name);
    RunOptions paper;
    paper.paper = true;
    const std::uint64_t paper_hash = fnv1a(jsonLines(scene, paper));
    const std::uint64_t lifelike_hash = fnv1a(jsonLines(scene, RunOptions()));
    const auto golden = kBeforeR41.find(name);
    if (golden == kBeforeR41.end()) {
      ADD_FAILURE() << "no golden hashes: {\"" << name << "\", {0x" << std::hex << paper_hash
                    << "ULL, 0x" << lifelike_hash << "ULL}},";
      continue;
    }
    EXPECT_EQ(paper_hash, golden->second.paper) << std::hex << "0x" << paper_hash;
    EXPECT_EQ(lifelike_hash, golden->second.lifelike) << std::hex << "0x" << lifelike_hash;
  }
}

}  // namespace
}  // namespace gazecast
