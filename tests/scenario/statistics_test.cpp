// Statistical tests of the model's random choices, with fixed seeds and tolerances derived
// from the sample size (binomial standard errors, chi-square and Kolmogorov-Smirnov
// critical values at alpha = 0.001).

#include "common/geometry.hpp"
#include "gazecast/world.hpp"
#include "looks.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace gazecast {
namespace {

using namespace gazecast::testing;  // NOLINT: the test helpers

using testing::collectLooks;
using testing::fraction;
using testing::LookRecord;
using testing::proportionTolerance;

constexpr double kDt = 1.0 / 60.0;

// Runs one character standing at the origin facing +Z among `objects`, aware of all of
// them, and returns its complete looks.
std::vector<LookRecord> runLooks(const Profile& profile, const std::vector<ObjectState>& objects,
                                 int ticks, std::uint64_t seed = 2024) {
  World world({seed, 60.0});
  CharacterDef def;
  def.id = "subject";
  def.profile = profile;
  for (const auto& o : objects) {
    EXPECT_TRUE(putObject(world, o).ok());
    def.aware_of.push_back(o.id);
  }
  EXPECT_TRUE(addCharacter(world, def).ok());
  std::vector<Frame> frames;
  frames.reserve(static_cast<std::size_t>(ticks));
  for (int i = 0; i < ticks; ++i) frames.push_back(world.step().frames.at(0));
  auto looks = collectLooks(frames);
  if (!looks.empty()) looks.pop_back();  // the run's end cuts the last look
  return looks;
}

Profile quickLooks(Profile p) {
  p.glance_mean_s = p.gaze_mean_s = 0.05;
  p.glance_sd_s = p.gaze_sd_s = 0.01;
  return p;
}

Vec3 eyes() { return Vec3(0.0, BodyPose{}.eye_height_m, 0.0); }

double normalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

double logNormalCdf(double x, double mean, double sd) {
  const double sigma2 = std::log1p(sd * sd / (mean * mean));
  const double mu = std::log(mean) - 0.5 * sigma2;
  return normalCdf((std::log(x) - mu) / std::sqrt(sigma2));
}

// R7 Looking around: each object is chosen with frequency proportional to its interest.
TEST(StatisticsTest, UndirectedObjectChoiceIsProportionalToInterest) {
  Profile p = quickLooks(Profile{});
  p.p_look_around = 1.0;
  p.p_random_location = 0.0;
  p.max_object_tries = 1000;  // random-direction fallback after refusals becomes negligible
  const std::vector<double> interest = {0.1, 0.3, 0.5, 0.7, 0.9};
  std::vector<ObjectState> objects;
  for (std::size_t i = 0; i < interest.size(); ++i) {
    objects.push_back(testing::sphereAt(
        numbered("o", i), {-4.0 + 2.0 * static_cast<double>(i), 1.6, 8.0}, 0.2, interest[i]));
  }
  const auto looks = runLooks(p, objects, 60 * 60 * 10);
  std::map<std::string, int> counts;
  int total = 0;
  for (const auto& look : looks) {
    ASSERT_EQ(look.first.focus_kind, TargetKind::kObject);
    ++counts[look.first.focus_object];
    ++total;
  }
  ASSERT_GT(total, 2000);
  double interest_sum = 0.0;
  for (double v : interest) interest_sum += v;
  double chi2 = 0.0;
  for (std::size_t i = 0; i < interest.size(); ++i) {
    const double expected = total * interest[i] / interest_sum;
    const double observed = counts[numbered("o", i)];
    chi2 += (observed - expected) * (observed - expected) / expected;
  }
  EXPECT_LT(chi2, 18.467);  // chi-square, 4 degrees of freedom, alpha = 0.001
}

// R10 Look length: look lengths mix two log-normals (glances and gazes): the distribution has two
// peaks, and it matches the mixture (Kolmogorov-Smirnov on the tick grid).
TEST(StatisticsTest, LookLengthsAreTwoPeaked) {
  Profile p;
  p.p_look_around = 0.0;  // only default-direction looks: all "near", glance = p_glance_near
  p.p_glance_near = 0.5;
  const auto looks = runLooks(p, {}, 60 * 60 * 45);
  std::vector<double> lengths;
  for (const auto& look : looks) lengths.push_back(look.fixating_ticks * kDt);
  const std::size_t n = lengths.size();
  ASSERT_GT(n, 2000u);

  // A look of length L ends at the first tick at or after L from arrival, so the measured
  // length is ceil(L / dt) * dt and P(measured <= k dt) = F(k dt) exactly on the grid.
  double d_max = 0.0;
  for (int k = 1; k < 60 * 8; ++k) {
    const double x = k * kDt;
    const double model = 0.5 * logNormalCdf(x, p.glance_mean_s, p.glance_sd_s) +
                         0.5 * logNormalCdf(x, p.gaze_mean_s, p.gaze_sd_s);
    std::size_t below = 0;
    for (double m : lengths) below += m <= x + 1e-9;
    d_max = std::max(d_max, std::abs(fraction(below, n) - model));
  }
  EXPECT_LT(d_max, 1.95 / std::sqrt(static_cast<double>(n)));  // KS, alpha = 0.001

  // Two peaks: bins of equal width in log length around each mode and between them.
  const auto count = [&](double lo, double hi) {
    double c = 0;
    for (double m : lengths) c += m >= lo && m < hi;
    return c;
  };
  const double glance_peak = count(0.25, 0.375), trough = count(0.6, 0.9),
               gaze_peak = count(1.2, 1.8);
  EXPECT_LT(trough + 4 * std::sqrt(trough), glance_peak - 4 * std::sqrt(glance_peak));
  EXPECT_LT(trough + 4 * std::sqrt(trough), gaze_peak - 4 * std::sqrt(gaze_peak));
}

// R10 Look length: DONT_CARE looks glance with p_glance_near near the preferred direction, else
// p_glance_far.
TEST(StatisticsTest, GlanceProbabilityNearAndFarFromPreferredDirection) {
  Profile p = quickLooks(Profile{});
  p.p_look_around = 1.0;
  p.p_random_location = 1.0;  // random directions, spread over the front half
  p.p_glance_near = 0.2;
  p.p_glance_far = 0.8;
  const auto looks = runLooks(p, {}, 60 * 60 * 24);
  const Vec3 preferred = geom::directionOf(0.0, p.preferred_pitch_deg);
  std::size_t near = 0, near_glances = 0, far = 0, far_glances = 0;
  for (const auto& look : looks) {
    const bool is_near =
        geom::angleBetweenDeg(preferred, look.first.focus_point - eyes()) <= p.near_preferred_deg;
    const bool glance = look.first.look == LookClass::kGlance;
    (is_near ? near : far) += 1;
    (is_near ? near_glances : far_glances) += glance;
  }
  ASSERT_GT(near, 300u);
  ASSERT_GT(far, 1000u);
  EXPECT_NEAR(fraction(near_glances, near), 0.2, proportionTolerance(0.2, near));
  EXPECT_NEAR(fraction(far_glances, far), 0.8, proportionTolerance(0.8, far));
}

// R8 Random direction: a random direction keeps the preferred pitch with probability
// p_keep_preferred_pitch, otherwise its pitch is uniform in [random_pitch_min_deg,
// random_pitch_max_deg].
TEST(StatisticsTest, RandomDirectionKeepsPreferredPitchWithItsProbability) {
  Profile p = quickLooks(Profile{});
  p.p_look_around = 1.0;
  p.p_random_location = 1.0;
  p.p_keep_preferred_pitch = 0.7;
  const auto looks = runLooks(p, {}, 60 * 60 * 24);
  std::size_t kept = 0, below_mid = 0, other = 0;
  const double mid = 0.5 * (p.random_pitch_min_deg + p.random_pitch_max_deg);
  for (const auto& look : looks) {
    const double pitch = geom::yawPitchOf(look.first.focus_point - eyes()).pitch_deg;
    const double yaw = geom::yawPitchOf(look.first.focus_point - eyes()).yaw_deg;
    EXPECT_LE(std::abs(yaw), 90.0 + 1e-9);  // the front half only
    if (std::abs(pitch - p.preferred_pitch_deg) < 1e-6) {
      ++kept;
    } else {
      EXPECT_GE(pitch, p.random_pitch_min_deg - 1e-9);
      EXPECT_LE(pitch, p.random_pitch_max_deg + 1e-9);
      ++other;
      below_mid += pitch < mid;
    }
  }
  const std::size_t n = looks.size();
  ASSERT_GT(n, 2000u);
  EXPECT_NEAR(fraction(kept, n), 0.7, proportionTolerance(0.7, n));
  EXPECT_NEAR(fraction(below_mid, other), 0.5, proportionTolerance(0.5, other));
}

// R11 Preferred gaze angle: an object looked at with the preferred pitch is fixated where that
// pitch meets its vertical extent; with probability 1 - p_keep_preferred_pitch at its centre.
TEST(StatisticsTest, ObjectLooksKeepPreferredPitchWithItsProbability) {
  Profile p = quickLooks(Profile{});
  p.p_look_around = 1.0;
  p.p_random_location = 0.0;
  p.p_keep_preferred_pitch = 0.7;
  p.max_object_tries = 1000;
  // A tall column 5 m ahead: the preferred pitch (-10 deg) meets it at y = 1.65 - 0.88.
  const auto column = testing::boxAt("column", {0, 2.0, 5.0}, {0.3, 2.0, 0.3}, false, 1.0);
  const auto looks = runLooks(p, {column}, 60 * 60 * 4);
  std::size_t kept = 0;
  for (const auto& look : looks) {
    ASSERT_EQ(look.first.focus_object, "column");
    const double pitch = geom::yawPitchOf(look.first.focus_point - eyes()).pitch_deg;
    if (std::abs(pitch - p.preferred_pitch_deg) < 1e-6) {
      ++kept;
    } else {
      EXPECT_NEAR(look.first.focus_point.y, 2.0, 1e-9);  // the centre
    }
  }
  const std::size_t n = looks.size();
  ASSERT_GT(n, 1500u);
  EXPECT_NEAR(fraction(kept, n), 0.7, proportionTolerance(0.7, n));
}

// R11 Preferred gaze angle: when the preferred pitch cannot reach the object, the nearest point of
// its extent.
TEST(StatisticsTest, ObjectBelowPreferredPitchUsesNearestPointOfExtent) {
  Profile p = quickLooks(Profile{});
  p.p_look_around = 1.0;
  p.p_random_location = 0.0;
  p.p_keep_preferred_pitch = 1.0;
  const auto high = testing::sphereAt("lamp", {0, 4.0, 5.0}, 0.25, 1.0);  // above the pitch line
  const auto looks = runLooks(p, {high}, 600);
  ASSERT_FALSE(looks.empty());
  for (const auto& look : looks) EXPECT_NEAR(look.first.focus_point.y, 3.75, 1e-9);
}

}  // namespace
}  // namespace gazecast
