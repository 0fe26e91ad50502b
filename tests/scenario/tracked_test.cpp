// People in headsets (R36-R39), through the simulator's JSON lines: a scene is built with
// tracked characters and a script of tracked poses, run, and its frames read back as a tool
// would read them.
// - R36: the frames' head is the tracked pose (yaw, pitch and roll within 0.01 deg).
// - R37: a head-only headset's eyes hold a fixated target within 1 deg while the head turns at
//   90 and 150 deg/s; they make fixational saccades (at least 0.5 a second) and blink 12-22
//   times a minute.
// - R38: the model takes the eyes 0.25 s (plus a tick) after the last sample and hands them
//   back within 0.15 s (plus a tick) of their return, no eye ever faster than 700 deg/s.
// - R39: FILTERED privacy turns two traces of the same fixations, one with 0.1 deg of noise
//   on every sample, into the same focus, looks and events, eye angles within 0.5 deg.
// Bad poses, and tracked characters surviving save and restore, are tested on the World.

#include "commands.hpp"
#include "output.hpp"
#include "runner.hpp"
#include "scene.hpp"

#include "gazecast/world.hpp"

#include <gtest/gtest.h>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace gazecast {
namespace {

using Json = nlohmann::json;
constexpr double kTickHz = 60.0;
constexpr double kDt = 1.0 / kTickHz;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

double rad(double deg) { return deg / kDegPerRad; }

// The face turned by yaw about +Y, pitched up about its left axis, rolled about its forward axis
// (the conventions' order), as the headset reports it.
Quat faceOrientation(double yaw_deg, double pitch_deg, double roll_deg = 0.0) {
  const glm::dquat q = glm::angleAxis(rad(yaw_deg), glm::dvec3(0, 1, 0)) *
                       glm::angleAxis(-rad(pitch_deg), glm::dvec3(1, 0, 0)) *
                       glm::angleAxis(rad(roll_deg), glm::dvec3(0, 0, 1));
  return {q.x, q.y, q.z, q.w};
}

Vec3 direction(double yaw_deg, double pitch_deg) {
  return {std::cos(rad(pitch_deg)) * std::sin(rad(yaw_deg)), std::sin(rad(pitch_deg)),
          std::cos(rad(pitch_deg)) * std::cos(rad(yaw_deg))};
}

double angleDeg(const Vec3& a, const Vec3& b) {
  const double c = glm::dot(glm::normalize(a), glm::normalize(b));
  return std::acos(std::clamp(c, -1.0, 1.0)) * kDegPerRad;
}

Vec3 vec(const Json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

CharacterDef person(const std::string& id, bool eyes, EyePrivacy privacy = EyePrivacy::kFiltered) {
  CharacterDef def;
  def.id = id;
  def.tracking = {true, eyes, privacy};
  def.controllers = std::vector<ControllerSpec>{};
  return def;
}

TrackedPose pose(const std::string& character, double t_s, const Vec3& head, const Quat& q) {
  TrackedPose p;
  p.character = character;
  p.t_s = t_s;
  p.head_position_m = head;
  p.head_orientation = q;
  return p;
}

void addStep(Scene& scene, double at_s, Command command) {
  ScriptStep step;
  step.at_s = at_s;
  step.file_index = scene.script.size();
  step.command = std::move(command);
  scene.script.push_back(std::move(step));
}

struct Lines {
  std::vector<Json> frames, events;
  std::vector<Json> of(const std::string& character) const {
    std::vector<Json> out;
    for (const Json& f : frames) {
      if (f["character"] == character) out.push_back(f);
    }
    return out;
  }
};

// Runs the scene (its script put in order, as parseScene leaves it) and reads its JSON lines back.
Lines run(Scene scene) {
  std::stable_sort(scene.script.begin(), scene.script.end(),
                   [](const ScriptStep& a, const ScriptStep& b) { return a.at_s < b.at_s; });
  std::ostringstream out;
  JsonLinesWriter writer(out, scene.world.tick_hz);
  RunOptions options;
  options.warn = [](const std::string& w) { ADD_FAILURE() << w; };
  EXPECT_FALSE(runScene(scene, options, [&](const StepResult& s) { writer.write(s); }));
  Lines lines;
  std::istringstream in(out.str());
  for (std::string line; std::getline(in, line);) {
    Json j = Json::parse(line);
    if (j["type"] == "frame") {
      lines.frames.push_back(std::move(j));
    } else {  // events, awareness and contact changes
      lines.events.push_back(std::move(j));
    }
  }
  return lines;
}

Scene baseScene(double duration_s) {
  Scene scene;
  scene.source = "tracked_test";
  scene.world = WorldDef{36, kTickHz};
  scene.duration_s = duration_s;
  return scene;
}

const Vec3 kEyes{0.0, 1.65, 0.0};  // the person's eyes, over the origin

// The head's yaw at time t: still, then swinging between -30 and +30 deg at `speed`.
double swingYaw(double t, double speed_deg_s) {
  if (t < 1.0) return 0.0;
  const double period = 4.0 * 30.0 / speed_deg_s;
  const double phase = std::fmod(t - 1.0, period) / period;  // 0..1
  const double tri = phase < 0.25 ? phase * 4 : phase < 0.75 ? 2 - phase * 4 : phase * 4 - 4;
  return 30.0 * tri;
}

// R37: a head-only user gazing at a point ahead while the head swings at `speed`.
Lines swingingHead(double speed_deg_s, bool fixational) {
  Scene scene = baseScene(5.0);
  CharacterDef user = person("user", false);
  user.profile.gaze_mean_s = 60.0;  // one long look: the whole run fixates the point
  user.profile.gaze_sd_s = 0.0;
  if (!fixational) {
    user.profile.microsaccade_rate_hz = 0.0;
    user.profile.refixation_range_deg = 0.0;
  }
  scene.characters.push_back(user);
  for (int k = 0; k <= 300; ++k) {
    const double t = k * kDt;
    const double yaw = swingYaw(t, speed_deg_s);
    addStep(scene, t,
            cmd::Snapshot::tracking(pose(
                "user", t, kEyes, faceOrientation(yaw, 4.0 * std::sin(t), 3.0 * std::cos(t)))));
  }
  Request look;
  look.id = "look";
  look.requester = "test";
  look.glance = Glance::kGaze;
  look.target = Target::location({0.0, 1.65, 3.0});
  addStep(scene, 0.2, cmd::Immediate{"user", look});
  return run(scene);
}

TEST(TrackedHeadTest, FramesReportTheTrackedHeadAndItsRoll) {
  const Lines lines = swingingHead(90.0, true);
  const std::vector<Json> frames = lines.of("user");
  ASSERT_EQ(frames.size(), 301u);
  for (const Json& f : frames) {
    const double t = f["t"].get<double>();
    SCOPED_TRACE(t);
    ASSERT_TRUE(f["head"].contains("roll_deg"));  // R36: tracked heads only
    // The pose stamped t applies at the tick of time t (the shoulders at 0, the heading 0).
    EXPECT_NEAR(f["head"]["yaw_deg"].get<double>(), swingYaw(t, 90.0), 0.01);
    EXPECT_NEAR(f["head"]["pitch_deg"].get<double>(), 4.0 * std::sin(t), 0.01);
    EXPECT_NEAR(f["head"]["roll_deg"].get<double>(), 3.0 * std::cos(t), 0.01);
    EXPECT_EQ(f["shoulders"]["yaw_deg"].get<double>(), 0.0);
    EXPECT_FALSE(f.contains("eye_source"));  // the eyes are the model's (R37)
  }
}

// R37: the eyes counter-rotate against the tracked head (vestibulo-ocular reflex).
TEST(TrackedHeadTest, EyesHoldAFixatedTargetThroughFastHeadTurns) {
  for (const double speed : {90.0, 150.0}) {
    SCOPED_TRACE(speed);
    const Lines lines = swingingHead(speed, false);
    int fixating = 0;
    double worst = 0.0;
    for (const Json& f : lines.of("user")) {
      if (f["t"].get<double>() < 1.0 || f["phase"] != "fixating") continue;
      ASSERT_EQ(f["focus"]["kind"], "location");
      ++fixating;
      worst = std::max(worst, angleDeg(vec(f["gaze_dir"]), Vec3(0.0, 1.65, 3.0) - kEyes));
    }
    EXPECT_GT(fixating, 200);  // the head turned for 4 s, and the look held throughout
    EXPECT_LT(worst, 1.0);
    // The head really turned at that speed.
    const std::vector<Json> frames = lines.of("user");
    double fastest = 0.0;
    for (std::size_t i = 1; i < frames.size(); ++i) {
      fastest = std::max(fastest, std::abs(frames[i]["head"]["yaw_deg"].get<double>() -
                                           frames[i - 1]["head"]["yaw_deg"].get<double>()) /
                                      kDt);
    }
    EXPECT_NEAR(fastest, speed, 0.05 * speed);
  }
}

// R37: a target beyond the eyes' reach is looked at as far as they go, ARRIVED only once the
// person turns toward it.
TEST(TrackedHeadTest, ATargetOutOfReachArrivesOnlyWhenThePersonTurns) {
  Scene scene = baseScene(3.0);
  scene.characters.push_back(person("user", false));
  for (int k = 0; k <= 180; ++k) {
    const double t = k * kDt;
    const double yaw = t < 1.5 ? 0.0 : std::min(60.0, (t - 1.5) * 120.0);  // turns at 1.5 s
    addStep(scene, t, cmd::Snapshot::tracking(pose("user", t, kEyes, faceOrientation(yaw, 0.0))));
  }
  Request look;
  look.id = "aside";
  look.requester = "test";
  look.target = Target::location(kEyes + direction(60.0, 0.0) * 2.0);  // 60 deg to the left
  addStep(scene, 0.2, cmd::Immediate{"user", look});
  const Lines lines = run(scene);
  double arrived_t = -1.0;
  for (const Json& e : lines.events) {
    if (e["type"] == "event" && e["request"] == "aside" && e["event"] == "ARRIVED")
      arrived_t = e["t"].get<double>();
  }
  EXPECT_GT(arrived_t, 1.5);  // not while the head faced ahead
  for (const Json& f : lines.of("user")) {
    const double t = f["t"].get<double>();
    if (t > 0.6 && t < 1.5) {  // as far as the eyes reach: their range less the margin
      EXPECT_NEAR(
          f["eyes"]["left"]["yaw_deg"].get<double>() + f["eyes"]["right"]["yaw_deg"].get<double>(),
          2 * 30.0, 2.5);
      EXPECT_EQ(f["phase"], "shifting");
    }
    EXPECT_NEAR(f["head"]["yaw_deg"].get<double>(),
                t < 1.5 ? 0.0 : std::min(60.0, (t - 1.5) * 120.0), 1e-9)
        << "the model never turns a tracked head";
  }
}

// R37 with R20, R21: a head-only user's eyes live: fixational saccades while fixating, and blinks
// at a human rate, over five minutes (the head still, the model choosing looks).
TEST(TrackedHeadTest, HeadOnlyEyesSaccadeAndBlinkAtHumanRates) {
  Scene scene = baseScene(300.0);
  scene.characters.push_back(person("user", false));
  addStep(scene, 0.0, cmd::Snapshot::tracking(pose("user", 0.0, kEyes, faceOrientation(0, 0))));
  const std::vector<Json> frames = run(scene).of("user");
  int blinks = 0, saccades = 0, fixating_frames = 0;
  bool shut = false;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const double lid = frames[i]["lids"]["left"].get<double>();
    if (!shut && lid > 0.9) ++blinks;
    shut = lid > 0.9 ? true : (lid < 0.5 ? false : shut);
    const Json& a = frames[i - 1]["eyes"]["left"];
    const Json& b = frames[i]["eyes"]["left"];
    const double step = std::hypot(b["yaw_deg"].get<double>() - a["yaw_deg"].get<double>(),
                                   b["pitch_deg"].get<double>() - a["pitch_deg"].get<double>());
    EXPECT_LE(step, 700.0 * kDt + 1e-9);  // R25
    if (frames[i]["phase"] == "fixating" && frames[i - 1]["phase"] == "fixating" &&
        frames[i]["look_seq"] == frames[i - 1]["look_seq"]) {
      ++fixating_frames;
      // A saccade's first frame: the eyes move (30 deg/s and more) after a still frame.
      const Json& before = frames[i - 1 > 0 ? i - 2 : 0]["eyes"]["left"];
      const double previous =
          std::hypot(a["yaw_deg"].get<double>() - before["yaw_deg"].get<double>(),
                     a["pitch_deg"].get<double>() - before["pitch_deg"].get<double>());
      if (step / kDt >= 30.0 && previous / kDt < 30.0) ++saccades;
    }
  }
  const double minutes = 300.0 / 60.0;
  // Poisson counts over five minutes: about 85 blinks at 17 a minute, sd 9; 12-22 a minute is
  // 60-110, beyond 2.5 sd of the mean on both sides.
  EXPECT_GE(blinks / minutes, 12.0);
  EXPECT_LE(blinks / minutes, 22.0);
  const double fixating_s = fixating_frames * kDt;
  ASSERT_GT(fixating_s, 60.0);
  EXPECT_GE(saccades / fixating_s, 0.5) << saccades << " saccades in " << fixating_s << " s";
}

// A trace of eye samples: `fixations` (world points, each eye aimed at it from where it
// sits), each held for `hold_s`, a 3-sample saccade between them; nothing from `gap_from` to
// `gap_to`.
struct Trace {
  std::vector<Vec3> fixations;
  double hold_s = 0.6;
  double noise_deg = 0.0;
  double gap_from = 1e9, gap_to = 1e9;
  unsigned seed = 1;
};

void addEyeSamples(Scene& scene, const std::string& who, const Trace& trace, double duration_s) {
  std::mt19937 rng(trace.seed);
  std::normal_distribution<double> noise(0.0, trace.noise_deg);
  const double cycle = trace.hold_s;
  for (int k = 0; k * kDt <= duration_s; ++k) {
    const double t = k * kDt;
    TrackedPose p = pose(who, t, kEyes, faceOrientation(0.0, 0.0));
    if (!(t >= trace.gap_from && t < trace.gap_to)) {
      const std::size_t n = trace.fixations.size();
      const auto index = static_cast<std::size_t>(t / cycle);
      const double into = t - static_cast<double>(index) * cycle;
      Vec3 point = trace.fixations[index % n];
      if (into < 3 * kDt && index > 0) {  // the saccade from the last fixation
        const double s = (into + kDt) / (4 * kDt);
        point = trace.fixations[(index - 1) % n] * (1 - s) + point * s;
      }
      for (auto* eye : {&p.left_eye_dir, &p.right_eye_dir}) {
        const Vec3 from = kEyes + Vec3(eye == &p.left_eye_dir ? 0.032 : -0.032, 0.0, 0.0);
        Vec3 d = glm::normalize(point - from);
        if (trace.noise_deg > 0.0) {
          const double yaw = std::atan2(d.x, d.z) * kDegPerRad + noise(rng);
          const double pitch = std::asin(d.y) * kDegPerRad + noise(rng);
          d = direction(yaw, pitch);
        }
        *eye = d;
      }
    }
    addStep(scene, t, cmd::Snapshot::tracking(std::move(p)));
  }
}

// Another character ahead, a ball to the right and an empty spot to the left: what a person
// looks at, in turn.
Scene privacyScene(const Trace& trace, EyePrivacy privacy) {
  Scene scene = baseScene(8.0);
  CharacterDef other;
  other.id = "carol";
  other.body.position_m = {0.0, 0.0, 2.0};
  other.body.heading_deg = 180.0;
  scene.characters.push_back(other);
  scene.characters.push_back(person("user", true, privacy));
  ObjectState ball;
  ball.id = "ball";
  ball.position_m = {1.0, 1.2, 2.5};
  ball.shape = Sphere{0.12};
  ball.interest = 0.5;
  scene.objects.push_back(ball);
  scene.characters.back().aware_of = {"ball"};
  addEyeSamples(scene, "user", trace, scene.duration_s);
  return scene;
}

Trace meetingTrace() {
  Trace trace;
  trace.fixations = {Vec3(0.0, 1.65, 2.0), Vec3(1.0, 1.2, 2.5),
                     kEyes + direction(-20.0, -5.0) * 3.0};
  return trace;
}

TEST(GazePrivacyTest, NoisyAndCleanTracesOfTheSameFixationsLookTheSame) {
  Trace clean = meetingTrace();
  Trace noisy = clean;
  noisy.noise_deg = 0.1;
  const Lines a = run(privacyScene(clean, EyePrivacy::kFiltered));
  const Lines b = run(privacyScene(noisy, EyePrivacy::kFiltered));
  const std::vector<Json> fa = a.of("user"), fb = b.of("user");
  ASSERT_EQ(fa.size(), fb.size());
  int tracked_looks = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < fa.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(fa[i]["look_seq"], fb[i]["look_seq"]);
    EXPECT_EQ(fa[i]["source"], fb[i]["source"]);
    EXPECT_EQ(fa[i]["phase"], fb[i]["phase"]);
    EXPECT_EQ(fa[i]["focus"]["kind"], fb[i]["focus"]["kind"]);
    EXPECT_EQ(fa[i]["focus"].value("object", ""), fb[i]["focus"].value("object", ""));
    EXPECT_EQ(fa[i]["focus"].value("character", ""), fb[i]["focus"].value("character", ""));
    tracked_looks +=
        fa[i]["source"] == "tracked" && i > 0 && fa[i]["look_seq"] != fa[i - 1]["look_seq"];
    for (const char* side : {"left", "right"}) {
      for (const char* angle : {"yaw_deg", "pitch_deg"}) {
        const double d = std::abs(fa[i]["eyes"][side][angle].get<double>() -
                                  fb[i]["eyes"][side][angle].get<double>());
        worst = std::max(worst, d);
      }
    }
  }
  EXPECT_LT(worst, 0.5);
  EXPECT_GE(tracked_looks, 12);  // 8 s of 0.6 s fixations: each became a look
  // The same events, awareness and contact changes.
  EXPECT_EQ(a.events, b.events);
  // Each kind of fixation was there: at the character, the object and the empty spot.
  std::set<std::string> kinds;
  for (const Json& f : fa) kinds.insert(f["focus"]["kind"].get<std::string>());
  EXPECT_TRUE(kinds.contains("character") && kinds.contains("object") &&
              kinds.contains("location"));
  // RAW shows the samples: there the noise is in the frames.
  const std::vector<Json> ra = run(privacyScene(clean, EyePrivacy::kRaw)).of("user");
  const std::vector<Json> rb = run(privacyScene(noisy, EyePrivacy::kRaw)).of("user");
  int differing = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    differing += std::abs(ra[i]["eyes"]["left"]["yaw_deg"].get<double>() -
                          rb[i]["eyes"]["left"]["yaw_deg"].get<double>()) > 0.02;
  }
  EXPECT_GT(differing, static_cast<int>(ra.size()) / 2);
}

