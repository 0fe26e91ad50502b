// World::save and World::restore: a restored world computes the same future, bit for bit;
// bytes that are not a saved world are refused with the reason.

#include "common/rng.hpp"
#include "lockstep.hpp"
#include "output.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "script_player.hpp"
#include "shipped_scenes.hpp"
#include "state/state_io.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <sstream>

namespace gazecast {
namespace {

Scene loadScene(const std::string& name) { return testing::loadShippedScene(name); }

// Steps a world through a scene's script, one tick per call, from the tick it is at (the
// steps due before the ticks it has computed count as played).
class ScenePlay {
 public:
  ScenePlay(const Scene& scene, World& world)
      : player_(scene.script, scene.world.tick_hz), world_(world) {
    if (world.nextTick() > 0) (void)player_.dueBefore(world.nextTick() - 1);
  }
  const StepResult& next() {
    for (const ScriptStep& step : player_.dueBefore(world_.nextTick())) {
      EXPECT_TRUE(world_.apply(step.command).status.ok());
    }
    return world_.step();
  }

 private:
  ScriptPlayer player_;
  World& world_;
};

std::string describe(const StepResult& r, const World& world) {
  std::ostringstream out;
  JsonLinesWriter(out, world.def().tick_hz).write(r);
  return out.str() + "state " + std::to_string(world.stateHash());
}

// Every shipped scene: run to a point in its script, save, restore into a new world, and
// step both in lockstep to the end: the same output and the same state every tick.
TEST(SaveRestoreTest, ARestoredWorldComputesTheSameFuture) {
  for (const char* name : {"monitor.json", "immediate.json", "catch.json", "controllers.json",
                           "columns.json", "local-and-location.json", "keep-head-still.json"}) {
    SCOPED_TRACE(name);
    const Scene scene = loadScene(name);
    World original(scene.world);
    ASSERT_FALSE(populateWorld(original, scene));
    ScenePlay play(scene, original);
    const auto split = static_cast<std::int64_t>(scene.duration_s * scene.world.tick_hz / 2);
    while (original.nextTick() < split) play.next();
    const std::string saved = original.save();
    auto restored = World::restore(saved);
    ASSERT_TRUE(std::holds_alternative<World>(restored)) << std::get<Status>(restored).message();
    World copy = std::get<World>(std::move(restored));
    EXPECT_EQ(copy.stateHash(), original.stateHash());
    EXPECT_EQ(copy.save(), saved);
    ScenePlay copy_play(scene, copy);  // the rest of the script, from where the original is
    const auto last = static_cast<std::int64_t>(scene.duration_s * scene.world.tick_hz);
    const auto ticks = [&](ScenePlay& p, World& w) -> testing::NextTick {
      return [&p, &w, last]() -> std::optional<std::string> {
        if (w.nextTick() > last) return std::nullopt;
        return describe(p.next(), w);
      };
    };
    EXPECT_TRUE(testing::inLockstep(ticks(play, original), ticks(copy_play, copy)));
    EXPECT_EQ(copy.end().events.size(), original.end().events.size());
  }
}

TEST(SaveRestoreTest, BytesThatAreNotASavedWorldAreRefused) {
  World world;
  CharacterDef def;
  def.id = "c";
  ASSERT_TRUE(testing::addCharacter(world, def).ok());
  for (int i = 0; i < 10; ++i) world.step();
  const std::string saved = world.save();
  const auto refused = [](const std::string& bytes) {
    auto r = World::restore(bytes);
    return std::holds_alternative<Status>(r) ? std::get<Status>(r).message() : std::string();
  };
  EXPECT_EQ(refused("GZCX"), "not a saved gazecast world");
  std::string other_version = saved;
  other_version[4] = 9;
  EXPECT_EQ(refused(other_version), "saved world format 9, this build reads 6");
  EXPECT_EQ(refused(saved.substr(0, saved.size() - 3)),
            "saved world is truncated or has trailing bytes");
  for (std::size_t at : {std::size_t{20}, saved.size() / 2, saved.size() - 9}) {
    std::string flipped = saved;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x40);
    EXPECT_EQ(refused(flipped), "saved world fails its checksum") << at;
  }
  EXPECT_EQ(refused(saved), "");
}

// Bytes with a valid checksum but a corrupt state (the request fuzzer's first find: a bool
// read as 153): every byte of a saved world's state set in turn to values no bool or enum
// holds, the checksum made right again. Each is refused or restores a world that steps;
// under the sanitizers nothing reads an impossible value.
TEST(SaveRestoreTest, ACorruptStateBehindAValidChecksumIsRefusedOrHarmless) {
  World world;
  CharacterDef def;
  def.id = "c";
  def.controllers = defaultControllers();
  ASSERT_TRUE(testing::addCharacter(world, def).ok());
  ASSERT_TRUE(testing::putObject(world, testing::sphereAt("ball", {0, 1.5, 5})).ok());
  ASSERT_TRUE(testing::submitMonitor(world, "c", testing::objectRequest("m", "ball")).status.ok());
  for (int i = 0; i < 30; ++i) world.step();  // a look under way, awareness, a monitor
  const std::string saved = world.save();
  constexpr std::size_t kHeader = 16, kChecksum = 8;
  int refused = 0, restored = 0;
  for (std::size_t at = kHeader; at < saved.size() - kChecksum; ++at) {
    for (const int value : {0x02, 0x99, 0xff}) {
      std::string corrupt = saved;
      corrupt[at] = static_cast<char>(value);
      const std::string_view payload(corrupt.data() + kHeader, saved.size() - kHeader - kChecksum);
      const std::uint64_t checksum = checksum64(payload);
      std::memcpy(corrupt.data() + saved.size() - kChecksum, &checksum, kChecksum);
      auto r = World::restore(corrupt);
      if (auto* w = std::get_if<World>(&r)) {
        ++restored;
        for (int i = 0; i < 3; ++i) w->step();
      } else {
        ++refused;
      }
    }
  }
  // Both happen: many bytes are free (positions, times), many are not (counts, bools, enums).
  EXPECT_GT(refused, 100);
  EXPECT_GT(restored, 100);
}

// The request fuzzer's third find: a restored generator state of all zeros, the one state
// xoshiro256 never leaves, made normal() loop for ever. It is refused, as is a spare
// deviate no normal() makes.
TEST(SaveRestoreTest, AGeneratorStateItCouldNeverReachIsRefused) {
  const auto loads = [](const std::uint64_t words[4], double spare) {
    StateWriter out;
    out.raw(words, 4 * sizeof(std::uint64_t));
    out.raw(&spare, sizeof spare);
    const bool has_spare = true;
    out.raw(&has_spare, sizeof has_spare);
    StateReader in(out.bytes());
    Rng rng(1, "x");
    rng.load(in);
    return in.ok();
  };
  const std::uint64_t zero[4] = {0, 0, 0, 0}, some[4] = {1, 0, 0, 0};
  EXPECT_FALSE(loads(zero, 0.5));
  EXPECT_TRUE(loads(some, 0.5));
  EXPECT_FALSE(loads(some, std::numeric_limits<double>::quiet_NaN()));
}

// The request fuzzer's fourth find: a restored clock far out of range made tick arithmetic
// overflow. A clock below zero or past 2^40 ticks is refused, as is a look that arrived
// after the world's present (the payload's clock follows the world's definition).
TEST(SaveRestoreTest, AClockOutOfRangeIsRefused) {
  World world;
  for (int i = 0; i < 5; ++i) world.step();
  const std::string saved = world.save();
  constexpr std::size_t kHeader = 16, kClockAt = kHeader + 32, kChecksum = 8;
  std::int64_t clock = 0;
  std::memcpy(&clock, saved.data() + kClockAt, sizeof clock);
  ASSERT_EQ(clock, 5);  // the layout this test relies on
  for (const std::int64_t bad : {std::int64_t{-1}, std::int64_t{1} << 41}) {
    std::string corrupt = saved;
    std::memcpy(corrupt.data() + kClockAt, &bad, sizeof bad);
    const std::string_view payload(corrupt.data() + kHeader, saved.size() - kHeader - kChecksum);
    const std::uint64_t checksum = checksum64(payload);
    std::memcpy(corrupt.data() + saved.size() - kChecksum, &checksum, kChecksum);
    auto r = World::restore(corrupt);
    ASSERT_TRUE(std::holds_alternative<Status>(r)) << bad;
    EXPECT_EQ(std::get<Status>(r).message(), "saved world is corrupt: its clock is out of range");
  }
}

// R19's awareness list keeps serials and the world's ids; a saved state carries both, and a
// restored list must name by each serial the object the ids say. Every "ball" of the bytes
// made "cube" in turn (the checksum made right): the one in the awareness list is refused
// for it, the object's own for making two objects of one id.
TEST(SaveRestoreTest, AnAwarenessListNamingAnotherObjectThanItsSerialIsRefused) {
  World world;
  CharacterDef def;
  def.id = "c";
  def.controllers = defaultControllers();
  def.aware_of = {"ball"};
  ASSERT_TRUE(testing::putObject(world, testing::sphereAt("ball", {0, 1.5, 5})).ok());
  ASSERT_TRUE(testing::putObject(world, testing::sphereAt("cube", {0, 1.5, -5})).ok());
  ASSERT_TRUE(testing::addCharacter(world, def).ok());
  world.step();
  ASSERT_EQ(world.awareness("c"), std::vector<std::string>{"ball"});
  const std::string saved = world.save();
  constexpr std::size_t kHeader = 16, kChecksum = 8;
  int refused_for_awareness = 0, refused_for_ids = 0;
  for (std::size_t at = saved.find("ball", kHeader); at != std::string::npos;
       at = saved.find("ball", at + 1)) {
    std::string corrupt = saved;
    corrupt.replace(at, 4, "cube");
    const std::string_view payload(corrupt.data() + kHeader, saved.size() - kHeader - kChecksum);
    const std::uint64_t checksum = checksum64(payload);
    std::memcpy(corrupt.data() + saved.size() - kChecksum, &checksum, kChecksum);
    auto r = World::restore(corrupt);
    if (const auto* status = std::get_if<Status>(&r)) {
      refused_for_awareness +=
          status->message().find("awareness names what is not in the world") != std::string::npos;
      refused_for_ids += status->message() == "saved world: two objects of one id";
    }
  }
  EXPECT_EQ(refused_for_awareness, 1);
  EXPECT_EQ(refused_for_ids, 1);  // the object itself renamed: two "cube"s
}

}  // namespace
}  // namespace gazecast
