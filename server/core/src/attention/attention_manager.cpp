#include "attention/attention_manager.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gazecast {
namespace {

constexpr double kNoMinimumDistance = -std::numeric_limits<double>::infinity();
// Undirected looks at objects refuse, like a default request, what is not in front.
constexpr double kUndirectedMinDistanceM = 0.3;
// R24: walkers do not look back over the shoulder: an undirected look turns head and
// shoulders at most this far from the body's heading (the eyes may go further).
constexpr double kUndirectedMaxHeadYawDeg = 90.0;
// R26: the parts of another character, from the midpoint of its eyes.
constexpr double kEyesAheadOfHeadCentreM = 0.09;
constexpr double kChestBelowEyesM = 0.35;

Vec3 bodyForward(const BodyPose& body) { return geom::directionOf(body.heading_deg, 0.0); }

}  // namespace

AttentionManager::AttentionManager(std::string id, const Profile& profile, const BodyPose& body,
                                   std::uint64_t world_seed)
    : id_(std::move(id)),
      profile_(profile),
      look_rules_(effectiveLookRules(profile)),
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

void AttentionManager::setProfile(const Profile& profile) {
  profile_ = profile;
  look_rules_ = effectiveLookRules(profile);
  setControllers(controllers());  // their parameters derive from the profile
}

std::vector<ControllerSpec> AttentionManager::controllers() const {
  std::vector<ControllerSpec> specs;
  for (const auto& c : controllers_) specs.push_back(c.spec);
  return specs;
}

void AttentionManager::setControllers(const std::vector<ControllerSpec>& controllers) {
  controllers_.clear();
  for (const auto& spec : controllers) {
    Controller c{spec, spec.name(), profile_, std::nullopt};
    for (const auto& [name, value] : spec.overrides) (void)setParameter(c.params, name, value);
    controllers_.push_back(std::move(c));
  }
}

std::vector<std::string> AttentionManager::awareness(const WorldView& view) const {
  std::vector<std::string> ids;
  ids.reserve(awareness_.size());
  for (const auto& entry : awareness_) ids.push_back(*view.idOf(entry.serial));
  return ids;
}

bool AttentionManager::isLive(const std::string& request_id) const {
  if (pending_immediate_ && pending_immediate_->id == request_id) return true;
  if (look_ && look_->from_request && look_->request_id == request_id) return true;
  return std::any_of(monitors_.begin(), monitors_.end(),
                     [&](const Monitor& m) { return m.request.id == request_id; });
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
      // R26: the other character's live pose: the midpoint of its eyes, its head's centre
      // (behind the eyes) or its chest.
      const auto other = view.findCharacterPose(target.character_id, hint);
      if (!other) return std::nullopt;
      const Vec3 eyes = GazeMotor::eyeCentre(other->position_m, other->eye_height_m);
      switch (target.part) {
        case CharacterPart::kEyes:
          return eyes;
        case CharacterPart::kHead:
          return eyes - geom::directionOf(other->heading_deg, 0.0) * kEyesAheadOfHeadCentreM;
        case CharacterPart::kBody:
          return eyes - Vec3(0.0, kChestBelowEyesM, 0.0);
      }
      return eyes;
    }
    case TargetKind::kObject: {
      if (!keep_preferred_pitch) {
        const Vec3* position = view.findPosition(target.object_id, hint);
        return position != nullptr ? std::optional<Vec3>(*position) : std::nullopt;
      }
      const ObjectState* object = view.find(target.object_id, hint);
      if (object == nullptr) return std::nullopt;
      // R11: the point of its vertical extent nearest the preferred pitch.
      Vec3 point = object->position_m;
      double low_y = 0.0, high_y = 0.0;
      geom::verticalExtent(object->shape, object->position_m, low_y, high_y);
      const double horizontal =
          std::hypot(object->position_m.x - eye.x, object->position_m.z - eye.z);
      const double wanted_y =
          eye.y + horizontal * std::tan(geom::toRad(profile_.preferred_pitch_deg));
      point.y = std::clamp(wanted_y, low_y, high_y);
      return point;
    }
  }
  return std::nullopt;
}

double AttentionManager::forwardDistance(const Vec3& point) const {
  if (!(forward_heading_deg_ == body_.heading_deg)) {  // R5 asks per monitor per tick
    forward_ = bodyForward(body_);
    forward_heading_deg_ = body_.heading_deg;
  }
  return glm::dot(point - GazeMotor::eyeCentre(body_), forward_);
}