// R38: the hand-over at a dropout (1.5 s to 2.5 s) and the return, for both privacy settings.
TEST(HandoverTest, ModelTakesTheEyesAtTimeoutAndHandsThemBack) {
  for (const EyePrivacy privacy : {EyePrivacy::kRaw, EyePrivacy::kFiltered}) {
    SCOPED_TRACE(privacy == EyePrivacy::kRaw ? "RAW" : "FILTERED");
    Trace trace;
    trace.fixations = {kEyes + direction(15.0, -5.0) * 5.0, kEyes + direction(-15.0, 5.0) * 5.0};
    trace.hold_s = 1.0;
    trace.gap_from = 1.5;
    trace.gap_to = 2.5;
    Scene scene = privacyScene(trace, privacy);
    CharacterDef& user = scene.characters.back();
    user.profile.microsaccade_rate_hz = 0.0;  // the eyes exactly where the samples put them
    user.profile.refixation_range_deg = 0.0;
    const std::vector<Json> frames = run(scene).of("user");
    const double last_sample = 1.5 - kDt;
    double model_at = -1.0, tracked_at = -1.0;
    for (std::size_t i = 1; i < frames.size(); ++i) {
      const double t = frames[i]["t"].get<double>();
      if (model_at < 0 && frames[i]["eye_source"] == "model") model_at = t;
      if (t >= 2.5 && tracked_at < 0 && frames[i]["eye_source"] == "tracked") tracked_at = t;
      for (const char* side : {"left", "right"}) {
        const Json& a = frames[i - 1]["eyes"][side];
        const Json& b = frames[i]["eyes"][side];
        EXPECT_LE(std::hypot(b["yaw_deg"].get<double>() - a["yaw_deg"].get<double>(),
                             b["pitch_deg"].get<double>() - a["pitch_deg"].get<double>()),
                  700.0 * kDt + 1e-9)
            << "at " << t;
      }
    }
    EXPECT_GT(model_at, last_sample + 0.25 - 1e-9);
    EXPECT_LE(model_at, last_sample + 0.25 + kDt + 1e-9);
    EXPECT_NEAR(tracked_at, 2.5, 1e-9);
    // Within handover_s and a tick of the return, the eyes are the samples' (the fixation at
    // 2.5 s is the first direction again).
    for (const Json& f : frames) {
      const double t = f["t"].get<double>();
      if (t < 2.5 + 0.15 + kDt - 1e-9 || t > 2.95) continue;
      const double yaw = 0.5 * (f["eyes"]["left"]["yaw_deg"].get<double>() +
                                f["eyes"]["right"]["yaw_deg"].get<double>());
      EXPECT_NEAR(yaw, 15.0, privacy == EyePrivacy::kRaw ? 0.01 : 1.0) << "at " << t;
      EXPECT_NEAR(f["eyes"]["left"]["pitch_deg"].get<double>(), -5.0,
                  privacy == EyePrivacy::kRaw ? 0.01 : 1.0)
          << "at " << t;
    }
  }
}

