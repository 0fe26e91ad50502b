// The fidelity report: every R20-R25 measure beside its human reference.

#include "commands.hpp"
#include "common/geometry.hpp"
#include "measures.hpp"
#include "motor/gaze_motor.hpp"
#include "runner.hpp"
#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

namespace gazecast::fidelity {
namespace {

constexpr double kIdleHz = 60.0;

Scene loadShipped(const std::string& file) {
  auto loaded = loadSceneFile(std::string(GAZECAST_SOURCE_DIR) + "/scenes/" + file);
  if (auto* error = std::get_if<SceneFileError>(&loaded)) throw std::runtime_error(error->message);
  return std::get<Scene>(std::move(loaded));
}

Scene withoutFixationalMovements(Scene scene) {
  for (auto& c : scene.characters) {
    c.profile.microsaccade_rate_hz = 0;
    c.profile.refixation_range_deg = 0;
  }
  return scene;
}

double median(std::vector<double> v) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

Walk walk(const Scene& scene, std::uint64_t seed, std::optional<double> tick_hz) {
  RunOptions options;
  options.seed = seed;
  options.tick_hz = tick_hz;
  options.warn = [](const std::string& w) { throw std::runtime_error(w); };
  Walk w;
  std::ostringstream looks;
  std::vector<Frame> tick_frames;
  const double hz = tick_hz.value_or(scene.world.tick_hz);
  options.inspect = [&](const World& world) {
    for (const Frame& f : tick_frames) {
      if (f.source != Source::kUndirected || !f.has_focus || f.focus_kind != TargetKind::kObject) {
        continue;
      }
      BodyPose body = *world.findBody(f.character);
      body.position_m -= body.velocity_m_s / hz;  // back to the frame's tick
      const Vec3 eye = GazeMotor::eyeCentre(body);
      w.behind +=
          glm::dot(f.focus_point - eye, geom::directionOf(body.heading_deg, 0)) < 0.3 - 1e-9;
    }
  };
  if (runScene(scene, options, [&](const StepResult& r) {
        tick_frames = r.frames;
        for (const Frame& f : r.frames) {
          if (f.character == scene.characters[0].id) w.frames.push_back(f);
          looks << f.tick << ' ' << f.character << ' ' << f.look_seq << ' ' << toString(f.source)
                << ' ' << toString(f.look) << ' ' << f.focus_object << ' '
                << (f.phase == Phase::kFixating) << '\n';
        }
        for (const Event& e : r.events) {
          looks << e.tick << ' ' << e.request << ' ' << toString(e.kind) << '\n';
        }
      })) {
    throw std::runtime_error("the scene did not run");
  }
  w.looks = looks.str();
  return w;
}

std::vector<Frame> idleRun(std::uint64_t seed, double seconds, const char* preset,
                           double p_look_around) {
  using namespace gazecast::testing;
  World world(WorldDef{seed, kIdleHz});
  for (int i = 0; i < 8; ++i) {
    const double a = geom::toRad(-80.0 + 20.0 * i);
    ObjectState o;
    o.id = numbered("o", static_cast<std::size_t>(i));
    o.position_m = {4 * std::sin(a), 1.2 + 0.2 * (i % 3), 4 * std::cos(a)};
    o.shape = Sphere{0.2};
    o.interest = 0.8;
    if (!putObject(world, o).ok()) throw std::runtime_error("idle run: object refused");
  }
  CharacterDef def;
  def.id = "c";
  def.profile = *presetProfile(preset);
  def.profile.p_look_around = p_look_around;
  def.controllers = defaultControllers();
  if (!addCharacter(world, def).ok()) throw std::runtime_error("idle run: character refused");
  std::vector<Frame> frames;
  const auto ticks = static_cast<int>(seconds * kIdleHz);
  for (int t = 0; t <= ticks; ++t) frames.push_back(world.step().frames.at(0));
  return frames;
}

std::vector<Blink> blinksOf(const std::vector<Frame>& frames, const Profile& p, double dt_s) {
  std::vector<Blink> blinks;
  bool in = false;
  for (const Frame& f : frames) {
    const double follow =
        std::clamp(p.lid_pitch_follow * std::max(0.0, -f.left_eye.pitch_deg), 0.0, 1.0);
    const double blink_part = follow >= 1.0 ? 0.0 : (f.left_lid_closure - follow) / (1.0 - follow);
    const bool closed = blink_part > 1e-9;
    if (closed && !in) blinks.push_back({f.t, 0.0});
    if (closed) blinks.back().duration_s = f.t - blinks.back().start_s + dt_s;
    in = closed;
  }
  if (in) blinks.pop_back();  // one still under way when the run ends has no length yet
  return blinks;
}

EvokedBlinks evokedBlinks(const std::vector<Frame>& frames, const Profile& p, double dt_s) {
  const Vec3 eye = GazeMotor::eyeCentre(BodyPose{});  // idleRun's character stands still
  const std::vector<Blink> blinks = blinksOf(frames, p, dt_s);
  EvokedBlinks r;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    if (f.look_seq == frames[i - 1].look_seq || !f.has_focus) continue;
    if (geom::angleBetweenDeg(f.gaze_dir, f.focus_point - eye) <= p.gaze_evoked_blink_deg) continue;
    ++r.large_shifts;
    r.with_blink += std::any_of(blinks.begin(), blinks.end(), [&](const Blink& b) {
      return b.start_s >= f.t && b.start_s <= f.t + 0.05 + dt_s;
    });
  }
  return r;
}

std::vector<Row> report(int seeds) {
  const Profile p;
  std::vector<Row> rows;
  const auto row = [&](std::string measure, double value, double low, double high, std::string unit,
                       std::string human, std::string source) {
    rows.push_back({std::move(measure), value, low, high, std::move(unit), std::move(human),
                    std::move(source)});
  };
  const auto n = static_cast<std::uint64_t>(seeds);

  // R20 blinks, at rest and with large shifts.
  double fewest = 1e9, most = 0, total = 0, shortest = 1e9, longest = 0, gap = 0;
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    const auto frames = idleRun(seed, 60.0, "default", 0.0);
    const auto blinks = blinksOf(frames, p, 1.0 / kIdleHz);
    const auto count = static_cast<double>(blinks.size());
    fewest = std::min(fewest, count);
    most = std::max(most, count);
    total += count;
    double last = 0.0;
    for (const Blink& b : blinks) {
      shortest = std::min(shortest, b.duration_s);
      longest = std::max(longest, b.duration_s);
      gap = std::max(gap, b.start_s - last);
      last = b.start_s;
    }
    gap = std::max(gap, frames.back().t - last);
  }
  const std::string bentivoglio = "Bentivoglio et al. 1997";
  row("blinks a minute at rest, fewest of the runs", fewest, 12, 22, "/min",
      "17 at rest (26 talking, 4.5 reading)", bentivoglio);
  row("blinks a minute at rest, most of the runs", most, 12, 22, "/min", "17 at rest", bentivoglio);
  row("blinks a minute at rest, mean", total / static_cast<double>(n), 12, 22, "/min", "17 at rest",
      bentivoglio);
  row("blink length, shortest", shortest, 0.15, 0.4, "s", "0.1-0.4 s, closing faster",
      "docs/model.md R20");
  row("blink length, longest", longest, 0.15, 0.4, "s", "0.1-0.4 s", "docs/model.md R20");
  row("longest time without a blink", gap, 0, 10, "s", "irregular, rarely over 10 s", bentivoglio);
  EvokedBlinks evoked;
  for (std::uint64_t seed = 1; seed <= std::min<std::uint64_t>(n, 10); ++seed) {
    const EvokedBlinks e = evokedBlinks(idleRun(seed, 60.0, "default", 0.9), p, 1.0 / kIdleHz);
    evoked.large_shifts += e.large_shifts;
    evoked.with_blink += e.with_blink;
  }
  row("shifts over 30 deg with a blink within 50 ms",
      evoked.large_shifts > 0 ? double(evoked.with_blink) / evoked.large_shifts : 0.0, 0.5, 1.0,
      "share", "lid activity on 97 % of shifts over 33 deg", "Evinger et al. 1994");

