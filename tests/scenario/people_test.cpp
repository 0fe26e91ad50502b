// Characters perceiving characters (R27 Characters perceive characters), target-dependent looks
// (R30) and traits (R32): statistics over long runs with fixed seeds, tolerances from the sample
// sizes.

#include "commands.hpp"
#include "looks.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace gazecast {
namespace {

using namespace gazecast::testing;

CharacterDef personAt(const std::string& id, Vec3 position, double heading_deg,
                      double interest = 0.5) {
  CharacterDef def;
  def.id = id;
  def.body.position_m = position;
  def.body.heading_deg = heading_deg;
  def.interest = interest;
  def.profile.p_look_around = 0.0;  // the others look ahead; only the watcher's looks count
  def.controllers = std::vector<ControllerSpec>{};
  return def;
}

// A watcher at the origin facing +Z that only looks around at what it is aware of.
CharacterDef watcherWith(const Profile& profile) {
  CharacterDef def;
  def.id = "watcher";
  def.profile = profile;
  def.profile.p_look_around = 1.0;
  def.profile.p_random_location = 0.0;
  def.controllers = std::vector<ControllerSpec>(1);  // interest only
  return def;
}

// The watcher and four people standing 6 m ahead, facing it, interests 0.2, 0.4, 0.6, 0.8.
World crowdWorld(const Profile& watcher, std::uint64_t seed) {
  World world(WorldDef{seed, 60.0});
  EXPECT_TRUE(addCharacter(world, watcherWith(watcher)).ok());
  const std::array<double, 4> x = {-3.0, -1.0, 1.0, 3.0};
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_TRUE(addCharacter(world, personAt(numbered("p", i), {x[i], 0, 6}, 180,
                                             0.2 * static_cast<double>(i + 1)))
                    .ok());
  }
  return world;
}

std::vector<LookRecord> watcherLooks(World& world, int ticks) {
  std::vector<Frame> frames;
  frames.reserve(static_cast<std::size_t>(ticks));
  for (int i = 0; i < ticks; ++i) frames.push_back(world.step().frames[0]);
  std::vector<LookRecord> looks = collectLooks(frames);
  if (!looks.empty() && !looks.back().complete) looks.pop_back();
  return looks;
}

bool atPerson(const LookRecord& look) {
  return look.first.has_focus && look.first.focus_kind == TargetKind::kCharacter;
}

struct Sample {
  double mean = 0.0, se = 0.0;
  std::size_t n = 0;
};
// The mean length (s, shift included) of the looks at people, and its standard error.
Sample lookLengthAtPeople(const std::vector<LookRecord>& looks) {
  std::vector<double> lengths;
  for (const auto& l : looks) {
    if (atPerson(l)) lengths.push_back(l.total_ticks / 60.0);
  }
  Sample s;
  s.n = lengths.size();
  for (double v : lengths) s.mean += v;
  s.mean /= static_cast<double>(s.n);
  double ss = 0.0;
  for (double v : lengths) ss += (v - s.mean) * (v - s.mean);
  s.se = std::sqrt(ss / static_cast<double>(s.n - 1) / static_cast<double>(s.n));
  return s;
}

// R27 with R7: other characters join the awareness list through the interest controller
// and undirected attention picks each in proportion to its interest (chi-square over the
// looks of a 20-minute run).
TEST(PerceiveCharactersTest, UndirectedAttentionPicksPeopleByInterest) {
  World world = crowdWorld(Profile{}, 11);
  const auto looks = watcherLooks(world, 20 * 60 * 60);
  std::map<std::string, int> counts;
  int total = 0;
  for (const auto& l : looks) {
    if (!atPerson(l)) continue;
    EXPECT_EQ(l.first.source, Source::kUndirected);
    EXPECT_EQ(l.first.focus_part, CharacterPart::kEyes);  // a person is looked in the eyes
    ++counts[l.first.focus_character];
    ++total;
  }
  ASSERT_GT(total, 400);
  double chi2 = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const double expected = total * (0.2 * static_cast<double>(i + 1)) / 2.0;
    const double observed = counts[numbered("p", i)];
    chi2 += (observed - expected) * (observed - expected) / expected;
  }
  EXPECT_LT(chi2, 16.266) << total << " looks";  // 3 degrees of freedom, alpha = 0.001
  RecordProperty("looks_at_people", total);
  RecordProperty("chi_square", std::to_string(chi2));
  EXPECT_EQ(world.awareness("watcher").size(), 4u);
}

