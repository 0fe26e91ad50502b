#include "attention/attention_manager.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gazecast {
namespace {

Vec3 bodyForward(const BodyPose& body) { return geom::directionOf(body.heading_deg, 0.0); }

}  // namespace

AttentionManager::AttentionManager(std::string id, std::shared_ptr<const Profile> profile,
                                   const BodyPose& body, std::uint64_t world_seed)
    : id_(std::move(id)),
      profile_(std::move(profile)),
      look_rules_(effectiveLookRules(*profile_)),
      body_(body),
      rng_(world_seed, id_),
      lids_(world_seed, id_),
      fixation_(world_seed, id_) {
  // The request ids a tick copies get their buffers now, not in some later tick: the
  // controllers' ids ("CONTROLLER:OBJECT:monitor:N") never fit in a string's own bytes.
  Look& first = look_.emplace();
  first.request_id.reserve(kIdBufferBytes);
  first.target.object_id.reserve(kIdBufferBytes);  // and a first look at a character (R26)
  first.target.character_id.reserve(kIdBufferBytes);
  look_.reset();
  lock_holder_.reserve(kIdBufferBytes);
  // R7's looks at objects and characters are rare for some; their first must not allocate.
  undirected_request_.target.object_id.reserve(kIdBufferBytes);
  undirected_request_.target.character_id.reserve(kIdBufferBytes);
  spare_requests_.prime([] {
    Request request;
    request.id.reserve(kIdBufferBytes);
    return request;
  });
}

void AttentionManager::setProfile(std::shared_ptr<const Profile> profile) {
  profile_ = std::move(profile);
  look_rules_ = effectiveLookRules(*profile_);
  threat_lane_.invalidate();
  setControllers(controllers());  // their parameters derive from the profile
}

std::vector<ControllerSpec> AttentionManager::controllers() const {
  std::vector<ControllerSpec> specs;
  for (const auto& c : controllers_) specs.push_back(c.spec);
  return specs;
}

void AttentionManager::setControllers(const std::vector<ControllerSpec>& controllers) {
  threat_lane_.invalidate();
  controllers_.clear();
  for (const auto& spec : controllers) {
    Profile p = *profile_;
    for (const auto& [name, value] : spec.overrides) (void)setParameter(p, name, value);
    const ControllerParams params{.moving_speed_threshold_m_s = p.moving_speed_threshold_m_s,
                                  .path_length_m = p.path_length_m,
                                  .path_half_width_m = p.path_half_width_m,
                                  .imminent_ttc_s = p.imminent_ttc_s,
                                  .p_monitor_peripheral = p.p_monitor_peripheral,
                                  .peripheral_monitor_interval_s = p.peripheral_monitor_interval_s};
    controllers_.push_back({spec, spec.name(), params, std::nullopt});
  }
}

bool AttentionManager::isLive(const std::string& request_id) const {
  if (pending_immediate_ && pending_immediate_->id == request_id) return true;
  if (look_ && look_->from_request && look_->request_id == request_id) return true;
  return monitors_.find(request_id) < monitors_.size();
}

// The point a target stands for this tick. R11: an object looked at with the preferred
// pitch is fixated where that pitch meets its vertical extent at its horizontal distance,
// or at the nearest point of the extent when the pitch cannot reach it.
std::optional<Vec3> AttentionManager::resolvePoint(const Target& target, const WorldView& view,
                                                   bool keep_preferred_pitch,
                                                   TargetHint& hint) const {
  const Vec3 eye = GazeMotor::eyeCentre(body_);
  switch (target.kind) {
    case TargetKind::kLocation:
      return target.point;
    case TargetKind::kLocal: {
      const auto frame = geom::Frame3::fromYawPitch(body_.heading_deg, 0.0);
      return eye + frame.toWorld(glm::normalize(target.point)) * kLocalFocusDistanceM;
    }
    case TargetKind::kCharacter: {
      // R26 Characters as targets: the other character's live pose.
      const auto other = view.findCharacterPose(target.character_id, hint);
      if (!other) return std::nullopt;
      return partPoint(*other, target.part);
    }
    case TargetKind::kObject: {
      if (!keep_preferred_pitch) {
        const Vec3* position = view.findPosition(target.object_id, hint);
        return position != nullptr ? std::optional<Vec3>(*position) : std::nullopt;
      }
      const ObjectState* object = view.find(target.object_id, hint);
      if (object == nullptr) return std::nullopt;
      // R11 Preferred gaze angle: the point of its vertical extent nearest the preferred pitch.
      Vec3 point = object->position_m;
      double low_y = 0.0, high_y = 0.0;
      geom::verticalExtent(object->shape, object->position_m, low_y, high_y);
      const double horizontal =
          std::hypot(object->position_m.x - eye.x, object->position_m.z - eye.z);
      const double wanted_y =
          eye.y + horizontal * std::tan(geom::toRad(profile_->preferred_pitch_deg));
      point.y = std::clamp(wanted_y, low_y, high_y);
      return point;
    }
  }
  return std::nullopt;
}

