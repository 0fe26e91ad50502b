// World::save and World::restore: a restored world computes the same future, bit for bit;
// bytes that are not a saved world are refused with the reason.

#include "lockstep.hpp"
#include "output.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "script_player.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace gazecast {
namespace {

Scene loadScene(const std::string& name) {
  auto loaded = loadSceneFile(std::string(GAZECAST_SOURCE_DIR) + "/scenes/" + name);
  EXPECT_TRUE(std::holds_alternative<Scene>(loaded));
  return std::get<Scene>(std::move(loaded));
}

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
  EXPECT_EQ(refused(other_version), "saved world format 9, this build reads 1");
  EXPECT_EQ(refused(saved.substr(0, saved.size() - 3)),
            "saved world is truncated or has trailing bytes");
  for (std::size_t at : {std::size_t{20}, saved.size() / 2, saved.size() - 9}) {
    std::string flipped = saved;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x40);
    EXPECT_EQ(refused(flipped), "saved world fails its checksum") << at;
  }
  EXPECT_EQ(refused(saved), "");
}

}  // namespace
}  // namespace gazecast
