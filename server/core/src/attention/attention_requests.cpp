// The requests a character holds, from the outside in: submission (R2-R5), Purge, the
// removals of objects and characters, the ends that requesters and actions ask for (R29,
// R33 Action templates), and R15's cancellation of everything.

#include "attention/attention_manager.hpp"

#include <algorithm>

namespace gazecast {

SubmitOutcome AttentionManager::submitImmediate(const Request& request, const WorldView& view,
                                                const Emitter& emit) {
  return acceptImmediate(request, Source::kImmediate, view, emit);
}

SubmitOutcome AttentionManager::acceptImmediate(Request request, Source source,
                                                const WorldView& view, const Emitter& emit) {
  SubmitOutcome outcome;
  if (isLive(request.id)) {
    outcome = {EventKind::kRejected, Reason::kDuplicateId, {}, {}};
  } else if (!lock_holder_.empty() && request.priority <= lock_priority_) {
    // R3 Immediate lock: refused at once, naming the holder; nothing else changes. R31: so is a
    // request of the holder's priority or lower.
    outcome = {EventKind::kLockBusy, Reason::kNone, lock_holder_, lock_requester_};
  } else if (const Reason reason = checkRequest(request, view); reason != Reason::kNone) {
    outcome = {EventKind::kRejected, reason, {}, {}};  // R9 at submission
  } else {
    if (!lock_holder_.empty()) preemptLockHolder(emit);  // R31 Request priorities: higher priority
    outcome = {EventKind::kAccepted, Reason::kNone, {}, {}};
    pending_source_ = source;
    lock_holder_ = request.id;
    lock_requester_ = request.requester;
    lock_priority_ = request.priority;
  }
  emit.event(id_, request.id, request.requester, outcome.kind, outcome.reason, outcome.holder);
  if (outcome.kind == EventKind::kAccepted) {
    pending_immediate_ = std::move(request);
  } else {
    spare_requests_.keep(std::move(request));
  }
  return outcome;
}

SubmitOutcome AttentionManager::submitMonitor(Request request, const WorldView& view,
                                              const Emitter& emit) {
  SubmitOutcome outcome;
  TargetHint hint;
  const auto point = resolvePoint(request.target, view, false, hint);
  if (isLive(request.id)) {
    outcome = {EventKind::kRejected, Reason::kDuplicateId, {}, {}};
  } else if (!point) {
    outcome = {EventKind::kRejected, Reason::kUnknownObject, {}, {}};
  } else if (forwardDistance(*point) < request.min_distance_m) {
    outcome = {EventKind::kRejected, Reason::kTooClose, {}, {}};  // R5 would remove it at once
  } else {
    outcome = {EventKind::kAccepted, Reason::kNone, {}, {}};
    monitors_.add(std::move(request), hint);  // R4: due at once
    const Request& held = monitors_.request(monitors_.size() - 1);
    emit.event(id_, held.id, held.requester, outcome.kind, outcome.reason);
    return outcome;
  }
  emit.event(id_, request.id, request.requester, outcome.kind, outcome.reason);
  spare_requests_.keep(std::move(request));
  return outcome;
}

// R5 Purge: one request id, all monitors of a requester, or all monitors of a target.
int AttentionManager::purge(const PurgeFilter& filter, const Emitter& emit) {
  int removed = 0;
  for (std::size_t i = 0; i < monitors_.size();) {
    const Request& r = monitors_.request(i);
    const bool match = (filter.by == PurgeFilter::By::kRequest && r.id == filter.name) ||
                       (filter.by == PurgeFilter::By::kRequester && r.requester == filter.name) ||
                       (filter.by == PurgeFilter::By::kTarget && r.target == filter.target);
    if (match) {
      removeMonitor(i, Reason::kPurged, emit);
      ++removed;
    } else {
      ++i;
    }
  }
  if (removed == 0 && filter.by == PurgeFilter::By::kRequest) {
    // Harmless, but the purger hears that nothing had that id.
    emit.event(id_, filter.name, filter.purger, EventKind::kRejected, Reason::kUnknownRequest);
  }
  return removed;
}

void AttentionManager::onObjectRemoved(const std::string& object_id, std::uint32_t serial,
                                       const Emitter& emit) {
  for (std::size_t i = 0; i < monitors_.size();) {
    const Target& target = monitors_.request(i).target;
    if (target.kind == TargetKind::kObject && target.object_id == object_id) {
      removeMonitor(i, Reason::kObjectRemoved, emit);  // R5 Monitor removal
    } else {
      ++i;
    }
  }
  if (look_ && look_->target.kind == TargetKind::kObject && look_->target.object_id == object_id) {
    endLook(Reason::kObjectRemoved, emit);
  }
  forget(serial, object_id, emit);
}

void AttentionManager::onCharacterRemoved(const std::string& character_id, std::uint32_t serial,
                                          const Emitter& emit) {
  const auto onIt = [&](const Target& t) {
    return t.kind == TargetKind::kCharacter && t.character_id == character_id;
  };
  for (std::size_t i = 0; i < monitors_.size();) {
    if (onIt(monitors_.request(i).target)) {
      removeMonitor(i, Reason::kCharacterRemoved, emit);
    } else {
      ++i;
    }
  }
  if (look_ && onIt(look_->target)) endLook(Reason::kCharacterRemoved, emit);
  forget(serial, character_id, emit);  // R27 Characters perceive characters
}

void AttentionManager::endRequestsOf(const std::string& requester, Reason reason,
                                     const Emitter& emit) {
  if (pending_immediate_ && pending_immediate_->requester == requester) {
    emit.event(id_, pending_immediate_->id, requester, EventKind::kEnded, reason);
    releaseLockIf(pending_immediate_->id);
    pending_immediate_.reset();
  }
  if (look_ && look_->from_request && look_->requester == requester) endLook(reason, emit);
  for (std::size_t i = 0; i < monitors_.size();) {
    if (monitors_.request(i).requester == requester) {
      removeMonitor(i, reason, emit);
    } else {
      ++i;
    }
  }
}

int AttentionManager::removeMonitorsOf(const std::string& requester, const Target* target,
                                       Reason reason, const Emitter& emit) {
  int removed = 0;
  for (std::size_t i = 0; i < monitors_.size();) {
    const Request& r = monitors_.request(i);
    if (r.requester == requester && (target == nullptr || r.target == *target)) {
      removeMonitor(i, reason, emit);
      ++removed;
    } else {
      ++i;
    }
  }
  return removed;
}

void AttentionManager::holdHead(bool hold) {
  if (!hold) {
    head_holds_ = std::max(0, head_holds_ - 1);
    return;
  }
  if (head_holds_++ == 0 && look_) {
    motor_.holdHead();
    look_->keep_head_still = true;
  }
}

void AttentionManager::cancelAll(Reason reason, const Emitter& emit) {
  if (pending_immediate_) {
    emit.event(id_, pending_immediate_->id, pending_immediate_->requester, EventKind::kCancelled,
               reason);
    pending_immediate_.reset();
  }
  if (look_ && look_->from_request && isImmediateChannel(look_->source)) {
    emit.event(id_, look_->request_id, look_->requester, EventKind::kCancelled, reason);
  }
  for (const Request& m : monitors_.requests()) {
    emit.event(id_, m.id, m.requester, EventKind::kCancelled, reason);
  }
  monitors_.clear();
  lock_holder_.clear();
  lock_requester_.clear();
  lock_priority_ = 0;
  if (look_ && look_->from_request) look_.reset();
}

}  // namespace gazecast
