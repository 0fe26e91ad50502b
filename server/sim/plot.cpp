#include "plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>

namespace gazecast {
namespace {

constexpr double kWidth = 1200, kLeft = 70, kRight = 20;
constexpr double kPanelHeight = 200, kPanelGap = 34, kTitleHeight = 28;
constexpr std::size_t kMostPointsPerTrace = 4000;  // longer runs are thinned evenly

struct Trace {
  const char* name;
  const char* colour;
  double width;
};

// The colour of a look's band: its channel (R1), lighter for a glance (R10).
const char* bandColour(Source source, LookClass look) {
  const bool glance = look == LookClass::kGlance;
  switch (source) {
    case Source::kImmediate:
      return glance ? "#f9d4d4" : "#f2b8b8";
    case Source::kMonitor:
      return glance ? "#fde7c8" : "#f9d39e";
    case Source::kPeripheral:
      return glance ? "#e3d7f3" : "#cdb8ea";
    case Source::kTracked:  // R39: a person's own fixations
      return glance ? "#d4f0dc" : "#b5e3c2";
    case Source::kUndirected:
      break;
  }
  return glance ? "#e6eef7" : "#d2deec";
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", v);
  return text;
}

}  // namespace

void TracePlot::add(const StepResult& result) {
  for (const Frame& f : result.frames) {
    auto [it, fresh] = samples_.try_emplace(f.character);
    if (fresh) characters_.push_back(f.character);
    const double eye_yaw = 0.5 * (f.left_eye.yaw_deg + f.right_eye.yaw_deg);
    const double eye_pitch = 0.5 * (f.left_eye.pitch_deg + f.right_eye.pitch_deg);
    const double head_yaw = f.shoulder_yaw_deg + f.head_yaw_deg;
    it->second.push_back({f.t, head_yaw + eye_yaw, head_yaw, eye_yaw, f.shoulder_yaw_deg,
                          f.head_pitch_deg + eye_pitch, f.head_pitch_deg, eye_pitch,
                          f.has_lids && std::max(f.left_lid_closure, f.right_lid_closure) > 0.5,
                          f.look_seq, f.has_focus, f.look, f.source});
  }
}

void TracePlot::write(std::ostream& out) const {
  double end_t = 0.0;
  for (const auto& [id, samples] : samples_) {
    if (!samples.empty()) end_t = std::max(end_t, samples.back().t);
  }
  end_t = std::max(end_t, 1e-3);
  const double plot_width = kWidth - kLeft - kRight;
  const double per_character = kTitleHeight + 2 * (kPanelHeight + kPanelGap);
  const double height = 40 + per_character * static_cast<double>(characters_.size()) + 30;
  const auto x = [&](double t) { return kLeft + plot_width * t / end_t; };

  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << kWidth << ' ' << height
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << kLeft
      << "\" y=\"22\" font-size=\"14\">gazecast: eye, head and "
         "shoulder angles over time (deg); bands: looks by channel, lighter = glance; red "
         "ticks: blinks</text>\n";
  // Seconds between time ticks: about ten across the plot.
  const double step_s =
      std::max(0.1, std::pow(10.0, std::floor(std::log10(end_t / 10.0))) *
                        (end_t / std::pow(10.0, std::floor(std::log10(end_t))) > 5 ? 5 : 1));

  double top = 40;
  for (const std::string& id : characters_) {
    const std::vector<Sample>& s = samples_.at(id);
    out << "<text x=\"" << kLeft << "\" y=\"" << top + 18
        << "\" font-size=\"13\" "
           "font-weight=\"bold\">"
        << id << "</text>\n";
    top += kTitleHeight;
    const std::size_t stride = std::max<std::size_t>(1, s.size() / kMostPointsPerTrace + 1);
    for (int panel = 0; panel < 2; ++panel) {
      const bool yaw = panel == 0;
      const double range = yaw ? 180.0 : 60.0;  // the panel spans +-range degrees
      const auto y = [&](double deg) {
        return top + kPanelHeight * (0.5 - std::clamp(deg, -range, range) / (2 * range));
      };
      // Bands: one per look.
      for (std::size_t i = 0; i < s.size();) {
        std::size_t j = i;
        while (j + 1 < s.size() && s[j + 1].look_seq == s[i].look_seq) ++j;
        if (s[i].has_focus) {
          const double end = j + 1 < s.size() ? s[j + 1].t : s[j].t;
          out << "<rect x=\"" << x(s[i].t) << "\" y=\"" << top << "\" width=\""
              << std::max(0.5, x(end) - x(s[i].t)) << "\" height=\"" << kPanelHeight << "\" fill=\""
              << bandColour(s[i].source, s[i].look) << "\"/>\n";
        }
        i = j + 1;
      }
      // Frame, zero line, degree and time ticks.
      out << "<rect x=\"" << kLeft << "\" y=\"" << top << "\" width=\"" << plot_width
          << "\" height=\"" << kPanelHeight << "\" fill=\"none\" stroke=\"#888\"/>\n";
      const double tick_deg = yaw ? 45.0 : 20.0;
      for (double d = -range; d <= range + 1e-9; d += tick_deg) {
        out << "<line x1=\"" << kLeft - 4 << "\" x2=\"" << kLeft + plot_width << "\" y1=\"" << y(d)
            << "\" y2=\"" << y(d) << "\" stroke=\"" << (d == 0 ? "#999" : "#e4e4e4")
            << "\"/><text x=\"" << kLeft - 8 << "\" y=\"" << y(d) + 4 << "\" text-anchor=\"end\">"
            << number(d) << "</text>\n";
      }
      for (double t = 0; t <= end_t + 1e-9; t += step_s) {
        out << "<text x=\"" << x(t) << "\" y=\"" << top + kPanelHeight + 13
            << "\" text-anchor=\"middle\">" << number(t) << " s</text>\n";
      }
      out << "<text x=\"12\" y=\"" << top + kPanelHeight / 2 << "\" transform=\"rotate(-90 12 "
          << top + kPanelHeight / 2 << ")\" text-anchor=\"middle\">" << (yaw ? "yaw" : "pitch")
          << " (deg)</text>\n";
      // Traces.
      static constexpr Trace kYaw[] = {{"gaze", "#1f4e9c", 1.6},
                                       {"head", "#d0731b", 1.4},
                                       {"eyes in head", "#2b9a48", 1.0},
                                       {"shoulders", "#7a4fa0", 1.0}};
      static constexpr Trace kPitch[] = {
          {"gaze", "#1f4e9c", 1.6}, {"head", "#d0731b", 1.4}, {"eyes in head", "#2b9a48", 1.0}};
      const std::size_t traces = yaw ? 4 : 3;
      for (std::size_t k = 0; k < traces; ++k) {
        const Trace& trace = yaw ? kYaw[k] : kPitch[k];
        const auto value = [&](const Sample& v) {
          if (yaw) {
            const double values[] = {v.gaze_yaw, v.head_yaw, v.eye_yaw, v.shoulder_yaw};
            return values[k];
          }
          const double values[] = {v.gaze_pitch, v.head_pitch, v.eye_pitch};
          return values[k];
        };
        out << "<polyline fill=\"none\" stroke=\"" << trace.colour << "\" stroke-width=\""
            << trace.width << "\" points=\"";
        for (std::size_t i = 0; i < s.size(); i += stride) {
          out << number(x(s[i].t)) << ',' << number(y(value(s[i]))) << ' ';
        }
        out << "\"/>\n";
        out << "<line x1=\"" << kLeft + 10 + 110 * static_cast<double>(k) << "\" x2=\""
            << kLeft + 30 + 110 * static_cast<double>(k) << "\" y1=\"" << top + 12 << "\" y2=\""
            << top + 12 << "\" stroke=\"" << trace.colour << "\" stroke-width=\"2\"/><text x=\""
            << kLeft + 34 + 110 * static_cast<double>(k) << "\" y=\"" << top + 16 << "\">"
            << trace.name << "</text>\n";
      }
      if (yaw) {
        for (std::size_t i = 0; i < s.size(); ++i) {
          if (s[i].blink && (i == 0 || !s[i - 1].blink)) {
            out << "<line x1=\"" << x(s[i].t) << "\" x2=\"" << x(s[i].t) << "\" y1=\"" << top
                << "\" y2=\"" << top + 8 << "\" stroke=\"#d22\" stroke-width=\"2\"/>\n";
          }
        }
      }
      top += kPanelHeight + kPanelGap;
    }
  }
  out << "</svg>\n";
}

}  // namespace gazecast
