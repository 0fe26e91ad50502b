// The paper's Figures 5-7 on the shipped columns scenes, the motor limits over whole runs,
// the R15 terminal-event contract over every shipped scene, and the determinism hash.

#include "common/geometry.hpp"
#include "common/rng.hpp"
#include "looks.hpp"
#include "output.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "shipped_scenes.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

namespace gazecast {
namespace {

const std::string kScenes = std::string(GAZECAST_SOURCE_DIR) + "/scenes/";

Scene load(const std::string& name) { return testing::loadShippedScene(name); }

struct RunRecord {
  std::vector<StepResult> steps;
  std::vector<std::string> warnings;
};

RunOptions withSeed(std::uint64_t seed) {
  RunOptions options;
  options.seed = seed;
  return options;
}

RunRecord run(const Scene& scene, RunOptions options = RunOptions()) {
  RunRecord r;
  options.warn = [&](const std::string& w) { r.warnings.push_back(w); };
  const auto error = runScene(scene, options, [&](const StepResult& s) { r.steps.push_back(s); });
  EXPECT_FALSE(error) << *error;
  return r;
}

std::vector<Frame> framesOf(const RunRecord& r, const std::string& character) {
  std::vector<Frame> frames;
  for (const auto& s : r.steps) {
    for (const auto& f : s.frames) {
      if (f.character == character) frames.push_back(f);
    }
  }
  return frames;
}

struct Posture {
  double ahead_fraction = 0.0;  // frames whose gaze is within 10 deg (yaw) of the body's forward
  double pitch_mean_deg = 0.0;
  double pitch_sd_deg = 0.0;
};

Posture posture(const std::vector<Frame>& frames, double heading_deg) {
  std::vector<double> pitches;
  std::size_t ahead = 0;
  for (const auto& f : frames) {
    const auto yp = geom::yawPitchOf(f.gaze_dir);
    ahead += std::abs(geom::wrapDeg(yp.yaw_deg - heading_deg)) < 10.0;
    pitches.push_back(yp.pitch_deg);
  }
  const double n = static_cast<double>(pitches.size());
  const double mean = std::accumulate(pitches.begin(), pitches.end(), 0.0) / n;
  double var = 0.0;
  for (double p : pitches) var += (p - mean) * (p - mean);
  return {testing::fraction(ahead, pitches.size()), mean, std::sqrt(var / n)};
}

struct MeanAndError {
  double mean = 0.0, standard_error = 0.0;
};

MeanAndError summarize(const std::vector<double>& values) {
  const double n = static_cast<double>(values.size());
  const double mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  double var = 0.0;
  for (double v : values) var += (v - mean) * (v - mean);
  return {mean, std::sqrt(var / (n - 1.0) / n)};
}

// Figures 5-7: "looks-around" looks about at a level gaze; "looks-ahead" keeps a low gaze
// on the ground ahead. Over independent seeds, the difference of the per-seed means must
// exceed four standard errors of that difference.
TEST(ColumnsSceneTest, PresetsDifferAsInFigures5To7) {
  const Scene around = load("columns.json");
  const Scene ahead = load("columns-looks-ahead.json");
  ASSERT_EQ(around.characters.size(), 1u);
  ASSERT_EQ(ahead.characters.size(), 1u);
  const std::string walker = around.characters[0].id;
  const double heading = around.characters[0].body.heading_deg;
  std::vector<double> ahead_a, ahead_b, sd_a, sd_b, mean_a, mean_b;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Posture a = posture(framesOf(run(around, withSeed(seed)), walker), heading);
    const Posture b = posture(framesOf(run(ahead, withSeed(seed)), walker), heading);
    ahead_a.push_back(a.ahead_fraction);
    ahead_b.push_back(b.ahead_fraction);
    sd_a.push_back(a.pitch_sd_deg);
    sd_b.push_back(b.pitch_sd_deg);
    mean_a.push_back(a.pitch_mean_deg);
    mean_b.push_back(b.pitch_mean_deg);
  }
  const auto separated = [](const std::vector<double>& high, const std::vector<double>& low) {
    const auto h = summarize(high), l = summarize(low);
    const double se = std::hypot(h.standard_error, l.standard_error);
    EXPECT_GT(h.mean - l.mean, 4.0 * se) << "means " << h.mean << " vs " << l.mean;
  };
  separated(ahead_b, ahead_a);  // looks-ahead spends more time looking ahead
  separated(sd_a, sd_b);        // and its pitch varies less
  separated(mean_a, mean_b);    // and it looks lower (preferred pitch -20 vs -3)
  EXPECT_NEAR(summarize(mean_b).mean, -20.0, 3.0);
}

void expectMotorLimits(const std::vector<Frame>& frames, const Profile& p, double dt) {
  ASSERT_FALSE(frames.empty());
  const Frame* prev = nullptr;
  for (const auto& f : frames) {
    for (const EyeAngles& eye : {f.left_eye, f.right_eye}) {
      ASSERT_LE(std::abs(eye.yaw_deg), p.eye_range_yaw_deg + 1e-9) << "tick " << f.tick;
      ASSERT_LE(std::abs(eye.pitch_deg), p.eye_range_pitch_deg + 1e-9) << "tick " << f.tick;
    }
    const double vergence = f.right_eye.yaw_deg - f.left_eye.yaw_deg;
    ASSERT_GE(vergence, -1e-9) << "eyes diverge at tick " << f.tick;
    ASSERT_LE(vergence, p.max_vergence_deg + 1e-9) << "eyes cross at tick " << f.tick;
    ASSERT_LE(std::abs(f.head_yaw_deg), p.head_range_yaw_deg + 1e-9);
    ASSERT_LE(std::abs(f.head_pitch_deg), p.head_range_pitch_deg + 1e-9);
    // R23 Coordinated large shifts: a shift of up to 180 deg may carry head and shoulders at 2.5
    // deg/s per degree.
    const double largest_shift_speed = p.coordinated_shifts != 0.0 ? 2.5 * 180.0 : 0.0;
    const double head_speed = std::max(p.head_speed_deg_s, largest_shift_speed);
    const double shoulder_speed = std::max(p.shoulder_speed_deg_s, largest_shift_speed);
    if (prev != nullptr) {
      ASSERT_LE(std::abs(f.head_yaw_deg - prev->head_yaw_deg), head_speed * dt + 1e-9)
          << "tick " << f.tick;
      ASSERT_LE(std::abs(f.head_pitch_deg - prev->head_pitch_deg), head_speed * dt + 1e-9);
      ASSERT_LE(std::abs(f.shoulder_yaw_deg - prev->shoulder_yaw_deg), shoulder_speed * dt + 1e-9);
      // Eyes: within a saccade the main sequence keeps peak speed under ~700 deg/s; R25
      // makes 700 a hard limit for every frame.
      const double eye_speed = p.coordinated_shifts != 0.0 ? 700.0 + 1e-6 : 720.0;
      ASSERT_LE(std::abs(f.left_eye.yaw_deg - prev->left_eye.yaw_deg), eye_speed * dt);
      ASSERT_LE(std::abs(f.left_eye.pitch_deg - prev->left_eye.pitch_deg), eye_speed * dt);
    }
    prev = &f;
  }
}

// R12 Eyes, head and shoulders, R13 over whole runs of both presets, several seeds each, with the
// lifelike eyes and with the paper's.
TEST(ColumnsSceneTest, EyesStayInRangeAndJointsRespectTheirSpeeds) {
  for (const char* name : {"columns.json", "columns-looks-ahead.json"}) {
    for (const bool paper : {false, true}) {
      const Scene scene = paper ? withPaperEyes(load(name)) : load(name);
      for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed) + (paper ? " paper" : ""));
        expectMotorLimits(framesOf(run(scene, withSeed(seed)), scene.characters[0].id),
                          scene.characters[0].profile, 1.0 / scene.world.tick_hz);
      }
    }
  }
}