// R9: the reasons a request cannot be looked at now, in the rule's order.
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
    if (from_gaze > profile_.eye_only_range_deg ||
        std::abs(from_head.yaw_deg) > profile_.eye_range_yaw_deg ||
        std::abs(from_head.pitch_deg) > profile_.eye_range_pitch_deg) {
      return Reason::kHeadMustStayStill;
    }
  }
  return Reason::kNone;
}

// R10: the look class, from the request or, for DONT_CARE, from how far the target lies
// from the preferred gaze direction.
LookClass AttentionManager::chooseLookClass(Glance glance, const Vec3& point,
                                            std::optional<double> p_glance) {
  if (glance == Glance::kGlance) return LookClass::kGlance;
  if (glance == Glance::kGaze) return LookClass::kGaze;
  if (p_glance) return rng_.bernoulli(*p_glance) ? LookClass::kGlance : LookClass::kGaze;  // R30
  const auto frame = geom::Frame3::fromYawPitch(body_.heading_deg, 0.0);
  const Vec3 preferred = frame.toWorld(geom::directionOf(0.0, profile_.preferred_pitch_deg));
  const Vec3 to_target = point - GazeMotor::eyeCentre(body_);
  const bool near = glm::length(to_target) > 1e-9 &&
                    geom::angleBetweenDeg(preferred, to_target) <= profile_.near_preferred_deg;
  return rng_.bernoulli(near ? profile_.p_glance_near : profile_.p_glance_far) ? LookClass::kGlance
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
  // R11: keep the preferred pitch with its probability (object targets only).
  look.keep_preferred_pitch =
      request.target.kind == TargetKind::kObject && rng_.bernoulli(profile_.p_keep_preferred_pitch);
  look.last_point = resolvePoint(look.target, view, look.keep_preferred_pitch, look.hint).value();
  const LookRule* rule = lookRuleFor(request.target, view);  // R30
  look.look_class = chooseLookClass(request.glance, look.last_point,
                                    rule != nullptr ? rule->p_glance : std::nullopt);
  if (request.length_s) {
    look.length_s = *request.length_s;  // R29: a conversation's phase
  } else {
    look.length_s = look.look_class == LookClass::kGlance
                        ? rng_.logNormalMeanSd(profile_.glance_mean_s, profile_.glance_sd_s)
                        : rng_.logNormalMeanSd(profile_.gaze_mean_s, profile_.gaze_sd_s);
    if (rule != nullptr) look.length_s *= rule->length_scale;
  }
  look.seq = ++look_seq_;
  if (const ObjectState* object = request.target.kind == TargetKind::kObject
                                      ? view.find(request.target.object_id, look.hint)
                                      : nullptr) {
    look.object_serial = view.serialOf(*object);
  }
  // R20: a large shift may bring a blink with it.
  lids_.onGazeShift(geom::angleBetweenDeg(motor_.gazeDirection(body_),
                                          look.last_point - GazeMotor::eyeCentre(body_)),
                    view.t, profile_);
  motor_.beginLook(body_, look.last_point, look.keep_head_still, profile_);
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

// R31: a higher-priority request takes the lock. The holder, waiting for its tick or in its
// look before ARRIVED, ends ENDED(PREEMPTED): its terminal event.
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

// Ends the current look. A monitor that has now been looked at max_times leaves (R5).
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
  for (std::size_t i = 0; i < monitors_.size(); ++i) {
    const Monitor& m = monitors_[i];
    if (m.request.id == ended.request_id && m.request.max_times &&
        m.times_looked >= *m.request.max_times) {
      removeMonitor(i, Reason::kMaxTimes, emit);
      break;
    }
  }
}

// R15 ARRIVED: eyes and head on target. For an immediate request this releases the lock
// (R3); a monitor counts one more look (R5 max_times).
void AttentionManager::arrive(const WorldView& view, const Emitter& emit) {
  look_->arrived = true;
  look_->arrived_tick = view.tick;
  if (!look_->from_request) return;
  emit.event(id_, look_->request_id, look_->requester, EventKind::kArrived);
  if (isImmediateChannel(look_->source)) {
    releaseLockIf(look_->request_id);
  } else {
    for (auto& m : monitors_) {
      if (m.request.id == look_->request_id) ++m.times_looked;
    }
  }
}

