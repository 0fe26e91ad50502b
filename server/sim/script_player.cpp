#include "script_player.hpp"

#include <cmath>

namespace gazecast {

ScriptPlayer::ScriptPlayer(const std::vector<ScriptStep>& script, double tick_hz)
    : script_(script), tick_hz_(tick_hz) {}

bool ScriptPlayer::isDue(const ScriptStep& step, std::int64_t tick) const {
  return step.at_s <= static_cast<double>(tick) / tick_hz_ + kSceneTimeEpsilonS;
}

std::span<const ScriptStep> ScriptPlayer::dueBefore(std::int64_t tick) {
  const std::size_t first = next_;
  while (next_ < script_.size() && isDue(script_[next_], tick)) ++next_;
  return std::span(script_).subspan(first, next_ - first);
}

std::optional<std::int64_t> ScriptPlayer::nextDueTick() const {
  if (next_ == script_.size()) return std::nullopt;
  // A guess from below, then the same test dueBefore makes, so the two always agree.
  auto tick = std::max<std::int64_t>(
      0, static_cast<std::int64_t>(std::floor(script_[next_].at_s * tick_hz_)) - 1);
  while (!isDue(script_[next_], tick)) ++tick;
  return tick;
}

std::optional<std::string> refusalOf(const Command& command, const CommandResult& result) {
  if (!result.status.ok()) return result.status.message();
  const auto* snapshot = std::get_if<cmd::Snapshot>(&command);
  if (snapshot == nullptr || snapshot->removed_ids.empty()) return std::nullopt;
  if (std::get<SnapshotResult>(result.value).removed == snapshot->removed_ids.size()) {
    return std::nullopt;
  }
  return "no object \"" + snapshot->removed_ids.front() + "\" to remove";
}

}  // namespace gazecast
