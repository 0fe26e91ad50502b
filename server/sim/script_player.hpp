#pragma once
/// ScriptPlayer: when each step of a scene's script falls due. The one place that decides
/// it, shared by the simulator (runScene), the service's replay of a scene as calls
/// (scene_calls) and through it the service tests and the Python recorder.

#include "scene.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace gazecast {

class ScriptPlayer {
 public:
  /// `script` sorted by (at_s, file_index), as parseScene leaves it; it must outlive this.
  ScriptPlayer(const std::vector<ScriptStep>& script, double tick_hz);

  /// The steps not yet played that apply before tick `tick` (at_s <= tick / tick_hz), in
  /// order; each step is handed out once.
  std::span<const ScriptStep> dueBefore(std::int64_t tick);
  /// The first tick before which a step not yet played applies; empty when none is left.
  std::optional<std::int64_t> nextDueTick() const;

 private:
  bool isDue(const ScriptStep& step, std::int64_t tick) const;

  const std::vector<ScriptStep>& script_;
  double tick_hz_;
  std::size_t next_ = 0;
};

/// A warning for a script step the world refused or that did nothing ("no object to
/// remove"); empty when the command did what it said.
std::optional<std::string> refusalOf(const Command& command, const CommandResult& result);

}  // namespace gazecast