// R15 over every shipped scene: each request that was accepted gets exactly one terminal
// event; requests refused at submission get exactly that refusal.
TEST(ShippedScenesTest, EveryRequestGetsExactlyOneTerminalEvent) {
  int scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kScenes)) {
    if (entry.path().extension() != ".json") continue;
    ++scenes;
    const Scene scene = load(entry.path().filename().string());
    SCOPED_TRACE(entry.path().filename().string());
    const RunRecord r = run(scene);
    EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
    std::set<std::pair<std::string, std::string>> monitors;  // (character, request id)
    for (const auto& step : scene.script) {
      if (const auto* m = std::get_if<cmd::Monitor>(&step.command)) {
        monitors.insert({m->character, m->request.id});
      }
    }
    std::map<std::pair<std::string, std::string>, std::vector<Event>> by_request;
    // R33 Action templates: an action's own events, by (character, action): ACTION_STARTED first,
    // exactly one terminal (ACTION_ENDED or ACTION_CANCELLED) last.
    std::map<std::pair<std::string, std::string>, std::vector<EventKind>> by_action;
    for (const auto& s : r.steps) {
      for (const auto& e : s.events) {
        if (!e.action.empty()) {
          by_action[{e.character, e.action}].push_back(e.kind);
          continue;
        }
        // An action's monitors are told apart by their removal.
        if (e.kind == EventKind::kMonitorRemoved) monitors.insert({e.character, e.request});
        by_request[{e.character, e.request}].push_back(e);
      }
    }
    for (const auto& [key, kinds] : by_action) {
      int terminals = 0;
      for (EventKind k : kinds)
        terminals += k == EventKind::kActionEnded || k == EventKind::kActionCancelled;
      EXPECT_EQ(kinds.front(), EventKind::kActionStarted) << key.second;
      EXPECT_EQ(terminals, 1) << key.second;
      EXPECT_TRUE(kinds.back() == EventKind::kActionEnded ||
                  kinds.back() == EventKind::kActionCancelled)
          << key.second;
    }
    for (const auto& [key, events] : by_request) {
      if (events.front().reason == Reason::kUnknownRequest) continue;  // a purge's answer
      // Peripheral controllers name their requests CONTROLLER:OBJECT:monitor|immediate:N.
      const bool is_monitor =
          monitors.contains(key) || key.second.find(":monitor:") != std::string::npos;
      // Walk the request's lives (an id may be reused once its request has ended): a life
      // opens with ACCEPTED and closes with its one terminal event; LOCK_BUSY and refusals
      // at submission are lives of one event. A DUPLICATE_ID refusal never touches the
      // live request that holds the id.
      int lives = 0, terminals = 0;
      bool open = false;
      for (const auto& e : events) {
        const bool terminal = testing::terminalKind(e.kind, is_monitor);
        if (e.kind == EventKind::kRejected && e.reason == Reason::kDuplicateId) {
          ++lives, ++terminals;
        } else if (!open) {
          ASSERT_TRUE(e.kind == EventKind::kAccepted || terminal)
              << key.second << ": " << toString(e.kind) << " after its terminal event";
          ++lives;
          if (terminal)
            ++terminals;
          else
            open = true;
        } else if (terminal) {
          ++terminals;
          open = false;
        } else {
          ASSERT_NE(e.kind, EventKind::kAccepted) << key.second << " accepted twice";
        }
      }
      EXPECT_FALSE(open) << key.second << " never got a terminal event";
      EXPECT_EQ(terminals, lives) << key.first << "/" << key.second;
    }
  }
  EXPECT_GE(scenes, 6);
}

