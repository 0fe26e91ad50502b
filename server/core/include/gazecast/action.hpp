#pragma once
/// R33 Action templates: actions tagged with attention requests (the paper's "Simple Actions"). A
/// designer divides an action into periods and tags the start of each with requests on the action's
/// named targets; whoever starts the action binds those names to objects, characters or
/// places and gets the gaze without asking for it. R34's `react` controller starts one on
/// an approaching object.

#include "gazecast/status.hpp"
#include "gazecast/types.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gazecast {

/// One request a period's start makes, on one of the action's targets.
struct ActionRequest {
  enum class Kind : std::uint8_t { kImmediate, kMonitor, kPurge };
  Kind kind = Kind::kImmediate;
  /// A target name of the action; a purge without one removes all the action's monitors.
  std::string target;
  Glance glance = Glance::kDontCare;
  bool keep_head_still = false;
  double interval_s = 2.0;       ///< monitor [Limit: >= 0]
  std::optional<int> max_times;  ///< monitor [1..kMaxMonitorTimes]
  /// The action's own targets are often in hand or at the mouth: no minimum by default.
  double min_distance_m = -std::numeric_limits<double>::infinity();
  int priority = 0;                ///< immediate (R31 Request priorities)
  std::optional<double> length_s;  ///< the look's length instead of R10's draw
  bool operator==(const ActionRequest&) const = default;
};

struct ActionPeriod {
  std::string name;
  /// Seconds after the action started; empty: when the client calls AdvanceAction. A
  /// period never starts before the one before it.
  std::optional<double> at_s;
  /// While the period lasts, every look keeps the head and shoulders still: looks that need
  /// them are refused (HEAD_MUST_STAY_STILL) and the current one goes on with the eyes.
  bool keep_head_still = false;
  std::vector<ActionRequest> requests;
  bool operator==(const ActionPeriod&) const = default;
};

/// An action template. It ends `duration_s` after its start when given; otherwise when the
/// looks its last period asked for are over (at once for a timed last period that got none;
/// a client-driven one without looks waits), or when the client advances past the last
/// period. StopAction cancels it.
struct ActionTemplate {
  std::string name;
  std::vector<std::string> targets;
  std::vector<ActionPeriod> periods;
  std::optional<double> duration_s;
  bool operator==(const ActionTemplate&) const = default;
};

/// So that "action:NAME:immediate:N" (its requests' ids) is an id.
inline constexpr std::size_t kMaxActionNameBytes = 100;
inline constexpr std::size_t kMaxActionTargets = 16;
inline constexpr std::size_t kMaxActionPeriods = 64;
inline constexpr std::size_t kMaxPeriodRequests = 16;
inline constexpr std::size_t kMaxActionTemplates = 1024;  ///< per world
inline constexpr double kMaxActionTimeS = 3600.0;         ///< at_s and duration_s limit

/// kInvalid naming what and where ("action 'drink': periods[1] 'sip': at_s 0.5 is before
/// the period before it"), or ok.
Status checkActionTemplate(const ActionTemplate& action);

/// The requester of the requests an action makes: "action:NAME".
std::string actionRequester(const std::string& action);

}  // namespace gazecast