const Vec3& AttentionManager::forwardAxis() const {
  if (!(forward_heading_deg_ == body_.heading_deg)) {  // R5 asks every tick
    forward_ = bodyForward(body_);
    forward_heading_deg_ = body_.heading_deg;
  }
  return forward_;
}

double AttentionManager::forwardDistance(const Vec3& point) const {
  return glm::dot(point - GazeMotor::eyeCentre(body_), forwardAxis());
}

// R9 Request rejection: the reasons a request cannot be looked at now, in the rule's order.
Reason AttentionManager::checkRequest(const Request& request, const WorldView& view,
                                      TargetHint& hint) const {
  const auto point = resolvePoint(request.target, view, false, hint);
  if (!point) return Reason::kUnknownObject;
  if (forwardDistance(*point) < request.min_distance_m) return Reason::kTooClose;
  const Vec3 eye = GazeMotor::eyeCentre(body_);
  // The target itself does not hide itself (found again through the hint, at once).
  const ObjectState* target = request.target.kind == TargetKind::kObject
                                  ? view.find(request.target.object_id, hint)
                                  : nullptr;
  if (request.target.kind != TargetKind::kLocal && view.occluded(eye, *point, target)) {
    return Reason::kOccluded;
  }
  if (request.keep_head_still || head_holds_ > 0) {  // R33: a period may hold the head
    const double from_gaze = geom::angleBetweenDeg(motor_.gazeDirection(body_), *point - eye);
    const auto from_head = motor_.targetRelativeToHead(body_, *point);
    if (from_gaze > profile_->eye_only_range_deg ||
        std::abs(from_head.yaw_deg) > profile_->eye_range_yaw_deg ||
        std::abs(from_head.pitch_deg) > profile_->eye_range_pitch_deg) {
      return Reason::kHeadMustStayStill;
    }
  }
  return Reason::kNone;
}

// R10 Look length: the look class, from the request or, for DONT_CARE, from how far the target lies
// from the preferred gaze direction.
LookClass AttentionManager::chooseLookClass(Glance glance, const Vec3& point,
                                            std::optional<double> p_glance) {
  if (glance == Glance::kGlance) return LookClass::kGlance;
  if (glance == Glance::kGaze) return LookClass::kGaze;
  if (p_glance) return rng_.bernoulli(*p_glance) ? LookClass::kGlance : LookClass::kGaze;  // R30
  const auto frame = geom::Frame3::fromYawPitch(body_.heading_deg, 0.0);
  const Vec3 preferred = frame.toWorld(geom::directionOf(0.0, profile_->preferred_pitch_deg));
  const Vec3 to_target = point - GazeMotor::eyeCentre(body_);
  const bool near = glm::length(to_target) > 1e-9 &&
                    geom::angleBetweenDeg(preferred, to_target) <= profile_->near_preferred_deg;
  return rng_.bernoulli(near ? profile_->p_glance_near : profile_->p_glance_far)
             ? LookClass::kGlance
             : LookClass::kGaze;
}

const LookRule* AttentionManager::lookRuleFor(const Target& target, const WorldView& view) const {
  if (look_rules_.empty()) return nullptr;
  const std::string* id = nullptr;
  const std::vector<std::pair<std::string, double>>* tags = nullptr;
  if (target.kind == TargetKind::kObject) {
    id = &target.object_id;
    if (const ObjectState* object = view.find(target.object_id)) tags = &object->tags;
  } else if (target.kind == TargetKind::kCharacter) {
    id = &target.character_id;
    tags = view.findCharacterTags(target.character_id);
  }
  const auto tagged = [&](const std::string& name) {
    return tags != nullptr && std::any_of(tags->begin(), tags->end(),
                                          [&](const auto& tag) { return tag.first == name; });
  };
  for (const LookRule& rule : look_rules_) {
    const bool match =
        (rule.match == LookRule::Match::kCharacter && target.kind == TargetKind::kCharacter) ||
        (rule.match == LookRule::Match::kId && id != nullptr && *id == rule.name) ||
        (rule.match == LookRule::Match::kTag && tagged(rule.name));
    if (match) return &rule;
  }
  return nullptr;
}