// R36: bad poses are refused whole, naming what is wrong, and change nothing.
TEST(TrackedPoseTest, BadPosesAreRefusedAndChangeNothing) {
  World world(WorldDef{1, kTickHz});
  ASSERT_TRUE(testing::addCharacter(world, person("user", true)).ok());
  CharacterDef model;
  model.id = "model";
  ASSERT_TRUE(testing::addCharacter(world, model).ok());
  const TrackedPose good = pose("user", 0.0, kEyes, faceOrientation(10, 0));
  world.step();
  const std::uint64_t before = world.stateHash();
  const auto refused = [&](TrackedPose bad, const std::string& words) {
    cmd::Snapshot snapshot;
    snapshot.tracked_poses = {good, std::move(bad)};
    const CommandResult r = world.apply(snapshot);
    EXPECT_FALSE(r.status.ok());
    EXPECT_NE(r.status.message().find(words), std::string::npos) << r.status.message();
    EXPECT_NE(r.status.message().find("tracked_poses[1]"), std::string::npos) << r.status.message();
    EXPECT_EQ(world.stateHash(), before);  // the good pose beside it did not apply either
  };
  TrackedPose p = good;
  p.head_orientation = {0.0, 0.0, 0.0, 1.01};
  refused(p, "unit quaternion");
  p = good;
  p.head_orientation.x = std::nan("");
  refused(p, "unit quaternion");
  p = good;
  p.head_position_m.y = 2e6;
  refused(p, "head_position_m");
  p = good;
  p.head_position_m.x = std::numeric_limits<double>::infinity();
  refused(p, "head_position_m");
  p = good;
  p.left_eye_dir = Vec3(0.0, 0.0, 0.9);
  refused(p, "left_eye_dir");
  p = good;
  p.right_lid = 1.5;
  refused(p, "right_lid");
  p = good;
  p.t_s = -1.0;
  refused(p, "t_s");
  p = good;
  p.character = "model";
  refused(p, "is not tracked");
  p = good;
  p.character = "nobody";
  refused(p, "not found");
  // Within 1e-3 of unit is taken, and normalised.
  p = good;
  p.head_orientation = {0.0, 0.0, 0.0, 1.0009};
  cmd::Snapshot fine;
  fine.tracked_poses = {p};
  EXPECT_TRUE(world.apply(fine).status.ok());
  EXPECT_NEAR(world.findTrackedPose("user")->head_orientation.w, 1.0, 1e-12);
  // Eyes without the head cannot be tracked.
  CharacterDef eyes_only = person("eyes", true);
  eyes_only.tracking.head = false;
  EXPECT_NE(testing::addCharacter(world, eyes_only).message().find("tracking.eyes needs"),
            std::string::npos);
}

