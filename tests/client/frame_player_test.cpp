// R35: gazecast::client::FramePlayer on the shared test vectors (tests/vectors/
// frame_player.json, read by the Python and JavaScript players' tests too), replayed at the
// display rates of headsets and monitors. The properties are docs/frame_player.md's.
#include <gazecast/client/frame_player.hpp>

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace gazecast::client {
namespace {

namespace pb = gazecast::v1;
using Values = FramePlayer::Values;

struct VectorTick {
  double t_s, arrival_s;
  std::vector<pb::CharacterFrame> frames;
};
struct Vectors {
  double tick_hz, gap_from_s, gap_length_s, burst_arrival_s;
  std::vector<std::string> characters;
  std::vector<VectorTick> ticks;  // in arrival order
};

const Vectors& vectors() {
  static const Vectors v = [] {
    std::ifstream in(GAZECAST_SOURCE_DIR "/tests/vectors/frame_player.json");
    const auto json = nlohmann::json::parse(in);
    Vectors out{json["tick_hz"],         json["gap"]["held_from_t_s"],
                json["gap"]["length_s"], json["gap"]["burst_arrival_s"],
                json["characters"],      {}};
    for (const auto& tick : json["ticks"]) {
      VectorTick& t = out.ticks.emplace_back(VectorTick{tick["t_s"], tick["arrival_s"], {}});
      for (const auto& frame : tick["frames"]) {
        const auto status =
            google::protobuf::util::JsonStringToMessage(frame.dump(), &t.frames.emplace_back());
        if (!status.ok()) throw std::runtime_error("frame_player.json: " + status.ToString());
      }
    }
    return out;
  }();
  return v;
}

Values valuesOf(const pb::CharacterFrame& f) {
  Values v{};
  v[FramePlayer::kLeftEyeYaw] = f.left_eye().yaw_deg();
  v[FramePlayer::kLeftEyePitch] = f.left_eye().pitch_deg();
  v[FramePlayer::kRightEyeYaw] = f.right_eye().yaw_deg();
  v[FramePlayer::kRightEyePitch] = f.right_eye().pitch_deg();
  v[FramePlayer::kHeadYaw] = f.head().yaw_deg();
  v[FramePlayer::kHeadPitch] = f.head().pitch_deg();
  v[FramePlayer::kHeadRoll] = f.head().roll_deg();
  v[FramePlayer::kShoulderYaw] = f.shoulder_yaw_deg();
  v[FramePlayer::kLeftLid] = f.left_lid_closure();
  v[FramePlayer::kRightLid] = f.right_lid_closure();
  v[FramePlayer::kGazeX] = f.gaze_dir().x();
  v[FramePlayer::kGazeY] = f.gaze_dir().y();
  v[FramePlayer::kGazeZ] = f.gaze_dir().z();
  v[FramePlayer::kFixationX] = f.fixation_m().x();
  v[FramePlayer::kFixationY] = f.fixation_m().y();
  v[FramePlayer::kFixationZ] = f.fixation_m().z();
  return v;
}

// How close a field must be to count as equal: angles, lids, vectors and positions.
double tolerance(int field) {
  if (field <= FramePlayer::kShoulderYaw) return 0.05;
  if (field <= FramePlayer::kRightLid) return 0.001;
  return 1e-4;
}

// The character's frames (by t_s) as the vectors hold them: the truth to compare with.
std::vector<std::pair<double, const pb::CharacterFrame*>> truthOf(const std::string& id) {
  std::vector<std::pair<double, const pb::CharacterFrame*>> out;
  for (const auto& tick : vectors().ticks) {
    for (const auto& f : tick.frames) {
      if (f.character_id() == id) out.emplace_back(tick.t_s, &f);
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

// Linear interpolation of the vectors at server time t, the gaze renormalised (no yaw wraps:
// the vectors' yaws stay well inside +-180).
Values interpolatedTruth(const std::string& id, double t) {
  const auto truth = truthOf(id);
  for (std::size_t i = 0; i + 1 < truth.size(); ++i) {
    if (truth[i].first <= t && t <= truth[i + 1].first) {
      const double a = (t - truth[i].first) / (truth[i + 1].first - truth[i].first);
      const Values x = valuesOf(*truth[i].second), y = valuesOf(*truth[i + 1].second);
      Values v{};
      for (int f = 0; f < FramePlayer::kFieldCount; ++f) v[f] = x[f] + a * (y[f] - x[f]);
      const double length =
          std::hypot(v[FramePlayer::kGazeX], v[FramePlayer::kGazeY], v[FramePlayer::kGazeZ]);
      for (int g = FramePlayer::kGazeX; g <= FramePlayer::kGazeZ; ++g) v[g] /= length;
      return v;
    }
  }
  return valuesOf(*truth.back().second);
}

// One sample of the replay: when, what render time, what came out.
struct Sample {
  double now_s, render_s;
  std::string character;
  pb::CharacterFrame frame;
};

// Replays the vectors into `player`, sampling every character at `display_hz` from the
// first arrival to half a second after the last; `probe` may add samples between.
template <typename Probe>
std::vector<Sample> replay(FramePlayer& player, double display_hz, Probe probe) {
  const auto& v = vectors();
  std::vector<Sample> samples;
  std::size_t next = 0;
  const double start = v.ticks.front().arrival_s, end = v.ticks.back().arrival_s + 0.5;
  for (int i = 0;; ++i) {
    const double now = start + i / display_hz;
    if (now > end) break;
    while (next < v.ticks.size() && v.ticks[next].arrival_s <= now) {
      for (const auto& f : v.ticks[next].frames)
        player.push(f, v.ticks[next].t_s, v.ticks[next].arrival_s);
      ++next;
    }
    probe(player, now, samples);
    for (const auto& id : v.characters) {
      auto f = player.sample(id, now);
      if (!f) throw std::runtime_error("no frame for " + id);  // every id has one from the start
      samples.push_back({now, player.renderTimeS(), id, std::move(*f)});
    }
  }
  return samples;
}
std::vector<Sample> replay(FramePlayer& player, double display_hz) {
  return replay(player, display_hz, [](FramePlayer&, double, std::vector<Sample>&) {});
}

class FramePlayerTest : public ::testing::TestWithParam<double> {};

TEST_P(FramePlayerTest, RenderedTimeNeverStepsBack) {
  FramePlayer player;
  const auto samples = replay(player, GetParam());
  for (std::size_t i = 1; i < samples.size(); ++i) {
    ASSERT_GE(samples[i].render_s, samples[i - 1].render_s) << "at local " << samples[i].now_s;
  }
}

TEST_P(FramePlayerTest, NoEyeFasterThan700DegPerSecond) {
  FramePlayer player;
  const auto samples = replay(player, GetParam());
  std::map<std::string, const Sample*> last;
  double fastest = 0.0;
  for (const auto& s : samples) {
    if (const auto it = last.find(s.character); it != last.end()) {
      const double dt = s.now_s - it->second->now_s;
      const auto speed = [&](const pb::EyeAngles& a, const pb::EyeAngles& b) {
        return std::hypot(a.yaw_deg() - b.yaw_deg(), a.pitch_deg() - b.pitch_deg()) / dt;
      };
      fastest = std::max({fastest, speed(s.frame.left_eye(), it->second->frame.left_eye()),
                          speed(s.frame.right_eye(), it->second->frame.right_eye())});
    }
    last[s.character] = &s;
  }
  EXPECT_LE(fastest, 700.0);
  EXPECT_GT(fastest, 300.0) << "the vectors' saccades are fast: the check must see them";
}

INSTANTIATE_TEST_SUITE_P(DisplayRates, FramePlayerTest, ::testing::Values(72.0, 90.0, 120.0),
                         [](const ::testing::TestParamInfo<double>& rate) {
                           return std::to_string(static_cast<int>(rate.param)) + "Hz";
                         });

// Outside the gap and its rejoin, from 1 s on: where the clock has settled.
bool steady(double t_s) {
  const auto& v = vectors();
  return t_s >= 1.0 && !(t_s > v.gap_from_s - 0.2 && t_s < v.gap_from_s + v.gap_length_s + 0.4);
}

TEST(FramePlayerTest, AtEachTicksOwnTimeTheOutputIsThatTick) {
  FramePlayer player;
  const auto& v = vectors();
  std::vector<std::pair<double, Sample>> probes;  // (tick time, sample)
  std::size_t eligible = 0;
  for (const auto& tick : v.ticks) eligible += steady(tick.t_s) ? 1 : 0;
  double last_now = -1.0, last_render = 0.0;
  replay(player, 120.0, [&](FramePlayer& p, double now, std::vector<Sample>&) {
    // The tick times this display frame will pass: probe each at the local time where the
    // render time (running at the local rate when settled) reaches it.
    if (last_now >= 0.0) {
      for (const auto& tick : v.ticks) {
        const double at = tick.t_s + (last_now - last_render);
        if (!steady(tick.t_s) || at <= last_now || at >= now) continue;
        for (const auto& id : v.characters) {
          auto f = p.sample(id, at);
          if (std::abs(p.renderTimeS() - tick.t_s) < 1e-9) {
            probes.push_back({tick.t_s, {at, p.renderTimeS(), id, std::move(*f)}});
          }
        }
      }
    }
    p.sample(v.characters.front(), now);
    last_now = now;
    last_render = p.renderTimeS();
  });
  // Two characters per tick; nearly every eligible tick is met while the clock is settled.
  EXPECT_GE(probes.size(), 2 * eligible * 9 / 10) << "of " << eligible << " ticks";
  for (const auto& probe : probes) {
    const double t = probe.first;  // (not a structured binding: Clang 14 cannot capture one)
    const Sample& s = probe.second;
    const auto truth = truthOf(s.character);
    const auto it = std::find_if(truth.begin(), truth.end(),
                                 [&](const auto& e) { return std::abs(e.first - t) < 1e-9; });
    ASSERT_NE(it, truth.end());
    const Values want = valuesOf(*it->second), got = valuesOf(s.frame);
    for (int f = 0; f < FramePlayer::kFieldCount; ++f) {
      EXPECT_NEAR(got[f], want[f], tolerance(f)) << s.character << " field " << f << " at t " << t;
    }
    EXPECT_EQ(s.frame.look_seq(), it->second->look_seq());
    EXPECT_EQ(s.frame.phase(), it->second->phase());
    EXPECT_EQ(s.frame.focus().object_id(), it->second->focus().object_id());
  }
}

TEST(FramePlayerTest, ExtrapolationStopsAfterMaxExtrapolation) {
  FramePlayer player;
  const auto& v = vectors();
  // The newest tick before the gap, and the one before it: where extrapolation starts.
  const auto truth = truthOf(v.characters.front());
  std::size_t newest = 0;
  while (truth[newest + 1].first < v.gap_from_s - 1e-9) ++newest;
  const Values a = valuesOf(*truth[newest - 1].second), b = valuesOf(*truth[newest].second);
  const double dt = truth[newest].first - truth[newest - 1].first;
  int held = 0;
  for (const auto& s : replay(player, 120.0)) {
    if (s.character != v.characters.front() || s.now_s >= v.burst_arrival_s) continue;
    if (s.render_s <= truth[newest].first + 0.1 + 1e-9) continue;
    ++held;  // past the newest tick by more than 0.1 s: held at 0.1 s of the last velocity
    const Values got = valuesOf(s.frame);
    for (int f = FramePlayer::kLeftEyeYaw; f <= FramePlayer::kRightLid; ++f) {
      const double want = f == FramePlayer::kLeftLid || f == FramePlayer::kRightLid
                              ? std::clamp(b[f] + (b[f] - a[f]) / dt * 0.1, 0.0, 1.0)
                              : b[f] + (b[f] - a[f]) / dt * 0.1;
      EXPECT_NEAR(got[f], want, 1e-6) << "field " << f << " at render " << s.render_s;
    }
  }
  EXPECT_GE(held, 2) << "the gap must outlast the extrapolation for this test to mean anything";
}

TEST(FramePlayerTest, RejoinsAfterTheGapWithoutAJumpWithinTheDelay) {
  FramePlayer player;
  const auto& v = vectors();
  const auto samples = replay(player, 120.0);
  const double delay = player.delayS();
  EXPECT_NEAR(delay, 2.0 / v.tick_hz, 1e-9);
  std::map<std::string, const Sample*> last;
  int checked = 0;
  for (const auto& s : samples) {
    const Sample* before = last[s.character];
    last[s.character] = &s;
    if (!before || s.now_s < v.burst_arrival_s || s.now_s > v.burst_arrival_s + 0.5) continue;
    const Values got = valuesOf(s.frame), was = valuesOf(before->frame);
    const double dt = s.now_s - before->now_s;
    for (int f = FramePlayer::kLeftEyeYaw; f <= FramePlayer::kShoulderYaw; ++f) {
      EXPECT_LE(std::abs(got[f] - was[f]) / dt, 700.0) << "field " << f << " at " << s.now_s;
    }
    if (s.now_s >= v.burst_arrival_s + delay + 1e-9) {
      const Values want = interpolatedTruth(s.character, s.render_s);
      for (int f = 0; f < FramePlayer::kFieldCount; ++f) {
        EXPECT_NEAR(got[f], want[f], tolerance(f)) << "field " << f << " at " << s.now_s;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
}

TEST(FramePlayerTest, NothingBeforeTheFirstFrameAndBadTimesIgnored) {
  FramePlayer player;
  EXPECT_FALSE(player.sample("ann", 1.0).has_value());
  EXPECT_TRUE(std::isnan(player.renderTimeS()));
  pb::CharacterFrame f;
  f.set_character_id("ann");
  EXPECT_FALSE(player.push(f, std::nan(""), 1.0));
  EXPECT_FALSE(player.push(f, 0.0, INFINITY));
  EXPECT_FALSE(player.sample("ann", 1.0).has_value());
  EXPECT_TRUE(player.push(f, 0.0, 1.0));
  EXPECT_TRUE(player.sample("ann", 1.0).has_value());
  EXPECT_EQ(player.sampleView("bob", 1.0), nullptr);
  ASSERT_NE(player.sampleView("ann", 1.0), nullptr);
  EXPECT_EQ(player.sampleView("ann", 1.0)->character_id(), "ann");
  EXPECT_THROW(FramePlayer(FramePlayer::Options{.delay_s = 0.0, .max_extrapolation_s = 0.1}),
               std::invalid_argument);
  EXPECT_THROW(FramePlayer(FramePlayer::Options{.delay_s = {}, .max_extrapolation_s = -1.0}),
               std::invalid_argument);
}

TEST(FramePlayerTest, YawInterpolatesTheShortWayRound) {
  FramePlayer player(FramePlayer::Options{.delay_s = 0.1, .max_extrapolation_s = 0.1});
  pb::CharacterFrame f;
  f.set_character_id("ann");
  f.set_shoulder_yaw_deg(170.0);
  player.push(f, 0.0, 0.0);
  f.set_shoulder_yaw_deg(-170.0);
  player.push(f, 0.1, 0.0);
  const auto out = player.sample("ann", 0.15);  // render time 0.05: halfway
  ASSERT_TRUE(out.has_value());
  EXPECT_NEAR(out->shoulder_yaw_deg(), 180.0, 1e-9);  // 170 + 10, not 170 - 170
}

// A head turning at 100 deg/s stops while ticks are held back: extrapolation carries it on
// for 0.1 s, and the ticks that arrive say it stopped. The rejoin blends the difference away
// over the delay instead of snapping the head back by 10 degrees.
TEST(FramePlayerTest, RejoinBlendsAwayWhatExtrapolationGotWrong) {
  const double delay = 0.05, tick = 1.0 / 60.0;
  FramePlayer player(FramePlayer::Options{.delay_s = delay, .max_extrapolation_s = 0.1});
  pb::CharacterFrame f;
  f.set_character_id("ann");
  const auto headAt = [](double t) { return 100.0 * std::min(t, 1.0); };  // stops at 1 s
  double now = 0.0, last_yaw = 0.0, fastest = 0.0;
  int k = 0;
  for (; now < 2.0; now += 1.0 / 120.0) {
    // Ticks at 60 Hz, arriving at once but for a stall from 1.0 s to 1.3 s.
    for (; k * tick <= now && !(now < 1.3 && k * tick >= 1.0); ++k) {
      f.mutable_head()->set_yaw_deg(headAt(k * tick));
      player.push(f, k * tick, std::max(now, k * tick));
    }
    const auto out = player.sample("ann", now);
    ASSERT_TRUE(out.has_value());
    if (now > 0.5) fastest = std::max(fastest, std::abs(out->head().yaw_deg() - last_yaw) * 120.0);
    last_yaw = out->head().yaw_deg();
  }
  EXPECT_NEAR(last_yaw, 100.0, 1e-9);
  // Without the blend the head would snap back 10 degrees in one display frame (1,200 deg/s).
  EXPECT_LT(fastest, 350.0);
}

// Ticks from a source without the server's speed limit (a saccade of 30 degrees a tick at
// 30 Hz: 900 deg/s): the player still never shows an eye faster than 700 deg/s.
TEST(FramePlayerTest, NoEyeFasterThan700EvenWhenTheTicksAre) {
  FramePlayer player(FramePlayer::Options{.delay_s = 0.1, .max_extrapolation_s = 0.1});
  pb::CharacterFrame f;
  f.set_character_id("ann");
  for (int k = 0; k < 30; ++k) {
    f.mutable_left_eye()->set_yaw_deg(k % 10 < 5 ? 0.0 : 30.0);
    player.push(f, k / 30.0, k / 30.0);
  }
  double last = 0.0, fastest = 0.0;
  for (double now = 0.0; now < 1.0; now += 1.0 / 120.0) {
    const double yaw = player.sample("ann", now)->left_eye().yaw_deg();
    fastest = std::max(fastest, std::abs(yaw - last) * 120.0);
    last = yaw;
  }
  EXPECT_LE(fastest, 700.0);
  EXPECT_GT(fastest, 650.0);
}

}  // namespace
}  // namespace gazecast::client
