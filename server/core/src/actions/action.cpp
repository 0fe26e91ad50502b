#include "actions/action.hpp"

#include "world/world_impl.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace gazecast {
namespace {

// Slack when comparing a period's at_s with a tick's time (0.1 s is not 6 / 60.0 exactly).
constexpr double kTimeEpsilonS = 1e-9;
// AdvanceAction calls waiting for their tick, at most (one per period and one to end).
constexpr std::uint32_t kMaxPendingAdvances = kMaxActionPeriods + 1;

std::string quoted(const std::string& s) { return "'" + s + "'"; }

bool validTime(double t) { return std::isfinite(t) && t >= 0.0 && t <= kMaxActionTimeS; }

}  // namespace

std::string actionRequester(const std::string& action) { return "action:" + action; }

Status checkActionTemplate(const ActionTemplate& t) {
  if (Status s = checkId("action name", t.name); !s.ok()) return s;
  const std::string where = "action " + quoted(t.name) + ": ";
  if (t.name.size() > kMaxActionNameBytes) {
    return Status::invalid(where + "the name must be at most " +
                           std::to_string(kMaxActionNameBytes) + " bytes");
  }
  if (t.targets.size() > kMaxActionTargets)
    return Status::invalid(where + "at most " + std::to_string(kMaxActionTargets) + " targets");
  std::set<std::string> targets;
  for (std::size_t i = 0; i < t.targets.size(); ++i) {
    const std::string place = where + "targets[" + std::to_string(i) + "]: ";
    if (Status s = checkId("target name", t.targets[i]); !s.ok()) return s.prefixed(place);
    if (!targets.insert(t.targets[i]).second)
      return Status::invalid(place + "target " + quoted(t.targets[i]) + " is listed twice");
  }
  if (t.periods.empty() || t.periods.size() > kMaxActionPeriods) {
    return Status::invalid(where + "needs 1 to " + std::to_string(kMaxActionPeriods) + " periods");
  }
  std::set<std::string> names;
  std::optional<double> last_at;
  for (std::size_t i = 0; i < t.periods.size(); ++i) {
    const ActionPeriod& p = t.periods[i];
    if (Status s = checkId("period name", p.name); !s.ok())
      return s.prefixed(where + "periods[" + std::to_string(i) + "]: ");
    const std::string place = where + "periods[" + std::to_string(i) + "] " + quoted(p.name) + ": ";
    if (!names.insert(p.name).second) return Status::invalid(place + "the name is used twice");
    if (p.at_s) {
      if (!validTime(*p.at_s)) return Status::invalid(place + "at_s must be in [0, 3600]");
      if (last_at && *p.at_s < *last_at) {
        return Status::invalid(place + "at_s " + std::to_string(*p.at_s) +
                               " is before the period before it (periods are in order)");
      }
      last_at = p.at_s;
    }
    if (p.requests.size() > kMaxPeriodRequests) {
      return Status::invalid(place + "at most " + std::to_string(kMaxPeriodRequests) + " requests");
    }
    for (std::size_t j = 0; j < p.requests.size(); ++j) {
      const ActionRequest& r = p.requests[j];
      const std::string at = place + "requests[" + std::to_string(j) + "]: ";
      const bool purge = r.kind == ActionRequest::Kind::kPurge;
      if (r.target.empty() && !purge) return Status::invalid(at + "a target is required");
      if (!r.target.empty() && !targets.contains(r.target)) {
        return Status::invalid(at + "unknown target " + quoted(r.target) +
                               " (the action's targets are its \"targets\")");
      }
      if (!(std::isfinite(r.interval_s) && r.interval_s >= 0.0))
        return Status::invalid(at + "interval_s must be >= 0");
      if (std::isnan(r.min_distance_m))
        return Status::invalid(at + "min_distance_m must be a number");
      if (r.max_times && (*r.max_times < 1 || *r.max_times > kMaxMonitorTimes))
        return Status::invalid(at + "max_times must be in [1, 1000000]");
      if (r.priority < -kMaxPriority || r.priority > kMaxPriority)
        return Status::invalid(at + "priority must be in [-1000, 1000]");
      if (r.length_s && !(*r.length_s > 0.0 && *r.length_s <= kMaxLookLengthS))
        return Status::invalid(at + "length_s must be in (0, 3600]");
    }
  }
  if (t.duration_s) {
    if (!(validTime(*t.duration_s) && *t.duration_s > 0.0))
      return Status::invalid(where + "duration_s must be in (0, 3600]");
    if (last_at && *t.duration_s < *last_at) {
      return Status::invalid(where + "duration_s " + std::to_string(*t.duration_s) +
                             " ends the action before its last timed period starts");
    }
  }
  return {};
}

