// ScriptPlayer: when each script step falls due, the one answer the simulator and the
// replay over gRPC share.

#include "script_player.hpp"

#include <gtest/gtest.h>

namespace gazecast {
namespace {

std::vector<ScriptStep> stepsAt(std::initializer_list<double> times) {
  std::vector<ScriptStep> steps;
  std::size_t index = 0;
  for (double t : times) {
    // Built in place: moving a temporary variant trips GCC 12's -Wmaybe-uninitialized.
    ScriptStep& step = steps.emplace_back();
    step.at_s = t;
    step.file_index = index++;
    step.command = cmd::RemoveCharacter{"x"};
  }
  return steps;
}

// A step applies before the first tick n with n / tick_hz >= at_s, within the epsilon, so
// 0.1 s at 60 Hz is tick 6 although 6 / 60.0 != 0.1.
TEST(ScriptPlayerTest, StepsFallDueBeforeTheFirstTickAtOrAfterTheirTime) {
  const auto steps = stepsAt({0.0, 0.1, 0.1, 0.5, 2.0});
  ScriptPlayer player(steps, 60.0);
  EXPECT_EQ(player.nextDueTick(), 0);
  EXPECT_EQ(player.dueBefore(0).size(), 1u);
  EXPECT_EQ(player.nextDueTick(), 6);
  EXPECT_TRUE(player.dueBefore(5).empty());
  const auto at6 = player.dueBefore(6);
  ASSERT_EQ(at6.size(), 2u);
  EXPECT_EQ(at6[0].file_index, 1u);
  EXPECT_EQ(player.nextDueTick(), 30);
  EXPECT_TRUE(player.dueBefore(6).empty());  // each step once
  EXPECT_EQ(player.dueBefore(1000).size(), 2u);
  EXPECT_FALSE(player.nextDueTick().has_value());
}

// nextDueTick and dueBefore agree for awkward rates and times.
TEST(ScriptPlayerTest, NextDueTickAgreesWithDueBefore) {
  for (double hz : {1.0, 7.0, 60.0, 144.0, 1000.0}) {
    const auto steps = stepsAt({0.0, 1.0 / 3.0, 0.7, 1.1, 2.5, 9.999});
    ScriptPlayer probe(steps, hz), player(steps, hz);
    for (std::int64_t tick = 0; probe.nextDueTick(); ++tick) {
      const auto due = probe.nextDueTick();
      if (!probe.dueBefore(tick).empty()) {
        EXPECT_EQ(*due, tick) << hz << " Hz";
        const auto next = player.nextDueTick();
        ASSERT_TRUE(next.has_value());
        EXPECT_EQ(*next, tick);
        EXPECT_FALSE(player.dueBefore(tick).empty());
      }
    }
  }
}

// A refused command, or a removal that found nothing, is worth a warning.
TEST(ScriptPlayerTest, RefusalsAreDescribed) {
  CommandResult ok;
  ok.value = SnapshotResult{0, 0};
  EXPECT_EQ(refusalOf(cmd::Snapshot::removing("ball"), ok), "no object \"ball\" to remove");
  ok.value = SnapshotResult{0, 1};
  EXPECT_FALSE(refusalOf(cmd::Snapshot::removing("ball"), ok).has_value());
  CommandResult refused;
  refused.status = Status::notFound("character 'x': not found");
  EXPECT_EQ(refusalOf(cmd::RemoveCharacter{"x"}, refused), "character 'x': not found");
}

}  // namespace
}  // namespace gazecast