// R36: a tracked character's tracking, pose, hand-over and fixations survive save and restore:
// the restored world goes on exactly as the original.
TEST(TrackedPoseTest, SaveAndRestoreKeepTracking) {
  Trace trace = meetingTrace();
  Scene scene = privacyScene(trace, EyePrivacy::kRaw);
  World world(scene.world);
  ASSERT_FALSE(populateWorld(world, scene).has_value());
  std::size_t next = 0;
  const auto stepTo = [&](World& w, std::int64_t tick, std::size_t& from) {
    while (w.nextTick() <= tick) {
      const double t = static_cast<double>(w.nextTick()) * kDt;
      while (from < scene.script.size() && scene.script[from].at_s <= t + 1e-9)
        EXPECT_TRUE(w.apply(scene.script[from++].command).status.ok());
      w.step();
    }
  };
  stepTo(world, 100, next);
  auto restored = World::restore(world.save());
  ASSERT_TRUE(std::holds_alternative<World>(restored)) << std::get<Status>(restored).message();
  World& copy = std::get<World>(restored);
  EXPECT_EQ(copy.stateHash(), world.stateHash());
  ASSERT_NE(copy.findTracking("user"), nullptr);
  EXPECT_EQ(*copy.findTracking("user"), (Tracking{true, true, EyePrivacy::kRaw}));
  std::size_t copy_next = next;
  stepTo(world, 300, next);
  stepTo(copy, 300, copy_next);
  EXPECT_EQ(copy.stateHash(), world.stateHash());
}

}  // namespace
}  // namespace gazecast