  // R21 fixational movements and R24, R22 over the columns walks.
  double frozen = 0, head_in_body = 0;
  std::vector<double> fixations;
  long ahead_frames = 0, ahead_beyond_60 = 0;
  int behind = 0, changed_looks = 0;
  for (const char* file : {"columns.json", "columns-looks-ahead.json"}) {
    const Scene scene = loadShipped(file);
    const Scene still = withoutFixationalMovements(scene);
    const double dt = 1.0 / scene.world.tick_hz;
    const bool looks_ahead = std::string(file) == "columns-looks-ahead.json";
    for (std::uint64_t seed = 1; seed <= n; ++seed) {
      const Walk w = walk(scene, seed);
      frozen = std::max(frozen, longestStillS(w.frames, dt));
      const auto f = fixationsS(w.frames, dt);
      fixations.insert(fixations.end(), f.begin(), f.end());
      for (const Frame& frame : w.frames) {
        const double yaw = std::abs(frame.shoulder_yaw_deg + frame.head_yaw_deg);
        head_in_body = std::max(head_in_body, yaw);
        if (looks_ahead) {
          ++ahead_frames;
          ahead_beyond_60 += yaw > 60.0;
        }
      }
      behind += w.behind;
      changed_looks += walk(still, seed).looks != w.looks;
    }
  }
  row("longest frozen stare (every joint within 0.1 deg), columns walks", frozen, 0, 1.5, "s",
      "never: several saccades a second", "issue 11; Martinez-Conde et al. 2009");
  row("median fixation between saccades (eye over 30 deg/s), columns walks", median(fixations), 0.2,
      0.5, "s", "0.2-0.4 s", "issue 11");
  row("columns runs whose looks change without fixational movements", changed_looks, 0, 0, "runs",
      "none: R21 moves the eyes only", "docs/model.md R21");
  row("largest head-in-body yaw, columns walks", head_in_body, 0, 90, "deg",
      "no looking back over the shoulder", "docs/model.md R24");
  row("looks-ahead frames with the head beyond 60 deg",
      ahead_frames ? double(ahead_beyond_60) / double(ahead_frames) : 0.0, 0, 0.02, "share", "rare",
      "issue 11");
  row("frames of an undirected look at an object behind the eyes", behind, 0, 0, "frames", "none",
      "docs/model.md R24");