void AttentionManager::removeMonitor(std::size_t index, Reason reason, const Emitter& emit) {
  Request request = std::move(monitors_[index].request);
  monitors_.erase(monitors_.begin() + static_cast<std::ptrdiff_t>(index));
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

std::uint32_t* AttentionManager::markAware(const ObjectState& object, const WorldView& view,
                                           const Emitter& emit) {
  const std::uint32_t serial = view.serialOf(object);
  const auto [entry, joined] =
      aware_index_.tryEmplace(serial, static_cast<std::uint32_t>(awareness_.size()) << 1);
  if (joined) {
    awareness_.push_back({serial, emit.t});
    emit.aware(id_, object.id, true);
  } else {
    awareness_[*entry >> 1].last_seen_t = emit.t;
  }
  return entry;
}

void AttentionManager::markAwareOf(const Target& target, const WorldView& view, TargetHint& hint,
                                   const Emitter& emit) {
  const ObjectState* perceived = nullptr;
  if (target.kind == TargetKind::kObject) {
    perceived = view.find(target.object_id, hint);
  } else if (target.kind == TargetKind::kCharacter && profile_.perceive_characters != 0.0) {
    perceived = view.findPerson(target.character_id, hint);
  }
  if (perceived != nullptr) markAware(*perceived, view, emit);
}

void AttentionManager::forget(std::uint32_t serial, const std::string& id, const Emitter& emit) {
  reacted_.erase(serial);
  const std::uint32_t* entry = aware_index_.find(serial);
  if (entry == nullptr) return;
  // R19: what leaves the world leaves the list (which keeps its joining order); those after
  // it move up one.
  const std::size_t index = *entry >> 1;
  aware_index_.erase(serial);
  awareness_.erase(awareness_.begin() + static_cast<std::ptrdiff_t>(index));
  for (std::size_t i = index; i < awareness_.size(); ++i)
    *aware_index_.find(awareness_[i].serial) -= 2;
  emit.aware(id_, id, false);
}

void AttentionManager::aimAt(const ObjectState& perceived, const WorldView& view, Target& target) {
  resetKeepingBuffers(target);  // as Target::character and Target::object make them
  target.point = Vec3(0.0);
  if (view.isPerson(perceived)) {
    target.kind = TargetKind::kCharacter;
    target.character_id = perceived.id;
  } else {
    target.kind = TargetKind::kObject;
    target.object_id = perceived.id;
  }
}

ObjectState AttentionManager::perceivedAs() const {
  ObjectState o;
  o.id = id_;
  o.interest = interest_;
  o.tags = tags_;
  updatePerceived(o);
  return o;
}

void AttentionManager::updatePerceived(ObjectState& o) const {
  // R27: a box from the feet to a little above the eyes, as wide as the body.
  constexpr double kCrownAboveEyesM = 0.12;
  const double half_height = (body_.eye_height_m + kCrownAboveEyesM) / 2.0;
  const double radius = std::max(profile_.body_radius_m, 0.05);
  o.position_m = body_.position_m + Vec3(0.0, half_height, 0.0);
  o.velocity_m_s = body_.velocity_m_s;
  o.shape = Box{Vec3(radius, half_height, radius)};
}

// R5: removal conditions checked every tick.
void AttentionManager::checkMonitors(const WorldView& view, const Emitter& emit) {
  for (std::size_t i = 0; i < monitors_.size();) {
    const Request& r = monitors_[i].request;
    const auto point = resolvePoint(r.target, view, false, monitors_[i].hint);
    if (!point) {
      removeMonitor(i, Reason::kObjectRemoved, emit);
    } else if (forwardDistance(*point) < r.min_distance_m) {
      removeMonitor(i, Reason::kTooClose, emit);
    } else {
      ++i;
    }
  }
}

// R2: an accepted immediate request shifts attention in this tick, cutting the current
// look short. Refused now (the world changed since submission): REJECTED, lock released.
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

// R4: of the monitors past their interval, the one furthest past it; a refused one is
// SKIPPED and counts as chosen (so it waits an interval, not one tick, before retrying).
bool AttentionManager::chooseMonitor(const WorldView& view, const Emitter& emit) {
  for (;;) {
    Monitor* best = nullptr;
    double best_overdue = -1.0;
    for (auto& m : monitors_) {
      const double overdue = m.last_chosen_t ? (view.t - *m.last_chosen_t) - m.request.interval_s
                                             : std::numeric_limits<double>::infinity();
      if (overdue > 0.0 && overdue > best_overdue) {
        best = &m;
        best_overdue = overdue;
      }
    }
    if (best == nullptr) return false;
    best->last_chosen_t = view.t;
    if (const Reason reason = checkRequest(best->request, view, best->hint);
        reason != Reason::kNone) {
      emit.event(id_, best->request.id, best->request.requester, EventKind::kSkipped, reason);
      continue;
    }
    startLook(Source::kMonitor, best->request, true, view, emit);  // copies what it keeps
    return true;
  }
}

// R6-R8: undirected attention, when nothing else asks for the eyes.
void AttentionManager::undirected(const WorldView& view, const Emitter& emit) {
  Request& request = undirected_request_;
  resetKeepingBuffers(request);
  request.glance = Glance::kDontCare;
  aimUndirected(view, request);
  startLook(Source::kUndirected, request, false, view, emit);
}

namespace {

// Target::local(direction), written into `target` (its strings' buffers kept).
void aimLocal(const Vec3& direction, Target& target) {
  resetKeepingBuffers(target);
  target.kind = TargetKind::kLocal;
  target.point = direction;
}

}  // namespace

void AttentionManager::aimUndirected(const WorldView& view, Request& request) {
  request.min_distance_m = kNoMinimumDistance;
  if (!rng_.bernoulli(profile_.p_look_around)) {
    // R6: the default direction, forward and pitched by the preferred angle, no variation.
    aimLocal(geom::directionOf(0.0, profile_.preferred_pitch_deg), request.target);
    return;
  }
  if (!rng_.bernoulli(profile_.p_random_location) && !awareness_.empty()) {
    // R7: a uniform pick from the awareness list, accepted with probability = interest;
    // R27: the list holds characters too, looked at in the eyes.
    const int tries = static_cast<int>(profile_.max_object_tries);
    for (int attempt = 0; attempt < tries; ++attempt) {
      const AwareEntry& pick = awareness_[rng_.index(awareness_.size())];
      const ObjectState* object = view.findPerceived(pick.serial);
      if (object == nullptr || !rng_.bernoulli(object->interest)) continue;
      aimAt(*object, view, request.target);
      request.min_distance_m = kUndirectedMinDistanceM;
      if (checkRequest(request, view) == Reason::kNone) return;
      request.min_distance_m = kNoMinimumDistance;  // behind or hidden: try another
    }
  }
  // R8: a random direction in the front half, at the preferred pitch with its probability.
  const double yaw = rng_.uniform(-90.0, 90.0);
  const double pitch =
      rng_.bernoulli(profile_.p_keep_preferred_pitch)
          ? profile_.preferred_pitch_deg
          : rng_.uniform(profile_.random_pitch_min_deg, profile_.random_pitch_max_deg);
  aimLocal(geom::directionOf(yaw, pitch), request.target);
}

// R21: how far refixations may land from the look's target: an object's angular radius
// (none for one under half a degree: a point), the whole range for R8's directions, none
// for a location.
double AttentionManager::fixationalSpreadDeg(const WorldView& view) const {
  constexpr double kPointDeg = 0.5;
  switch (look_->target.kind) {
    case TargetKind::kLocal:
      return profile_.refixation_range_deg;
    case TargetKind::kLocation:
    case TargetKind::kCharacter:  // a face: microsaccades only, steady on the eyes (R28)
      return 0.0;
    case TargetKind::kObject:
      break;
  }
  const ObjectState* object = view.find(look_->target.object_id, look_->hint);
  if (object == nullptr) return 0.0;
  const double distance = glm::length(object->position_m - GazeMotor::eyeCentre(body_));
  const double radius_deg =
      geom::toDeg(std::atan2(geom::boundingRadius(object->shape), std::max(distance, 1e-6)));
  return radius_deg < kPointDeg ? 0.0 : radius_deg;
}

// R1: immediate (handled before this) > monitor > undirected.
void AttentionManager::chooseNext(const WorldView& view, const Emitter& emit) {
  if (!chooseMonitor(view, emit)) undirected(view, emit);
}

void AttentionManager::step(const WorldView& view, const Emitter& emit, Frame& frame) {
  // Motion over the tick that just passed (tick 0 is the initial state: nothing moves).
  const EyeAngles left_before = motor_.leftEye(), right_before = motor_.rightEye();
  if (look_ && view.tick > 0) {
    if (const auto point =
            resolvePoint(look_->target, view, look_->keep_preferred_pitch, look_->hint)) {
      look_->last_point = *point;
    }
    const bool over_the_shoulder_barred =
        profile_.drop_passed_objects != 0.0 && look_->source == Source::kUndirected;  // R24
    motor_.advance(body_, look_->last_point, profile_, view.dt,                       // R13, R14
                   over_the_shoulder_barred ? kUndirectedMaxHeadYawDeg
                                            : std::numeric_limits<double>::infinity());
    if (!look_->arrived && motor_.settled()) arrive(view, emit);
    markAwareOf(look_->target, view, look_->hint, emit);
  }
  lids_.advance(view.t, profile_);  // R20
  // R21: small saccades while the look fixates (arrived, no saccade under way), within what
  // R25's eye speed limit leaves after the motor's own movement this tick.
  const bool fixating = look_ && look_->arrived && !motor_.inSaccade();
  const double motor_step =
      std::max(std::hypot(motor_.leftEye().yaw_deg - left_before.yaw_deg,
                          motor_.leftEye().pitch_deg - left_before.pitch_deg),
               std::hypot(motor_.rightEye().yaw_deg - right_before.yaw_deg,
                          motor_.rightEye().pitch_deg - right_before.pitch_deg));
  fixation_.advance(view.t, view.dt, fixating, fixating ? fixationalSpreadDeg(view) : 0.0,
                    GazeMotor::kEyeSpeedLimitDegS * view.dt - motor_step, profile_);
  // R24: an undirected look at an object (or a character, R27) ends once it falls behind,
  // checked every tick.
  if (look_ && profile_.drop_passed_objects != 0.0 && look_->source == Source::kUndirected &&
      (look_->target.kind == TargetKind::kObject || look_->target.kind == TargetKind::kCharacter) &&
      forwardDistance(look_->last_point) < kUndirectedMinDistanceM) {
    endLook(Reason::kNone, emit);
  }
  checkMonitors(view, emit);
  // R16-R18: may take the immediate channel for an imminent object, on the ticks the
  // character perceives (R41); with blinks_occlude, shut lids see nothing (R20). Otherwise
  // only the threat lane is gathered, for the collision courses (R19).
  if (perceivesThisTick(view) &&
      (profile_.blinks_occlude == 0.0 || !lids_.shut(view.t, profile_))) {
    perceive(view, emit);
  } else {
    refreshThreatLane(view);
  }
  if (pending_immediate_) processImmediate(view, emit);
  // R10: a look lasts its length from arrival, then the next request is chosen this tick.
  if (look_ && look_->arrived &&
      static_cast<double>(view.tick - look_->arrived_tick) * view.dt >= look_->length_s) {
    endLook(Reason::kNone, emit);
  }
  if (!look_) chooseNext(view, emit);
  fillFrame(view, frame);
  findCollisions(view, frame);
  findReactions(view, frame);
}

void AttentionManager::fillFrame(const WorldView& view, Frame& frame) const {
  frame.tick = view.tick;
  frame.t = view.t;
  frame.character = id_;
  frame.body_position = body_.position_m;
  frame.has_focus = look_.has_value();
  const Vec3 eye = GazeMotor::eyeCentre(body_);
  frame.gaze_dir = motor_.gazeDirection(body_, fixation_.yawDeg(), fixation_.pitchDeg());
  if (look_) {
    frame.look_seq = look_->seq;
    frame.focus_kind = look_->target.kind;
    frame.focus_object = look_->target.object_id;
    frame.focus_character = look_->target.character_id;
    frame.focus_part = look_->target.part;
    frame.focus_point = look_->last_point;
    frame.source = look_->source;
    frame.look = look_->look_class;
    frame.phase = look_->arrived ? Phase::kFixating : Phase::kShifting;
    frame.fixation = eye + frame.gaze_dir * glm::length(look_->last_point - eye);
  } else {
    frame.look_seq = look_seq_;
    frame.focus_object.clear();
    frame.focus_character.clear();
    frame.focus_point = eye + frame.gaze_dir;
    frame.fixation = frame.focus_point;
  }
  // R21: the fixational movements drawn on top of the motor's eyes, inside their range.
  const auto withFixation = [&](EyeAngles e) {
    e.yaw_deg = std::clamp(e.yaw_deg + fixation_.yawDeg(), -profile_.eye_range_yaw_deg,
                           profile_.eye_range_yaw_deg);
    e.pitch_deg = std::clamp(e.pitch_deg + fixation_.pitchDeg(), -profile_.eye_range_pitch_deg,
                             profile_.eye_range_pitch_deg);
    return e;
  };
  frame.left_eye = withFixation(motor_.leftEye());
  frame.right_eye = withFixation(motor_.rightEye());
  frame.head_yaw_deg = motor_.headYawDeg();
  frame.head_pitch_deg = motor_.headPitchDeg();
  frame.shoulder_yaw_deg = motor_.shoulderYawDeg();
  frame.has_lids = EyeLids::live(profile_);  // R20
  frame.left_lid_closure = lids_.closure(view.t, frame.left_eye.pitch_deg, profile_);
  frame.right_lid_closure = lids_.closure(view.t, frame.right_eye.pitch_deg, profile_);
}

}  // namespace gazecast
