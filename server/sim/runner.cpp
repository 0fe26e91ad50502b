#include "runner.hpp"

#include "script_player.hpp"

#include "gazecast/world.hpp"

#include <cmath>
#include <iostream>
#include <utility>
#include <variant>

namespace gazecast {
namespace {

std::string shortNumber(double v) {
  std::string s = std::to_string(v);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

}  // namespace

std::optional<std::string> populateWorld(World& world, const Scene& scene) {
  for (const PlacedCommand& setup : setupCommands(scene)) {
    if (CommandResult r = world.apply(setup.command); !r.status.ok()) {
      return setup.place + ": " + r.status.message();
    }
  }
  return std::nullopt;
}

namespace {

class SceneRun {
 public:
  SceneRun(const Scene& scene, const RunSettings& settings, const RunOptions& options)
      : scene_(scene), settings_(settings), world_(settings.world), inspect_(options.inspect) {
    world_.setTaskRunner(options.runner);
    warn_ = options.warn ? options.warn : [](const std::string& message) {
      std::cerr << "warning: " << message << '\n';
    };
  }

  std::optional<std::string> build() { return populateWorld(world_, scene_); }

  void run(const StepSink& sink) {
    ScriptPlayer player(scene_.script, settings_.world.tick_hz);
    for (std::int64_t n = 0; n <= settings_.last_tick; ++n) {
      for (const ScriptStep& step : player.dueBefore(n)) {
        if (auto refusal = refusalOf(step.command, world_.apply(step.command))) {
          warn_(stepPlace(scene_, step) + ": " + *refusal);
        }
      }
      sink(world_.step());
      if (inspect_) inspect_(world_);
    }
    const StepResult shutdown = world_.end();
    if (!shutdown.events.empty() || !shutdown.awareness.empty()) sink(shutdown);
  }

 private:
  const Scene& scene_;
  RunSettings settings_;
  World world_;
  std::function<void(const std::string&)> warn_;
  std::function<void(const World&)> inspect_;
};

}  // namespace

std::variant<RunSettings, std::string> resolveRunSettings(const Scene& scene,
                                                          const RunOptions& options) {
  RunSettings settings;
  settings.world = scene.world;
  settings.duration_s = scene.duration_s;
  if (options.seed) settings.world.seed = *options.seed;
  if (options.tick_hz) {
    settings.world.tick_hz = *options.tick_hz;
    if (Status s = checkWorldDef(settings.world); !s.ok()) {
      return s.message() + " Hz, got " + shortNumber(*options.tick_hz);
    }
  }
  if (options.duration_s) {
    const double d = *options.duration_s;
    if (!std::isfinite(d) || d <= 0.0 || d > kSceneMaxDurationS) {
      return "duration must be in (0, " + shortNumber(kSceneMaxDurationS) + "] s, got " +
             shortNumber(d);
    }
    settings.duration_s = d;
  }
  // The epsilon keeps e.g. 0.1 s at 60 Hz (5.999999... ticks) from losing its last tick.
  settings.last_tick = static_cast<std::int64_t>(
      std::floor(settings.duration_s * settings.world.tick_hz + kSceneTimeEpsilonS));
  return settings;
}

Scene withPaperEyes(Scene scene) {
  for (CharacterDef& c : scene.characters) overlayPreset(c.profile, "paper");
  for (ScriptStep& step : scene.script) {
    if (auto* set = std::get_if<cmd::SetProfile>(&step.command); set && set->base) {
      overlayPreset(*set->base, "paper");
    }
  }
  return scene;
}

std::optional<std::string> runScene(const Scene& scene, const RunOptions& options,
                                    const StepSink& sink) {
  if (options.paper) {
    RunOptions lifelike_off = options;
    lifelike_off.paper = false;
    return runScene(withPaperEyes(scene), lifelike_off, sink);
  }
  std::variant<RunSettings, std::string> settings = resolveRunSettings(scene, options);
  if (auto* error = std::get_if<std::string>(&settings)) return *error;
  SceneRun run(scene, std::get<RunSettings>(settings), options);
  if (std::optional<std::string> error = run.build()) return error;
  run.run(sink);
  return std::nullopt;
}

}  // namespace gazecast
