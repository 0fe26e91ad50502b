// AttentionManager, part two: perception. Peripheral controllers (R17 Peripheral controllers) scan
// what the character can see (R16 Peripheral field), capture what matters by time to contact (R18),
// keep the awareness list (R19 Awareness list), and report aware objects on a collision course.

#include "attention/attention_manager.hpp"
#include "perception/perception.hpp"
#include "perception/threat_lane.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <limits>
#include <string_view>

namespace gazecast {
namespace {

double tagValue(const ObjectState& object, const std::string& tag) {
  for (const auto& [name, value] : object.tags) {
    if (name == tag) return value;
  }
  return -1.0;  // absent
}

std::optional<CorridorQuery> pathCorridor(const BodyPose& body, double length_m,
                                          double half_width_m) {
  const double speed = std::hypot(body.velocity_m_s.x, body.velocity_m_s.z);
  if (speed < 1e-6) return std::nullopt;  // standing still: no path
  return CorridorQuery{body.position_m,
                       Vec3(body.velocity_m_s.x / speed, 0.0, body.velocity_m_s.z / speed),
                       length_m, half_width_m};
}

// "CONTROLLER:OBJECT<kind>N" appended to `id`, with `kind` ":monitor:" or ":immediate:".
void appendPeripheralId(std::string& id, const std::string& controller, const std::string& object,
                        std::string_view kind, std::uint64_t n) {
  char digits[20];
  const auto end = std::to_chars(std::begin(digits), std::end(digits), n).ptr;
  id.append(controller).append(":").append(object).append(kind).append(digits, end);
}

}  // namespace

// R17 Peripheral controllers: which objects each controller finds relevant.
bool AttentionManager::selects(const Controller& c, const ObjectState& object,
                               const WorldView::PerceivedPoint& point) const {
  switch (c.spec.kind) {
    case ControllerKind::kInterest:
      return object.interest > 0.0;
    case ControllerKind::kMoving:
    case ControllerKind::kPath:
      return selects(c, point);
    case ControllerKind::kTag:
    case ControllerKind::kReact:  // R34 Reactive actions: first of all a tag controller
      return tagValue(object, c.spec.tag_name) >= 0.0;
  }
  return false;
}

// The moving and path controllers decide on the point alone.
bool AttentionManager::selects(const Controller& c, const WorldView::PerceivedPoint& point) const {
  if (c.spec.kind == ControllerKind::kMoving)
    return point.speed_m_s > c.params.moving_speed_threshold_m_s;
  return c.corridor &&
         c.corridor->matches(point.position_m.x, point.position_m.z, point.horizontal_radius_m);
}

// R17 Peripheral controllers: whether a controller that asks for looks (all but kInterest's) may
// select the object, from its point alone: false means none does. A tagged object may be a tag
// controller's, which the full state decides.
bool AttentionManager::mayAskFor(const WorldView::PerceivedPoint& point) const {
  for (const auto& c : controllers_) {
    switch (c.spec.kind) {
      case ControllerKind::kInterest:
        break;
      case ControllerKind::kMoving:
      case ControllerKind::kPath:
        if (selects(c, point)) return true;
        break;
      case ControllerKind::kTag:
      case ControllerKind::kReact:
        if (point.has_tags) return true;
        break;
    }
  }
  return false;
}

// R18 Time to contact: no new request for an object that is the focus or has an immediate request
// pending. A monitored object is not "dealt with" until it is looked at: when it grows imminent it
// still becomes an immediate request. Compared by id only when the serial matches, so the
// common case costs an integer comparison.
bool AttentionManager::busyWith(const ObjectState& object, const WorldView& view) const {
  if (view.isPerson(object)) {  // R27 Characters perceive characters
    const auto aims = [&](const Target& t) {
      return t.kind == TargetKind::kCharacter && t.character_id == object.id;
    };
    return (look_ && aims(look_->target)) ||
           (pending_immediate_ && aims(pending_immediate_->target));
  }
  const auto aims = [&](const Target& t) {
    return t.kind == TargetKind::kObject && t.object_id == object.id;
  };
  const std::uint32_t serial = view.serialOf(object);
  return (look_ && look_->object_serial == serial && aims(look_->target)) ||
         (pending_immediate_ && aims(pending_immediate_->target));
}

// The controllers' requests are built in the buffers of ended ones (spare_requests_), their
// ids "CONTROLLER:OBJECT:monitor|immediate:N" longer than a string holds without the heap.
void AttentionManager::submitPeripheralMonitor(const Controller& c, const ObjectState& object,
                                               const WorldView& view, const Emitter& emit) {
  Request request = spare_requests_.take();
  appendPeripheralId(request.id, c.name, object.id, ":monitor:", ++peripheral_requests_);
  request.requester = c.name;
  aimAt(object, view, request.target);
  request.interval_s = c.params.peripheral_monitor_interval_s;
  request.min_distance_m = 0.0;  // stop monitoring once it is behind
  submitMonitor(std::move(request), view, emit);
}

void AttentionManager::submitPeripheralImmediate(const Imminent& imminent, const WorldView& view,
                                                 const Emitter& emit) {
  Request request = spare_requests_.take();
  appendPeripheralId(request.id, imminent.controller->name, imminent.object->id,
                     ":immediate:", ++peripheral_requests_);
  request.requester = imminent.controller->name;
  aimAt(*imminent.object, view, request.target);
  request.min_distance_m = kNoMinimumDistance;  // whatever is about to hit, wherever it is
  acceptImmediate(std::move(request), Source::kPeripheral, view, emit);
}

// R41 Perception rate: a character perceives on one tick in k, k the tick rate over
// perception_hz (every tick at 0), on the ticks where (tick + phase) % k == 0, its phase a
// fixed hash of its id so that each tick perceives about 1/k of the characters.
int AttentionManager::perceptionPeriodTicks(const WorldView& view) const {
  if (profile_->perception_hz <= 0.0) return 1;
  return std::max(1, static_cast<int>(std::lround(1.0 / (view.dt * profile_->perception_hz))));
}

bool AttentionManager::perceivesThisTick(const WorldView& view) const {
  const int k = perceptionPeriodTicks(view);
  const auto phase = static_cast<std::int64_t>(fnv1a64(id_) % static_cast<std::uint64_t>(k));
  return (view.tick + phase) % k == 0;
}

// Threat lane: all that could be imminent or meet the body within the collision horizon
// (R18 Time to contact), objects and, with R27, the other characters. It is gathered every tick,
// perceiving or not, for the collision courses (R19 Awareness list).
bool AttentionManager::gatherThreatLane(const WorldView& view) {
  candidates_.clear();
  if (controllers_.empty()) return false;
  const double body_speed = glm::length(body_.velocity_m_s);
  double horizon_s = profile_->collision_horizon_s;
  for (const auto& c : controllers_) horizon_s = std::max(horizon_s, c.params.imminent_ttc_s);
  ThreatLane::Reach reach;
  reach.object_reach_m = (view.maxObjectSpeed() + body_speed) * horizon_s + profile_->body_radius_m;
  reach.people = profile_->perceive_characters != 0.0 && view.hasPeople();
  if (reach.people) {
    reach.person_reach_m =
        (view.maxPersonSpeed() + body_speed) * horizon_s + profile_->body_radius_m;
  }
  threat_radius_m_ = std::max(reach.object_reach_m, reach.person_reach_m);
  threat_lane_.gather(view, GazeMotor::eyeCentre(body_), body_speed, reach, candidates_);
  return reach.people;
}

void AttentionManager::perceive(const WorldView& view, const Emitter& emit) {
  const bool people = gatherThreatLane(view);
  if (controllers_.empty()) return;
  const Vec3 eye = GazeMotor::eyeCentre(body_);
  const Vec3 vision = motor_.gazeDirection(body_);  // R16: the current centre of vision
  const Periphery periphery(eye, vision, profile_->peripheral_half_angle_deg,
                            profile_->perception_range_m);
  // Path lane: the corridor along the body's velocity (R17 Peripheral controllers).
  for (auto& c : controllers_) {
    c.corridor = c.spec.kind == ControllerKind::kPath
                     ? pathCorridor(body_, c.params.path_length_m, c.params.path_half_width_m)
                     : std::nullopt;
    if (!c.corridor) continue;
    view.query(*c.corridor, people, candidates_);
  }
  // Sweep lane: one phase of the whole periphery a tick, all of it every kSweepPhases ticks;
  // perceiving on one tick in k (R41 Perception rate), the phases of the k ticks since it last
  // perceived.
  const int period = perceptionPeriodTicks(view);
  for (int back = 0; back < std::min(period, kSweepPhases) && back <= view.tick; ++back) {
    const int phase =
        period >= kSweepPhases ? -1 : static_cast<int>((view.tick - back) % kSweepPhases);
    const DiskQuery sweep{eye, profile_->perception_range_m, phase};
    view.query(sweep, people, candidates_);
  }
  std::sort(candidates_.begin(), candidates_.end());
  candidates_.erase(std::unique(candidates_.begin(), candidates_.end()), candidates_.end());

  Imminent best;
  for (const std::uint32_t index : candidates_) {
    const WorldView::PerceivedPoint& point = view.point(index);
    if (!periphery.contains(point.position_m)) continue;  // R16: outside, nothing captures
    const std::uint32_t serial = point.serial;
    if (serial == person_serial_) continue;  // R27 Characters perceive characters: not itself
    // What is on the list already can only be captured or grow imminent (R18 Time to contact)
    // through a controller that asks for looks; most candidates are skipped here on their point.
    const std::uint32_t* aware = aware_index_.find(serial);
    if (aware != nullptr && !mayAskFor(point)) continue;
    const ObjectState& object = view.perceived(index);
    bool selected = false;
    const Controller* requesting = nullptr;  // the first controller that may ask for a look
    const Controller* imminent_by = nullptr;
    double ttc_s = std::numeric_limits<double>::infinity();
    bool contact_known = false;
    for (const auto& c : controllers_) {
      if (!selects(c, object, point)) continue;
      selected = true;
      if (c.spec.kind == ControllerKind::kInterest) continue;  // awareness only
      if (requesting == nullptr) requesting = &c;
      if (!contact_known) {
        ttc_s = timeToContact(body_, object).ttc_s;
        contact_known = true;
      }
      if (imminent_by == nullptr && ttc_s < c.params.imminent_ttc_s) imminent_by = &c;
    }
    if (!selected) continue;
    const bool busy = busyWith(object, view);
    const bool imminent = imminent_by != nullptr && !busy;
    const bool capture =
        requesting != nullptr && !busy && (aware == nullptr || (*aware & kCaptured) == 0);
    const bool unaware = aware == nullptr;
    if (!imminent && !capture && !unaware) continue;  // nothing new: spare the ray test
    if (view.occluded(eye, object.position_m, &object)) continue;  // R16: only what is seen
    std::uint32_t* entry = markAware(object, view, emit);          // R19 Awareness list
    if (requesting != nullptr) *entry |= kCaptured;
    if (imminent) {
      // R18 Time to contact: the most imminent of the tick becomes an immediate request.
      if (best.object == nullptr || ttc_s < best.ttc_s) best = {&object, ttc_s, imminent_by};
    } else if (capture) {
      // R18 Time to contact: a monitor with its probability (a tag's value scales it), else
      // awareness only.
      const bool tagged = requesting->spec.kind == ControllerKind::kTag ||
                          requesting->spec.kind == ControllerKind::kReact;
      const double tag = tagged ? tagValue(object, requesting->spec.tag_name) : 1.0;
      if (rng_.bernoulli(requesting->params.p_monitor_peripheral * tag)) {
        submitPeripheralMonitor(*requesting, object, view, emit);
      }
    }
  }
  // LOCK_BUSY is handled by asking again next tick: the object is still found then.
  if (best.object != nullptr && lock_holder_.empty()) submitPeripheralImmediate(best, view, emit);
}

// R19 output for navigation: aware objects among this tick's candidates (the threat lane
// holds every object that can meet the body within the horizon) on a collision course.
void AttentionManager::findCollisions(const WorldView& view, Frame& frame) {
  auto& courses = frame.collisions;
  course_slots_.recycle(courses);  // written into the last tick's courses, buffers kept
  const double reach = threat_radius_m_;
  for (const std::uint32_t index : candidates_) {
    const WorldView::PerceivedPoint& point = view.point(index);
    if (point.serial == person_serial_) continue;
    const double dx = point.position_m.x - body_.position_m.x;
    const double dz = point.position_m.z - body_.position_m.z;
    const double r = reach + point.horizontal_radius_m;
    if (dx * dx + dz * dz > r * r) continue;  // a sweep-lane object, too far to meet in time
    if (!aware_index_.contains(point.serial)) continue;
    const ObjectState& object = view.perceived(index);
    if (const auto t =
            collisionTime(body_, profile_->body_radius_m, object, profile_->collision_horizon_s)) {
      CollisionCourse& course = course_slots_.append(courses);
      course.object = object.id;
      course.ttc_s = *t;
    }
  }
  // Soonest first, ties in candidate order: an insertion sort, stable like std::stable_sort
  // but without its temporary buffer (an allocation a character a tick; there are few).
  for (std::size_t i = 1; i < courses.size(); ++i) {
    for (std::size_t j = i; j > 0 && courses[j].ttc_s < courses[j - 1].ttc_s; --j)
      std::swap(courses[j], courses[j - 1]);
  }
}

// R34 Reactive actions: a react controller's tagged object, aware and on a collision course (this
// tick's collisions), within within_m of the body: the world starts the controller's action on it.
void AttentionManager::findReactions(const WorldView& view, const Frame& frame) {
  reactions_.clear();
  for (const Controller& c : controllers_) {
    if (c.spec.kind != ControllerKind::kReact) continue;
    for (const CollisionCourse& course : frame.collisions) {
      const ObjectState* object = view.findPerceived(course.object);
      if (object == nullptr || tagValue(*object, c.spec.tag_name) < 0.0) continue;
      const std::uint32_t serial = view.serialOf(*object);
      if (reacted_.contains(serial)) continue;
      if (timeToContact(body_, *object).distance_m > c.spec.within_m) continue;
      reactions_.push_back({c.name, c.spec.action, targetOf(*object, view), serial});
    }
  }
}

}  // namespace gazecast