  // R22 the eye-head split.
  double head_at_15 = 0, largest_step = 0, eyes_least = 1e9, eyes_most = 0, share_25 = 0,
         share_60 = 0, previous = 0;
  for (double yaw = 10; yaw <= 90; yaw += 5) {
    const EyeHeadSplit s = eyeHeadSplit(yaw, p);
    if (yaw <= 15) head_at_15 = std::max(head_at_15, std::abs(s.head_share * yaw));
    if (yaw == 25) share_25 = s.head_share;
    if (yaw == 60) share_60 = s.head_share;
    if (yaw >= 30) {
      eyes_least = std::min(eyes_least, s.eyes_off_deg);
      eyes_most = std::max(eyes_most, s.eyes_off_deg);
    }
    largest_step = std::max(largest_step, std::abs(s.head_share - previous));
    previous = s.head_share;
  }
  const std::string freedman = "Freedman & Sparks 1997; Stahl 1999";
  row("head yaw for shifts up to 15 deg", head_at_15, 0, 1, "deg", "no head movement", freedman);
  row("head share of a 25 deg shift", share_25, 0.2, 0.6, "share", "0.2-0.6", freedman);
  row("head share of a 60 deg shift", share_60, 0.5, 0.9, "share", "0.5-0.9", freedman);
  row("largest change of head share, shifts 5 deg apart", largest_step, 0, 0.25, "share",
      "rises smoothly", freedman);
  row("eyes off the head's centre after 30-90 deg shifts, least", eyes_least, 3, 15, "deg",
      "3-15 deg toward the target", "Freedman & Sparks 1997; Fuller 1992");
  row("eyes off the head's centre after 30-90 deg shifts, most", eyes_most, 3, 15, "deg",
      "3-15 deg", "Freedman & Sparks 1997; Fuller 1992");