ActionRun::ActionRun(std::string character, ActionTemplate action, std::string requester,
                     std::vector<Target> bound, std::int64_t start_tick)
    : character_(std::move(character)),
      requester_(std::move(requester)),
      request_requester_(actionRequester(action.name)),
      action_(std::move(action)),
      bound_(std::move(bound)),
      start_tick_(start_tick) {
  if (requester_.empty()) requester_ = request_requester_;
}

std::string ActionRun::currentPeriod() const {
  return periods_started_ == 0 ? std::string() : action_.periods[periods_started_ - 1].name;
}

void ActionRun::emitOwn(EventKind kind, Reason reason, const std::string& period,
                        const Emitter& emit) const {
  emit.event(character_, {}, requester_, kind, reason);
  emit.events->back().action = action_.name;
  emit.events->back().period = period;
}

void ActionRun::announce(const Emitter& emit) const {
  emitOwn(EventKind::kActionStarted, Reason::kNone, {}, emit);
}

void ActionRun::releaseHead(AttentionManager* character) {
  if (holding_head_ && character != nullptr) character->holdHead(false);
  holding_head_ = false;
}

void ActionRun::startPeriod(AttentionManager& character, const WorldView& view,
                            const Emitter& emit) {
  const ActionPeriod& period = action_.periods[periods_started_++];
  if (period.keep_head_still && !holding_head_) {
    character.holdHead(true);
    holding_head_ = true;
  } else if (!period.keep_head_still) {
    releaseHead(&character);
  }
  emitOwn(EventKind::kPeriodStarted, Reason::kNone, period.name, emit);
  last_period_looks_.clear();
  for (const ActionRequest& r : period.requests) {
    const Target* target = nullptr;
    if (!r.target.empty()) {
      const auto at = std::find(action_.targets.begin(), action_.targets.end(), r.target);
      target = &bound_[static_cast<std::size_t>(at - action_.targets.begin())];
    }
    if (r.kind == ActionRequest::Kind::kPurge) {
      character.removeMonitorsOf(request_requester_, target, Reason::kPurged, emit);
      continue;
    }
    Request request;
    // "action:NAME:monitor:N", like the peripheral controllers' ids. A look of an earlier
    // run of this action that outlived it (one ended by duration_s or by an advance past
    // its last period) may still be live under an id this run would number the same way:
    // skip past it rather than collide with it (DUPLICATE_ID).
    const char* kind = r.kind == ActionRequest::Kind::kMonitor ? ":monitor:" : ":immediate:";
    do {
      request.id = request_requester_ + kind + std::to_string(++requests_);
    } while (character.hasLive(request.id));
    request.requester = request_requester_;
    request.target = *target;
    request.glance = r.glance;
    request.keep_head_still = r.keep_head_still;
    request.interval_s = r.interval_s;
    request.max_times = r.max_times;
    request.min_distance_m = r.min_distance_m;
    request.priority = r.priority;
    request.length_s = r.length_s;
    if (r.kind == ActionRequest::Kind::kMonitor) {
      character.submitMonitor(request, view, emit);
    } else if (character.submitImmediate(request, view, emit).kind == EventKind::kAccepted) {
      last_period_looks_.push_back(request.id);
    }
  }
}

