// The designer parameters: canonical names, defaults, presets and validation.

#include "gazecast/profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace gazecast {
namespace {

TEST(ProfileTest, DefaultsMatchTheDesignTable) {
  const Profile p;
  EXPECT_EQ(p.glance_mean_s, 0.35);
  EXPECT_EQ(p.gaze_sd_s, 0.8);
  EXPECT_EQ(p.max_object_tries, 15);
  EXPECT_EQ(p.preferred_pitch_deg, -10);
  EXPECT_EQ(p.head_speed_deg_s, 180);
  EXPECT_EQ(p.peripheral_monitor_interval_s, 3);
  // The table, two extensions, R20-R25's thirteen, R28's tolerance, R41's rate and R38's two
  // (docs/model.md).
  EXPECT_EQ(p.coordinated_shifts, 1);
  EXPECT_EQ(p.perception_hz, 20);         // R41 Perception rate
  EXPECT_EQ(p.tracking_timeout_s, 0.25);  // R38 Eye-tracking handover
  EXPECT_EQ(p.handover_s, 0.15);
  EXPECT_EQ(profileParameters().size(), 53u);
  EXPECT_EQ(p.blink_rate_per_min, 17);
  EXPECT_EQ(p.blink_duration_s, 0.2);
  EXPECT_EQ(p.gaze_evoked_blink_deg, 30);
  EXPECT_EQ(p.p_gaze_evoked_blink, 0.9);
  EXPECT_EQ(p.lid_pitch_follow, 0.01);
  EXPECT_EQ(p.blinks_occlude, 0);
  EXPECT_EQ(p.microsaccade_rate_hz, 1.5);
  EXPECT_EQ(p.refixation_range_deg, 4);
  EXPECT_EQ(p.head_alignment, 0.4);
  EXPECT_EQ(p.eye_margin_deg, 10);
  EXPECT_EQ(p.pursuit_max_deg_s, 100);
  for (const auto& info : profileParameters()) {
    EXPECT_EQ(findParameter(info.name), &info);
    const double v = p.*(info.field);
    EXPECT_GE(v, info.min_value) << info.name;
    EXPECT_LE(v, info.max_value) << info.name;
  }
}

TEST(ProfileTest, PresetsFollowTheFigures) {
  const auto around = presetProfile("looks-around");
  ASSERT_TRUE(around);
  EXPECT_EQ(around->p_look_around, 0.8);
  EXPECT_EQ(around->preferred_pitch_deg, -3);
  EXPECT_EQ(around->p_keep_preferred_pitch, 0.5);
  EXPECT_EQ(around->p_glance_far, 0.5);
  EXPECT_EQ(around->gaze_mean_s, Profile{}.gaze_mean_s);
  const auto ahead = presetProfile("looks-ahead");
  ASSERT_TRUE(ahead);
  EXPECT_EQ(ahead->p_look_around, 0.15);
  EXPECT_EQ(ahead->preferred_pitch_deg, -20);
  EXPECT_EQ(ahead->p_keep_preferred_pitch, 0.9);
  EXPECT_EQ(ahead->p_glance_far, 0.9);
  EXPECT_FALSE(presetProfile("looks-sideways"));
}

// The paper preset switches every lifelike rule off and nothing else; over another preset
// it keeps that preset's choices.
TEST(ProfileTest, ThePaperPresetSwitchesTheLifelikeRulesOff) {
  const auto paper = presetProfile("paper");
  ASSERT_TRUE(paper);
  EXPECT_EQ(paper->blink_rate_per_min, 0);
  EXPECT_EQ(paper->p_gaze_evoked_blink, 0);
  EXPECT_EQ(paper->lid_pitch_follow, 0);
  EXPECT_EQ(paper->microsaccade_rate_hz, 0);
  EXPECT_EQ(paper->refixation_range_deg, 0);
  EXPECT_EQ(paper->head_alignment, 1);
  EXPECT_EQ(paper->drop_passed_objects, 0);
  EXPECT_EQ(paper->coordinated_shifts, 0);
  EXPECT_EQ(paper->perception_hz, 0);  // R41: the paper's characters perceive every tick
  EXPECT_EQ(paper->gaze_mean_s, Profile{}.gaze_mean_s);
  Profile around = *presetProfile("looks-around");
  ASSERT_TRUE(overlayPreset(around, "paper"));
  EXPECT_EQ(around.p_look_around, 0.8);
  EXPECT_EQ(around.blink_rate_per_min, 0);
  EXPECT_FALSE(overlayPreset(around, "no-such-preset"));
}

TEST(ProfileTest, RefusesUnknownAndOutOfRangeNamingTheParameter) {
  Profile p;
  const Profile before = p;
  auto e = setParameter(p, "p_look_arond", 0.5);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("p_look_arond"), std::string::npos);
  e = setParameter(p, "p_look_around", 1.5);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("p_look_around"), std::string::npos);
  e = setParameter(p, "gaze_mean_s", std::nan(""));
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("gaze_mean_s"), std::string::npos);
  EXPECT_TRUE(setParameter(p, "max_object_tries", 2.5));
  EXPECT_TRUE(setParameter(p, "random_pitch_min_deg", 30));  // above random_pitch_max_deg
  EXPECT_EQ(std::memcmp(&p, &before, sizeof p), 0);
  EXPECT_FALSE(setParameter(p, "p_look_around", 0.9));
  EXPECT_EQ(p.p_look_around, 0.9);
}

}  // namespace
}  // namespace gazecast