void AttentionManager::startLook(Source source, const Request& request, bool from_request,
                                 const WorldView& view, const Emitter& emit) {
  Look& look = look_.emplace();  // into the last look's buffers
  look.source = source;
  look.from_request = from_request;
  look.request_id = request.id;
  look.requester = request.requester;
  look.target = request.target;
  look.keep_head_still = request.keep_head_still || head_holds_ > 0;
  // R11 Preferred gaze angle: keep the preferred pitch with its probability (object targets only).
  look.keep_preferred_pitch = request.target.kind == TargetKind::kObject &&
                              rng_.bernoulli(profile_->p_keep_preferred_pitch);
  look.last_point = resolvePoint(look.target, view, look.keep_preferred_pitch, look.hint).value();
  const LookRule* rule = lookRuleFor(request.target, view);  // R30 Target-dependent looks
  look.look_class = chooseLookClass(request.glance, look.last_point,
                                    rule != nullptr ? rule->p_glance : std::nullopt);
  if (request.length_s) {
    look.length_s = *request.length_s;  // R29 Conversation gaze: a conversation's phase
  } else {
    look.length_s = look.look_class == LookClass::kGlance
                        ? rng_.logNormalMeanSd(profile_->glance_mean_s, profile_->glance_sd_s)
                        : rng_.logNormalMeanSd(profile_->gaze_mean_s, profile_->gaze_sd_s);
    if (rule != nullptr) look.length_s *= rule->length_scale;
  }
  look.seq = ++look_seq_;
  if (const ObjectState* object = request.target.kind == TargetKind::kObject
                                      ? view.find(request.target.object_id, look.hint)
                                      : nullptr) {
    look.object_serial = view.serialOf(*object);
  }
  // R20 Blinks and lids: a large shift may bring a blink with it.
  lids_.onGazeShift(geom::angleBetweenDeg(motor_.gazeDirection(body_),
                                          look.last_point - GazeMotor::eyeCentre(body_)),
                    view.t, *profile_);
  motor_.beginLook(body_, look.last_point, look.keep_head_still, *profile_);
  fixation_.onLookStart(motor_.saccadeDurationS());  // R21: back on target with the saccade
  if (from_request) emit.event(id_, request.id, request.requester, EventKind::kStarted);
  markAwareOf(look.target, view, look.hint, emit);
}

void AttentionManager::releaseLockIf(const std::string& request_id) {
  if (lock_holder_ == request_id) {
    lock_holder_.clear();
    lock_requester_.clear();
    lock_priority_ = 0;
  }
}

// R31 Request priorities: a higher-priority request takes the lock. The holder, waiting for its
// tick or in its look before ARRIVED, ends ENDED(PREEMPTED): its terminal event.
void AttentionManager::preemptLockHolder(const Emitter& emit) {
  if (pending_immediate_ && pending_immediate_->id == lock_holder_) {
    emit.event(id_, pending_immediate_->id, pending_immediate_->requester, EventKind::kEnded,
               Reason::kPreempted);
    pending_immediate_.reset();
    releaseLockIf(lock_holder_);
  } else if (look_ && look_->from_request && look_->request_id == lock_holder_) {
    endLook(Reason::kPreempted, emit);  // releases the lock
  }
}

// Ends the current look. A monitor that has now been looked at max_times leaves (R5 Monitor
// removal).
void AttentionManager::endLook(Reason reason, const Emitter& emit) {
  if (!look_) return;
  look_.reset();
  const Look& ended = look_.last();
  if (!ended.from_request) return;
  emit.event(id_, ended.request_id, ended.requester, EventKind::kEnded, reason);
  if (isImmediateChannel(ended.source)) {
    releaseLockIf(ended.request_id);  // R3: a look cut short before arrival frees the channel
    return;
  }
  const std::size_t i = monitors_.find(ended.request_id);
  if (i < monitors_.size() && monitors_.request(i).max_times &&
      monitors_.schedule(i).times_looked >= *monitors_.request(i).max_times) {
    removeMonitor(i, Reason::kMaxTimes, emit);
  }
}

// R15 ARRIVED: eyes and head on target. For an immediate request this releases the lock
// (R3 Immediate lock); a monitor counts one more look (R5 max_times).
void AttentionManager::arrive(const WorldView& view, const Emitter& emit) {
  look_->arrived = true;
  look_->arrived_tick = view.tick;
  if (!look_->from_request) return;
  emit.event(id_, look_->request_id, look_->requester, EventKind::kArrived);
  if (isImmediateChannel(look_->source)) {
    releaseLockIf(look_->request_id);
  } else {
    const std::size_t i = monitors_.find(look_->request_id);
    if (i < monitors_.size()) ++monitors_.schedule(i).times_looked;
  }
}

