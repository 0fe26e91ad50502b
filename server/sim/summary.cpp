#include "summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <numbers>
#include <sstream>

namespace gazecast {
namespace {

constexpr double kHeadCentredDeg = 5.0;

// The per-source and per-kind arrays of CharacterSummary are indexed by these enums.
static_assert(static_cast<std::size_t>(Source::kTracked) + 1 ==
              std::tuple_size_v<decltype(CharacterSummary::seconds_per_source)>);
static_assert(static_cast<std::size_t>(EventKind::kActionCancelled) + 1 ==
              std::tuple_size_v<decltype(CharacterSummary::events_per_kind)>);

std::string targetName(const Frame& frame) {
  if (!frame.has_focus) return "none";
  switch (frame.focus_kind) {
    case TargetKind::kObject:
      return frame.focus_object;
    case TargetKind::kLocal:
      return "local";
    case TargetKind::kCharacter:
      return "character " + frame.focus_character;
    case TargetKind::kLocation:
      break;
  }
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "location [%.2f, %.2f, %.2f]", frame.focus_point.x,
                frame.focus_point.y, frame.focus_point.z);
  return buffer;
}

double pitchDeg(const Vec3& dir) {
  const double horizontal = std::hypot(dir.x, dir.z);
  return std::atan2(dir.y, horizontal) * 180.0 / std::numbers::pi;
}

std::string fixed(double v, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

}  // namespace

Summary::Accumulator& Summary::accumulator(const std::string& character) {
  for (auto& [name, acc] : characters_) {
    if (name == character) return acc;
  }
  characters_.emplace_back(character, Accumulator{});
  return characters_.back().second;
}

void Summary::add(const StepResult& result) {
  for (const Event& event : result.events) {
    ++accumulator(event.character).events_per_kind.at(static_cast<std::size_t>(event.kind));
  }
  for (const Frame& frame : result.frames) {
    Accumulator& acc = accumulator(frame.character);
    ++acc.frames;
    ++acc.frames_per_source.at(static_cast<std::size_t>(frame.source));
    if (std::abs(frame.head_yaw_deg) < kHeadCentredDeg) ++acc.head_centred_frames;
    const double pitch = pitchDeg(frame.gaze_dir);
    const double delta = pitch - acc.pitch_mean_deg;
    acc.pitch_mean_deg += delta / static_cast<double>(acc.frames);
    acc.pitch_m2 += delta * (pitch - acc.pitch_mean_deg);

    auto [it, inserted] = acc.looks.try_emplace(frame.look_seq);
    Look& look = it->second;
    if (inserted) {
      look.target = targetName(frame);
      look.has_focus = frame.has_focus;
      look.look = frame.look;
      look.first_tick = frame.tick;
    }
    look.last_tick = frame.tick;
  }
}

std::vector<CharacterSummary> Summary::characters() const {
  std::vector<CharacterSummary> out;
  for (const auto& [name, acc] : characters_) {
    CharacterSummary s;
    s.character = name;
    s.frames = acc.frames;
    s.seconds = static_cast<double>(acc.frames) / tick_hz_;
    for (std::size_t i = 0; i < acc.frames_per_source.size(); ++i) {
      s.seconds_per_source[i] = static_cast<double>(acc.frames_per_source[i]) / tick_hz_;
    }
    s.events_per_kind = acc.events_per_kind;
    if (acc.frames > 0) {
      s.head_centred_fraction =
          static_cast<double>(acc.head_centred_frames) / static_cast<double>(acc.frames);
      s.gaze_pitch_mean_deg = acc.pitch_mean_deg;
      s.gaze_pitch_sd_deg = std::sqrt(acc.pitch_m2 / static_cast<double>(acc.frames));
    }

    std::map<std::string, int> per_target;
    double total_s = 0.0, glance_s = 0.0, gaze_s = 0.0;
    for (const auto& [seq, look] : acc.looks) {
      ++per_target[look.target];
      if (!look.has_focus) continue;
      const double length_s = static_cast<double>(look.last_tick - look.first_tick) / tick_hz_;
      ++s.looks.count;
      total_s += length_s;
      if (look.look == LookClass::kGlance) {
        ++s.glances.count;
        glance_s += length_s;
      } else {
        ++s.gazes.count;
        gaze_s += length_s;
      }
    }
    const auto mean = [](double sum, int n) { return n > 0 ? sum / n : 0.0; };
    s.looks.mean_s = mean(total_s, s.looks.count);
    s.glances.mean_s = mean(glance_s, s.glances.count);
    s.gazes.mean_s = mean(gaze_s, s.gazes.count);
    s.looks_per_target.assign(per_target.begin(), per_target.end());
    std::stable_sort(s.looks_per_target.begin(), s.looks_per_target.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    out.push_back(std::move(s));
  }
  return out;
}

void Summary::print(std::ostream& out) const {
  const std::vector<CharacterSummary> all = characters();
  if (all.empty()) out << "no characters\n";
  constexpr int kName = 34;
  const auto row = [&](const std::string& name, const std::string& a, const std::string& b) {
    out << "    " << std::left << std::setw(kName) << name << std::right << std::setw(10) << a
        << std::setw(10) << b << '\n';
  };
  for (const CharacterSummary& s : all) {
    out << "character " << s.character << ": " << s.frames << " frames (" << fixed(s.seconds, 3)
        << " s at " << fixed(tick_hz_, 3) << " Hz)\n";

    out << "  time per source\n";
    row("", "s", "%");
    for (std::size_t i = 0; i < s.seconds_per_source.size(); ++i) {
      // R39: only people's characters have tracked looks; the others' summaries stay as they were.
      if (static_cast<Source>(i) == Source::kTracked && s.seconds_per_source[i] == 0.0) continue;
      const double share = s.seconds > 0.0 ? 100.0 * s.seconds_per_source[i] / s.seconds : 0.0;
      row(std::string(toString(static_cast<Source>(i))), fixed(s.seconds_per_source[i], 3),
          fixed(share, 1));
    }

    out << "  looks per target\n";
    row("", "looks", "");
    for (const auto& [target, count] : s.looks_per_target) {
      row(target, std::to_string(count), "");
    }

    out << "  look length (first to last frame)\n";
    row("", "looks", "mean s");
    row("all", std::to_string(s.looks.count), fixed(s.looks.mean_s, 3));
    row("glance", std::to_string(s.glances.count), fixed(s.glances.mean_s, 3));
    row("gaze", std::to_string(s.gazes.count), fixed(s.gazes.mean_s, 3));

    out << "  events\n";
    bool any_event = false;
    for (std::size_t i = 0; i < s.events_per_kind.size(); ++i) {
      if (s.events_per_kind[i] == 0) continue;
      any_event = true;
      row(std::string(toString(static_cast<EventKind>(i))), std::to_string(s.events_per_kind[i]),
          "");
    }
    if (!any_event) row("(none)", "", "");

    out << "  posture\n";
    row("head yaw within 5 deg of centre (%)", fixed(100.0 * s.head_centred_fraction, 1), "");
    row("gaze pitch mean / sd (deg)", fixed(s.gaze_pitch_mean_deg, 2),
        fixed(s.gaze_pitch_sd_deg, 2));
    out << '\n';
  }
}

}  // namespace gazecast
