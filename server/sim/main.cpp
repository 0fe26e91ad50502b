// gazecast-sim: runs a scene file offline and writes its events, awareness changes and
// frames as JSON lines, or a readable summary of the run.
//
// Exit codes: 0 success, 1 I/O error (scene unreadable, output unwritable), 2 malformed
// scene or bad flags.

#include "output.hpp"
#include "plot.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "summary.hpp"
#include "task_pool.hpp"

#include <CLI/CLI.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <variant>

namespace {

constexpr int kExitIo = 1;
constexpr int kExitUsage = 2;

void printError(const std::string& message) { std::cerr << "gazecast-sim: " << message << '\n'; }

// Opens `file` for `path` (--out, --plot) when one is given; false, the error printed, when
// it cannot be written.
bool openOutput(std::ofstream& file, const std::string& path) {
  if (path.empty()) return true;
  file.open(path, std::ios::binary | std::ios::trunc);
  if (!file) printError(path + ": cannot write: " + std::strerror(errno));
  return static_cast<bool>(file);
}

// CLI11's own checks would accept "-1" for an unsigned seed (it wraps) and print the
// largest double in full for an infinite duration; these say plainly what is wrong.
CLI::Validator nonNegativeInteger() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [stop, error] = std::from_chars(text.data(), end, value);
        if (!text.empty() && text[0] != '-' && error == std::errc() && stop == end) return "";
        return "must be an integer in [0, 2^64 - 1], got " + text;
      },
      "UINT");
}

CLI::Validator numberIn(double min_value, bool min_inclusive, double max_value) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool parsed = !text.empty() && end == text.c_str() + text.size();
        const bool above = min_inclusive ? v >= min_value : v > min_value;
        if (parsed && std::isfinite(v) && above && v <= max_value) return "";
        std::ostringstream problem;
        problem << std::setprecision(10) << "must be a number in " << (min_inclusive ? "[" : "(")
                << min_value << ", " << max_value << "], got " << text;
        return problem.str();
      },
      "NUMBER");
}

}  // namespace

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);

  CLI::App app{"Runs a gazecast scene offline and writes its frames and events as JSON lines."};
  // A flag given twice takes its last value, so flags typed after an image's defaults
  // (`podman run gazecast-server --listen ...`) override them.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  std::string scene_path;
  std::uint64_t seed = 0;
  double duration_s = 0.0;
  double tick_hz = 0.0;
  std::string out_path;
  std::string plot_path;
  bool summary_only = false;
  bool paper = false;
  std::string actions_dir;
  int threads = 1;
  app.add_option("scene", scene_path, "Scene file (JSON, see scenes/README.md)")->required();
  CLI::Option* seed_option = app.add_option("--seed", seed, "World seed (overrides the scene's)")
                                 ->check(nonNegativeInteger());
  CLI::Option* duration_option =
      app.add_option("--duration", duration_s, "Seconds to simulate (overrides the scene's)")
          ->check(numberIn(0.0, false, gazecast::kSceneMaxDurationS));
  CLI::Option* tick_option =
      app.add_option("--tick-hz", tick_hz, "Ticks per second (overrides the scene's)")
          ->check(numberIn(gazecast::kMinTickHz, true, gazecast::kMaxTickHz));
  app.add_option("--out", out_path, "Write to FILE instead of standard output");
  app.add_flag("--summary", summary_only, "Print a readable summary instead of JSON lines");
  app.add_option("--plot", plot_path,
                 "Draw every character's eye, head and shoulder angles over the run into FILE "
                 "(SVG, an eye-tracker-style plot); the JSON lines then go only to --out");
  app.add_flag("--paper", paper,
               "Every character with the paper's eyes (the paper preset over its profile: "
               "blinks, fixational movements and the other lifelike rules off)");
  app.add_option("--actions-dir", actions_dir,
                 "Directory of action template JSON files (R33), defined before the scene's own");
  app.add_option("--threads", threads,
                 "Threads stepping each tick's characters side by side (the output is the "
                 "same for any number)")
      ->check(CLI::Range(1, 64));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }

  std::variant<gazecast::Scene, gazecast::SceneFileError> loaded =
      gazecast::loadSceneFile(scene_path);
  if (const auto* error = std::get_if<gazecast::SceneFileError>(&loaded)) {
    printError(error->message);
    return error->kind == gazecast::SceneFileError::Kind::kIo ? kExitIo : kExitUsage;
  }
  gazecast::Scene& scene = std::get<gazecast::Scene>(loaded);
  if (!actions_dir.empty()) {
    auto actions = gazecast::loadActionsDir(actions_dir);
    if (const auto* error = std::get_if<std::string>(&actions)) {
      printError(*error);
      return kExitUsage;
    }
    // Defined first, so a scene's action of the same name replaces the directory's.
    auto& list = std::get<std::vector<gazecast::ActionTemplate>>(actions);
    scene.actions.insert(scene.actions.begin(), list.begin(), list.end());
  }

  gazecast::RunOptions options;
  if (seed_option->count() > 0) options.seed = seed;
  if (duration_option->count() > 0) options.duration_s = duration_s;
  if (tick_option->count() > 0) options.tick_hz = tick_hz;
  options.paper = paper;
  if (threads > 1) options.runner = std::make_shared<gazecast::TaskPool>(threads);
  options.warn = [](const std::string& message) { printError("warning: " + message); };
  std::variant<gazecast::RunSettings, std::string> settings =
      gazecast::resolveRunSettings(scene, options);
  if (const auto* error = std::get_if<std::string>(&settings)) {
    printError(*error);
    return kExitUsage;
  }
  const double run_tick_hz = std::get<gazecast::RunSettings>(settings).world.tick_hz;

  std::ofstream file, plot_file;
  if (!openOutput(file, out_path) || !openOutput(plot_file, plot_path)) return kExitIo;
  std::ostream& out = out_path.empty() ? std::cout : file;
  // With --plot the SVG is the product: JSON lines only when --out asks for them too.
  const bool write_lines = !summary_only && (plot_path.empty() || !out_path.empty());

  gazecast::JsonLinesWriter writer(out, run_tick_hz);
  gazecast::Summary summary(run_tick_hz);
  gazecast::TracePlot plot;
  const gazecast::StepSink sink = [&](const gazecast::StepResult& result) {
    if (summary_only) summary.add(result);
    if (write_lines) writer.write(result);
    if (!plot_path.empty()) plot.add(result);
  };
  if (std::optional<std::string> error = gazecast::runScene(scene, options, sink)) {
    printError(*error);
    return kExitUsage;
  }
  if (summary_only) summary.print(out);
  if (!plot_path.empty()) {
    plot.write(plot_file);
    plot_file.flush();
    if (!plot_file) {
      printError(plot_path + ": write failed");
      return kExitIo;
    }
  }

  out.flush();
  if (!out) {
    printError((out_path.empty() ? std::string("standard output") : out_path) + ": write failed");
    return kExitIo;
  }
  return 0;
}