std::string jsonLines(const Scene& scene, RunOptions options) {
  std::ostringstream out;
  JsonLinesWriter writer(out, options.tick_hz.value_or(scene.world.tick_hz));
  options.warn = [](const std::string& w) { ADD_FAILURE() << w; };
  EXPECT_FALSE(runScene(scene, options, [&](const StepResult& s) { writer.write(s); }));
  return out.str();
}

// Determinism, on the raw state (as Box2D's and Jolt's checks hash transforms, not text): the
// world's stateHash after every tick of a long run, folded into one golden number. Equal runs
// give equal sequences; another seed gives another. Update it only for intended changes.
TEST(DeterminismTest, GoldenStateHashOfLongColumnsRun) {
  const Scene scene = load("columns.json");
  const auto stateHashes = [&](std::uint64_t seed) {
    RunOptions options;
    options.duration_s = 120.0;
    options.seed = seed;
    options.warn = [](const std::string& w) { ADD_FAILURE() << w; };
    std::vector<std::uint64_t> hashes;
    options.inspect = [&](const World& world) { hashes.push_back(world.stateHash()); };
    EXPECT_FALSE(runScene(scene, options, [](const StepResult&) {}));
    return hashes;
  };
  const std::vector<std::uint64_t> first = stateHashes(scene.world.seed);
  ASSERT_EQ(first.size(), 7201u);
  EXPECT_EQ(first, stateHashes(scene.world.seed));
  const std::vector<std::uint64_t> other = stateHashes(scene.world.seed + 1);
  EXPECT_EQ(other.size(), first.size());
  EXPECT_NE(other.back(), first.back());
  std::uint64_t folded = 0xCBF29CE484222325ULL;
  for (std::uint64_t h : first) folded = (folded ^ h) * 0x100000001B3ULL;
  EXPECT_EQ(folded, 0xbf282db6c0b027feULL) << std::hex << "0x" << folded;
}

// The output format stays what it was: the JSON lines of the same long run, hashed. (The
// state hash above is the determinism check; this one guards the text the tools read.)
// With the paper's eyes (--paper) it is byte for byte the output from before the lifelike
// rules R20-R25.
TEST(DeterminismTest, GoldenHashOfLongColumnsRunOutput) {
  const Scene scene = load("columns.json");
  RunOptions long_run;
  long_run.duration_s = 120.0;
  long_run.paper = true;
  const std::string first = jsonLines(scene, long_run);
  const std::string second = jsonLines(scene, long_run);
  EXPECT_EQ(first, second);
  RunOptions other_seed = long_run;
  other_seed.seed = scene.world.seed + 1;
  EXPECT_NE(first, jsonLines(scene, other_seed));
  EXPECT_EQ(fnv1a64(first), 0xcc6da14fb7660489ULL)
      << std::hex << "0x" << fnv1a64(first) << " over "
      << std::count(first.begin(), first.end(), '\n') << std::dec << " lines";
}

}  // namespace
}  // namespace gazecast