bool ActionRun::step(AttentionManager& character, const WorldView& view, const Emitter& emit,
                     double tick_hz) {
  const double elapsed = static_cast<double>(view.tick - start_tick_) / tick_hz + kTimeEpsilonS;
  while (periods_started_ < action_.periods.size()) {
    const ActionPeriod& next = action_.periods[periods_started_];
    // A period due by its time starts without taking an advance; one the client asked for
    // (AdvanceAction) starts now, before its time or in place of it.
    if (!(next.at_s && elapsed >= *next.at_s)) {
      if (advances_ == 0) break;
      --advances_;
    }
    startPeriod(character, view, emit);
  }
  const bool all_started = periods_started_ == action_.periods.size();
  bool ended = all_started && advances_ > 0;  // advanced past the last period
  if (action_.duration_s) {
    ended = ended || elapsed >= *action_.duration_s;
  } else if (all_started) {
    // The last period's looks are over; one that made none ends at once when it was timed,
    // and waits for the client's AdvanceAction when it was the client's to start.
    ended =
        ended || (last_period_looks_.empty()
                      ? action_.periods.back().at_s.has_value()
                      : std::none_of(last_period_looks_.begin(), last_period_looks_.end(),
                                     [&](const std::string& id) { return character.hasLive(id); }));
  }
  if (!ended) return false;
  releaseHead(&character);
  character.removeMonitorsOf(request_requester_, nullptr, Reason::kActionEnded, emit);
  emitOwn(EventKind::kActionEnded, Reason::kNone, {}, emit);
  return true;
}

void ActionRun::cancel(AttentionManager* character, Reason reason, bool end_requests,
                       const Emitter& emit) {
  if (character != nullptr && end_requests)
    character->endRequestsOf(request_requester_, reason, emit);
  releaseHead(character);
  emitOwn(EventKind::kActionCancelled, reason, {}, emit);
}

std::optional<std::string> ActionRun::restoredError(std::int64_t next_tick) const {
  if (Status s = checkActionTemplate(action_); !s.ok()) return s.message();
  const std::string where = "action " + quoted(action_.name) + " of " + quoted(character_) + ": ";
  if (request_requester_ != actionRequester(action_.name) ||
      !checkId("requester", requester_).ok() || bound_.size() != action_.targets.size() ||
      periods_started_ > action_.periods.size() || advances_ > kMaxPendingAdvances ||
      start_tick_ < 0 || start_tick_ > next_tick) {
    return where + "malformed";
  }
  for (const Target& t : bound_) {
    if (Status s = checkTarget(t, where); !s.ok()) return s.message();
  }
  for (const std::string& id : last_period_looks_) {
    if (Status s = checkId("request id", id); !s.ok()) return where + s.message();
  }
  const bool holds = periods_started_ > 0 && action_.periods[periods_started_ - 1].keep_head_still;
  if (holding_head_ != holds) return where + "head hold out of step with its period";
  return std::nullopt;
}

void WorldImpl::startAction(const std::string& character, const ActionTemplate& action,
                            const std::string& requester, std::vector<Target> bound,
                            const Emitter& emit) {
  actions.emplace_back(character, action, requester, std::move(bound), emit.tick);
  actions.back().announce(emit);
}

void WorldImpl::stepActions(const Emitter& emit) {
  for (std::size_t i = 0; i < actions.size();) {
    AttentionManager* character = find(actions[i].character());
    if (character != nullptr && actions[i].step(*character, view, emit, def.tick_hz)) {
      actions.erase(actions.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
}

void WorldImpl::startReactions(const Emitter& emit) {
  for (AttentionManager& character : characters) {
    for (const AttentionManager::Reaction& reaction : character.reactions()) {
      const auto it = action_templates.find(reaction.action);
      if (it == action_templates.end() || it->second.targets.empty()) continue;
      if (findAction(character.id(), reaction.action) != nullptr) continue;  // under way
      character.markReacted(reaction.serial);
      // The object fills the first target (and any other, which a react action leaves to it).
      startAction(character.id(), it->second, reaction.controller,
                  std::vector<Target>(it->second.targets.size(), reaction.target), emit);
      if (actions.back().step(character, view, emit, def.tick_hz)) actions.pop_back();
    }
  }
}

void WorldImpl::cancelActionsOf(const std::string& character, Reason reason, const Emitter& emit) {
  for (std::size_t i = 0; i < actions.size();) {
    if (actions[i].character() == character) {
      actions[i].cancel(nullptr, reason, false, emit);
      actions.erase(actions.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
}

}  // namespace gazecast
