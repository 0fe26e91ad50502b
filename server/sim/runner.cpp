#include "runner.hpp"

#include "gazecast/world.hpp"

#include <cmath>
#include <iostream>
#include <map>
#include <type_traits>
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
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (Error error = world.upsertObject(scene.objects[i])) {
      return scene.source + ": /objects/" + std::to_string(i) + ": " + *error;
    }
  }
  for (std::size_t i = 0; i < scene.characters.size(); ++i) {
    if (Error error = world.addCharacter(scene.characters[i])) {
      return scene.source + ": /characters/" + std::to_string(i) + ": " + *error;
    }
  }
  return std::nullopt;
}

namespace {

class SceneRun {
 public:
  SceneRun(const Scene& scene, const RunSettings& settings, const RunOptions& options)
      : scene_(scene), settings_(settings), world_(settings.world) {
    warn_ = options.warn ? options.warn : [](const std::string& message) {
      std::cerr << "warning: " << message << '\n';
    };
  }

  std::optional<std::string> build() { return populateWorld(world_, scene_); }

  void run(const StepSink& sink) {
    const double tick_hz = settings_.world.tick_hz;
    std::size_t next_step = 0;
    for (std::int64_t n = 0; n <= settings_.last_tick; ++n) {
      const double t = static_cast<double>(n) / tick_hz;
      while (next_step < scene_.script.size() &&
             scene_.script[next_step].at_s <= t + kSceneTimeEpsilonS) {
        apply(scene_.script[next_step]);
        ++next_step;
      }
      sink(world_.step());
    }
    StepResult shutdown;
    shutdown.tick = settings_.last_tick;
    shutdown.t = static_cast<double>(settings_.last_tick) / tick_hz;
    shutdown.events = world_.cancelAll();
    if (!shutdown.events.empty()) sink(shutdown);
  }

 private:
  void apply(const ScriptStep& step) {
    const auto warnIf = [&](const std::string* error) {
      if (error != nullptr) warn_(stepPlace(scene_, step) + ": " + *error);
    };
    std::visit(
        [&](const auto& action) {
          using T = std::decay_t<decltype(action)>;
          if constexpr (std::is_same_v<T, ScriptStep::Immediate>) {
            auto outcome = world_.submitImmediate(action.character, action.request);
            warnIf(std::get_if<std::string>(&outcome));
          } else if constexpr (std::is_same_v<T, ScriptStep::Monitor>) {
            auto outcome = world_.submitMonitor(action.character, action.request);
            warnIf(std::get_if<std::string>(&outcome));
          } else if constexpr (std::is_same_v<T, ScriptStep::Purge>) {
            auto outcome = world_.purge(action.character, action.filter);
            warnIf(std::get_if<std::string>(&outcome));
          } else if constexpr (std::is_same_v<T, ScriptStep::SetObject>) {
            const Error error = world_.upsertObject(action.object);
            warnIf(error ? &*error : nullptr);
          } else if constexpr (std::is_same_v<T, ScriptStep::RemoveObject>) {
            if (!world_.removeObject(action.id)) {
              warn_(stepPlace(scene_, step) + ": no object \"" + action.id + "\" to remove");
            }
          } else if constexpr (std::is_same_v<T, ScriptStep::SetBody>) {
            setBody(action, step);
          } else {
            static_assert(std::is_same_v<T, ScriptStep::SetControllers>);
            const Error error = world_.setControllers(action.character, action.controllers);
            warnIf(error ? &*error : nullptr);
          }
        },
        step.action);
  }

  void setBody(const ScriptStep::SetBody& action, const ScriptStep& step) {
    // Keys the step leaves out keep the body's current (dead-reckoned) values.
    const BodyPose next = action.applyTo(*world_.findBody(action.character));
    if (Error error = world_.setBody(action.character, next)) {
      warn_(stepPlace(scene_, step) + ": " + *error);
    }
  }

  const Scene& scene_;
  RunSettings settings_;
  World world_;
  std::function<void(const std::string&)> warn_;
};

}  // namespace

std::variant<RunSettings, std::string> resolveRunSettings(const Scene& scene,
                                                          const RunOptions& options) {
  RunSettings settings;
  settings.world = scene.world;
  settings.duration_s = scene.duration_s;
  if (options.seed) settings.world.seed = *options.seed;
  if (options.tick_hz) {
    const double hz = *options.tick_hz;
    if (!std::isfinite(hz) || hz < kSceneMinTickHz || hz > kSceneMaxTickHz) {
      return "tick rate must be in [" + shortNumber(kSceneMinTickHz) + ", " +
             shortNumber(kSceneMaxTickHz) + "] Hz, got " + shortNumber(hz);
    }
    settings.world.tick_hz = hz;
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

std::optional<std::string> runScene(const Scene& scene, const RunOptions& options,
                                    const StepSink& sink) {
  std::variant<RunSettings, std::string> settings = resolveRunSettings(scene, options);
  if (auto* error = std::get_if<std::string>(&settings)) return *error;
  SceneRun run(scene, std::get<RunSettings>(settings), options);
  if (std::optional<std::string> error = run.build()) return error;
  run.run(sink);
  return std::nullopt;
}

}  // namespace gazecast