// R27 with R18: a character running at the watcher is captured by its moving controller
// once the time to contact between the two bodies falls under imminent_ttc_s, and looked at
// by an immediate request of that controller.
TEST(PerceiveCharactersTest, AMovingControllerCapturesARunner) {
  World world(WorldDef{4, 60.0});
  CharacterDef watcher;
  watcher.id = "watcher";
  watcher.profile.p_monitor_peripheral = 0.0;  // awareness only, until it is imminent
  watcher.profile.perception_hz = 0.0;         // R18 to the tick: perceiving every tick (R41)
  ASSERT_TRUE(addCharacter(world, watcher).ok());
  CharacterDef runner = personAt("runner", {0, 0, 12}, 180);
  runner.body.velocity_m_s = Vec3(0, 0, -4);
  ASSERT_TRUE(addCharacter(world, runner).ok());
  std::int64_t accepted_tick = -1;
  std::string request;
  for (int i = 0; i < 120 && accepted_tick < 0; ++i) {
    const StepResult& r = world.step();
    for (const Event& e : r.events) {
      if (e.character == "watcher" && e.requester == "moving" && e.kind == EventKind::kAccepted) {
        accepted_tick = r.tick;
        request = e.request;
      }
    }
  }
  // R18 Time to contact: from the watcher's body (a vertical segment) to the runner's body surface,
  // 0.3 m from its centre, closing at 4 m/s.
  const auto ttc = [](std::int64_t tick) {
    return (12.0 - 4.0 * static_cast<double>(tick) / 60.0 - 0.3) / 4.0;
  };
  ASSERT_GE(accepted_tick, 1);
  EXPECT_LT(ttc(accepted_tick), 1.5);
  EXPECT_GE(ttc(accepted_tick - 1), 1.5);
  EXPECT_EQ(request.rfind("moving:runner:immediate:", 0), 0u) << request;
  const StepResult& next = world.step();
  EXPECT_EQ(next.frames[0].focus_character, "runner");
  EXPECT_EQ(next.frames[0].source, Source::kPeripheral);
  const auto aware = world.awareness("watcher");
  EXPECT_NE(std::find(aware.begin(), aware.end(), "runner"), aware.end());
}

// R27 Characters perceive characters: a character never perceives itself, and one that leaves the
// world leaves the others' awareness lists.
TEST(PerceiveCharactersTest, ACharacterThatLeavesLeavesAwareness) {
  World world = crowdWorld(Profile{}, 2);
  for (int i = 0; i < 120; ++i) world.step();
  auto aware = world.awareness("watcher");
  EXPECT_EQ(aware.size(), 4u);
  EXPECT_EQ(std::find(aware.begin(), aware.end(), "watcher"), aware.end());
  ASSERT_TRUE(world.apply(cmd::RemoveCharacter{"p2"}).status.ok());
  const StepResult& r = world.step();
  bool left = false;
  for (const auto& change : r.awareness) {
    left = left || (change.character == "watcher" && change.object == "p2" && !change.aware);
  }
  EXPECT_TRUE(left);
  aware = world.awareness("watcher");
  EXPECT_EQ(std::find(aware.begin(), aware.end(), "p2"), aware.end());
}

// The paper preset perceives no characters (R27 off): nobody joins its awareness.
TEST(PerceiveCharactersTest, ThePaperPresetDoesNotPerceiveCharacters) {
  World world = crowdWorld(*presetProfile("paper"), 2);
  for (int i = 0; i < 600; ++i) world.step();
  EXPECT_TRUE(world.awareness("watcher").empty());
}

// R30 Target-dependent looks: the first matching rule decides. Looks at p0 (an id rule) are all
// gazes three times as long as R10's; at the other people (the character rule) all glances.
TEST(LookRulesTest, TheFirstMatchingRuleSetsGlanceAndLength) {
  Profile watcher;
  watcher.look_rules = {LookRule{LookRule::Match::kId, "p0", 0.0, 3.0},
                        LookRule{LookRule::Match::kCharacter, "", 1.0, 1.0}};
  World world = crowdWorld(watcher, 5);
  const auto looks = watcherLooks(world, 10 * 60 * 60);
  std::vector<double> p0_fixating;
  std::size_t others = 0;
  for (const auto& l : looks) {
    if (!atPerson(l)) continue;
    if (l.first.focus_character == "p0") {
      EXPECT_EQ(l.first.look, LookClass::kGaze);
      p0_fixating.push_back(l.fixating_ticks / 60.0);
    } else {
      EXPECT_EQ(l.first.look, LookClass::kGlance);
      ++others;
    }
  }
  ASSERT_GT(p0_fixating.size(), 20u);
  ASSERT_GT(others, 100u);
  double mean = 0.0;
  for (double v : p0_fixating) mean += v;
  mean /= static_cast<double>(p0_fixating.size());
  // Gaze lengths: log-normal, mean 1.8 s and sd 0.8 s, scaled by 3.
  const double se = 3.0 * 0.8 / std::sqrt(static_cast<double>(p0_fixating.size()));
  EXPECT_NEAR(mean, 3.0 * 1.8, 4.0 * se);
}