void AttentionManager::removeMonitor(std::size_t index, Reason reason, const Emitter& emit) {
  Request request = monitors_.remove(index);
  // A monitor removed while it is being looked at ends that look first.
  if (look_ && look_->from_request && look_->source == Source::kMonitor &&
      look_->request_id == request.id) {
    look_.reset();
    const Look& ended = look_.last();
    emit.event(id_, ended.request_id, ended.requester, EventKind::kEnded, reason);
  }
  emit.event(id_, request.id, request.requester, EventKind::kMonitorRemoved, reason);
  spare_requests_.keep(std::move(request));
}

// R5 Monitor removal: removal conditions checked every tick, from the monitors' schedules: a
// target still where its hint says is read from there, and looked up by id only otherwise.
void AttentionManager::checkMonitors(const WorldView& view, const Emitter& emit) {
  // The body stands still through the checks: its eyes and forward axis once for all
  // (forwardDistance's arithmetic).
  const Vec3 eye = GazeMotor::eyeCentre(body_);
  const Vec3 forward = forwardAxis();
  for (std::size_t i = 0, n = monitors_.size(); i < n;) {
    MonitorTable::Schedule& s = monitors_.schedule(i);
    std::optional<Vec3> point;
    if (s.kind == TargetKind::kObject) {
      if (const Vec3* position = view.livePositionAt(s.hint)) point = *position;
    } else if (s.kind == TargetKind::kCharacter) {
      if (const WorldView::Pose* pose = view.livePoseAt(s.hint)) point = partPoint(*pose, s.part);
    }
    if (!point) point = resolvePoint(monitors_.request(i).target, view, false, s.hint);
    if (!point) {
      removeMonitor(i, Reason::kObjectRemoved, emit);
      --n;
    } else if (glm::dot(*point - eye, forward) < s.min_distance_m) {
      removeMonitor(i, Reason::kTooClose, emit);
      --n;
    } else {
      ++i;
    }
  }
}

// R2 Immediate shift: an accepted immediate request shifts attention in this tick, cutting the
// current look short. Refused now (the world changed since submission): REJECTED, lock released.
void AttentionManager::processImmediate(const WorldView& view, const Emitter& emit) {
  Request request = std::move(*pending_immediate_);
  pending_immediate_.reset();
  if (const Reason reason = checkRequest(request, view); reason != Reason::kNone) {
    emit.event(id_, request.id, request.requester, EventKind::kRejected, reason);
    releaseLockIf(request.id);
  } else {
    if (look_) endLook(Reason::kInterrupted, emit);
    startLook(pending_source_, request, true, view, emit);
  }
  spare_requests_.keep(std::move(request));
}

// R4 Monitor scheduling: of the monitors past their interval, the one furthest past it; a refused
// one is SKIPPED and counts as chosen (so it waits an interval, not one tick, before retrying).
bool AttentionManager::chooseMonitor(const WorldView& view, const Emitter& emit) {
  for (;;) {
    std::size_t best = monitors_.size();
    double best_overdue = -1.0;
    for (std::size_t i = 0; i < monitors_.size(); ++i) {
      const MonitorTable::Schedule& s = monitors_.schedule(i);
      const double overdue = s.chosen ? (view.t - s.last_chosen_t) - s.interval_s
                                      : std::numeric_limits<double>::infinity();
      if (overdue > 0.0 && overdue > best_overdue) {
        best = i;
        best_overdue = overdue;
      }
    }
    if (best == monitors_.size()) return false;
    MonitorTable::Schedule& chosen = monitors_.schedule(best);
    chosen.chosen = true;
    chosen.last_chosen_t = view.t;
    const Request& request = monitors_.request(best);
    if (const Reason reason = checkRequest(request, view, chosen.hint); reason != Reason::kNone) {
      emit.event(id_, request.id, request.requester, EventKind::kSkipped, reason);
      continue;
    }
    startLook(Source::kMonitor, request, true, view, emit);  // copies what it keeps
    return true;
  }
}

// R1 Channel priority: immediate (handled before this) > monitor > undirected.
void AttentionManager::chooseNext(const WorldView& view, const Emitter& emit) {
  if (!chooseMonitor(view, emit)) undirected(view, emit);
}

}  // namespace gazecast