  // R23 large shifts.
  double at_limit = 0, worst_arrival_error = 0, peak_60 = 0, peak_160 = 0;
  bool opposite = false;
  for (const double yaw : {60.0, 120.0, 160.0}) {
    const LargeShift s = largeShift(yaw, p);
    if (yaw == 60.0) peak_60 = s.head_peak_deg_s;
    if (yaw == 160.0) peak_160 = s.head_peak_deg_s;
    if (yaw >= 120.0) {
      at_limit = std::max(at_limit, s.eyes_at_limit_s);
      const double allowed = 0.003 * yaw + 0.1;
      row("gaze on target after a " + std::to_string(static_cast<int>(yaw)) + " deg shift",
          s.on_target_s, 0, allowed, "s", "within 3 ms x amplitude + 100 ms",
          "Guitton & Volle 1987");
    }
    worst_arrival_error =
        std::max(worst_arrival_error, s.arrived_s < 0 ? 180.0 : s.arrived_error_deg);
    opposite = opposite || s.opposite;
  }
  row("eyes at 38 deg or more in 120 and 160 deg shifts, longest", at_limit, 0, 0.15, "s",
      "the eyes wait at their limit briefly", "Guitton & Volle 1987");
  row("gaze error when ARRIVED, worst of 60-160 deg shifts", worst_arrival_error, 0, 0.999, "deg",
      "on target", "docs/model.md R23");
  row("head peak speed, 160 over 60 deg shift", peak_60 > 0 ? peak_160 / peak_60 : 0, 1.2, 100,
      "ratio", "grows with the shift", "Zangemeister et al. 1981");
  row("shifts with eyes and head setting off in opposite directions", opposite, 0, 0, "count",
      "never", "Guitton & Volle 1987");

  // R25 eye speed and pursuit.
  double fastest = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(GAZECAST_SOURCE_DIR) + "/scenes")) {
    if (entry.path().extension() != ".json") continue;
    const Scene scene = loadShipped(entry.path().filename().string());
    for (const double hz : {60.0, 250.0, 1000.0}) {
      std::map<std::string, std::vector<Frame>> by_character;
      RunOptions options;
      options.seed = 1;
      options.tick_hz = hz;
      options.warn = [](const std::string&) {};
      runScene(scene, options, [&](const StepResult& r) {
        for (const Frame& f : r.frames) by_character[f.character].push_back(f);
      });
      for (const auto& [id, frames] : by_character) {
        fastest = std::max(fastest, fastestEyeDegS(frames, 1.0 / hz));
      }
    }
  }
  row("fastest eye in any frame, every shipped scene at 60, 250, 1000 Hz", fastest, 0, 700, "deg/s",
      "peak saccade speed about 700 deg/s", "R13; docs/model.md R25");
  const Pursuit slow = pursue(40.0, 1.0 / 250.0, p), fast = pursue(250.0, 1.0 / 250.0, p);
  row("smooth pursuit speed, a 250 deg/s target", fast.fastest_smooth_deg_s, 0,
      p.pursuit_max_deg_s + 1, "deg/s", "up to about 100 deg/s", "Meyer, Lasker & Robinson 1985");
  row("catch-up saccades following a 250 deg/s target", fast.catch_up_saccades, 1, 1000, "count",
      "catch-up saccades beyond pursuit speed", "Meyer, Lasker & Robinson 1985");
  row("catch-up saccades following a 40 deg/s target", slow.catch_up_saccades, 0, 0, "count",
      "smooth, no saccades", "Meyer, Lasker & Robinson 1985");

  // R13 stays.
  const MainSequence ms = mainSequence(p);
  row("main sequence: duration at 0 deg", ms.intercept_ms, 16, 26, "ms", "21 ms",
      "R13 (the main sequence)");
  row("main sequence: duration per degree", ms.slope_ms_per_deg, 1.7, 2.7, "ms/deg", "2.2 ms/deg",
      "R13 (the main sequence)");
  return rows;
}

}  // namespace gazecast::fidelity