// R30 Target-dependent looks: a tag rule matches objects and characters carrying the tag.
TEST(LookRulesTest, ATagRuleMatchesTaggedPeople) {
  Profile watcher;
  watcher.look_rules = {LookRule{LookRule::Match::kTag, "guide", 1.0, 1.0}};
  World world(WorldDef{8, 60.0});
  ASSERT_TRUE(addCharacter(world, watcherWith(watcher)).ok());
  CharacterDef guide = personAt("guide", {-1, 0, 5}, 180);
  guide.tags = {{"guide", 1.0}};
  ASSERT_TRUE(addCharacter(world, guide).ok());
  ASSERT_TRUE(addCharacter(world, personAt("tourist", {1, 0, 5}, 180)).ok());
  std::size_t guide_looks = 0, tourist_gazes = 0;
  for (const auto& l : watcherLooks(world, 5 * 60 * 60)) {
    if (!atPerson(l)) continue;
    if (l.first.focus_character == "guide") {
      EXPECT_EQ(l.first.look, LookClass::kGlance);
      ++guide_looks;
    } else {
      tourist_gazes += l.first.look == LookClass::kGaze;
    }
  }
  EXPECT_GT(guide_looks, 50u);
  EXPECT_GT(tourist_gazes, 10u);  // R10's own probabilities still apply to the others
}

// R32 acceptance: a shy character glances at >= 95 % of the people it looks at.
TEST(TraitsTest, AShyCharacterGlancesAtPeople) {
  Profile shy;
  ASSERT_FALSE(applyProfileChange(
      shy, {Traits{std::nullopt, 1.0, std::nullopt, std::nullopt}, {}, std::nullopt}));
  World world = crowdWorld(shy, 3);
  std::size_t at_people = 0, glances = 0;
  for (const auto& l : watcherLooks(world, 10 * 60 * 60)) {
    if (!atPerson(l)) continue;
    ++at_people;
    glances += l.first.look == LookClass::kGlance;
  }
  ASSERT_GT(at_people, 200u);
  EXPECT_GE(fraction(glances, at_people), 0.95) << glances << " of " << at_people;
  RecordProperty("glances_at_people", std::to_string(glances) + " of " + std::to_string(at_people));
}

// R32 acceptance: shyness shortens the looks at people and sociability lengthens them, the
// means more than 4 standard errors apart.
TEST(TraitsTest, TraitsMoveTheLookLengthAtPeople) {
  const auto lengthWith = [](Traits traits, std::uint64_t seed) {
    Profile p;
    EXPECT_FALSE(applyProfileChange(p, {traits, {}, std::nullopt}));
    World world = crowdWorld(p, seed);
    return lookLengthAtPeople(watcherLooks(world, 10 * 60 * 60));
  };
  const Sample bold = lengthWith(Traits{std::nullopt, 0.1, std::nullopt, std::nullopt}, 21);
  const Sample shy = lengthWith(Traits{std::nullopt, 0.9, std::nullopt, std::nullopt}, 22);
  EXPECT_GT(bold.mean - shy.mean, 4.0 * std::hypot(bold.se, shy.se))
      << bold.mean << " vs " << shy.mean;
  RecordProperty("shyness_mean_s", std::to_string(bold.mean) + " vs " + std::to_string(shy.mean));
  const Sample aloof = lengthWith(Traits{std::nullopt, std::nullopt, std::nullopt, 0.1}, 23);
  const Sample sociable = lengthWith(Traits{std::nullopt, std::nullopt, std::nullopt, 0.9}, 24);
  EXPECT_GT(sociable.mean - aloof.mean, 4.0 * std::hypot(sociable.se, aloof.se))
      << sociable.mean << " vs " << aloof.mean;
  RecordProperty("sociability_mean_s",
                 std::to_string(aloof.mean) + " vs " + std::to_string(sociable.mean));
}

// R32 Personality traits: a parameter given beside the traits wins over the trait's value.
TEST(TraitsTest, AnExplicitParameterWinsOverItsTrait) {
  Profile p;
  ASSERT_FALSE(applyProfileChange(
      p, {Traits{1.0, std::nullopt, 1.0, std::nullopt}, {{"p_look_around", 0.3}}, std::nullopt}));
  EXPECT_EQ(p.p_look_around, 0.3);              // given
  EXPECT_DOUBLE_EQ(p.p_random_location, 0.05);  // curiosity 1
  EXPECT_EQ(p.perception_range_m, 45.0);        // alertness 1
  EXPECT_EQ(p.traits.curiosity, 1.0);
  Profile unchanged = p;
  EXPECT_TRUE(applyProfileChange(
      p, {Traits{1.5, std::nullopt, std::nullopt, std::nullopt}, {}, std::nullopt}));
  EXPECT_EQ(p.p_look_around, unchanged.p_look_around);
}

}  // namespace
}  // namespace gazecast
