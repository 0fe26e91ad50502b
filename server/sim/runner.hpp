#pragma once
/// Runs a scene offline: builds a World from it, applies the script at its times and hands
/// every tick's StepResult to a sink.

#include "scene.hpp"

#include "gazecast/task_runner.hpp"
#include "gazecast/types.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>

namespace gazecast {

/// Overrides of the scene's own settings (e.g. from the command line).
struct RunOptions {
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;  ///< [Limit: > 0]
  std::optional<double> tick_hz;     ///< [Limit: 1..1000]
  /// Every character with the paper's eyes (`--paper`): the `paper` preset over its profile
  /// and over every profile a script step sets, so R20-R25 are off whatever the preset.
  bool paper = false;
  /// Receives warnings about script steps the world refused (the message names the step);
  /// they go to std::cerr when this is empty.
  std::function<void(const std::string&)> warn;
  /// Called after every tick with the world as it stands (e.g. for World::stateHash).
  std::function<void(const World&)> inspect;
  /// Threads for each tick's characters (`--threads`); the output is the same without.
  std::shared_ptr<TaskRunner> runner;
};

/// The settings a run actually uses: the scene's, with the overrides applied.
struct RunSettings {
  WorldDef world;
  double duration_s = 0.0;
  std::int64_t last_tick = 0;  ///< ticks 0..last_tick inclusive are computed
};

/// The scene's settings with `options` applied, or an error naming the bad override.
std::variant<RunSettings, std::string> resolveRunSettings(const Scene& scene,
                                                          const RunOptions& options);

/// Adds the scene's objects and characters (with their controllers and awareness) to
/// `world`; the script is not played. An error names the scene entry the world refused.
std::optional<std::string> populateWorld(World& world, const Scene& scene);

using StepSink = std::function<void(const StepResult&)>;

/// Runs ticks 0..floor(duration_s * tick_hz). Before tick n it applies every script step
/// with at_s <= n / tick_hz. After the last tick it ends the world (World::end) and
/// hands those CANCELLED events to the sink as one more StepResult of the last tick, with
/// no frames. Returns an error, having run nothing, when the options are invalid or the
/// world refuses the scene's objects or characters.
/// The scene with the paper's eyes for every character (RunOptions::paper).
Scene withPaperEyes(Scene scene);

std::optional<std::string> runScene(const Scene& scene, const RunOptions& options,
                                    const StepSink& sink);

}  // namespace gazecast
