#include "gazecast/world.hpp"

#include "common/geometry.hpp"
#include "world/world_impl.hpp"

#include <algorithm>
#include <cmath>
#include <compare>
#include <iterator>
#include <tuple>
#include <utility>

namespace gazecast {

Status checkWorldDef(const WorldDef& def) {
  if (!(std::isfinite(def.tick_hz) && def.tick_hz >= kMinTickHz && def.tick_hz <= kMaxTickHz)) {
    return Status::invalid("tick_hz must be in [1, 1000]");
  }
  return {};
}

World::World(WorldDef def) : impl_(std::make_unique<Impl>()) {
  if (!checkWorldDef(def).ok()) def.tick_hz = defaultWorldDef().tick_hz;
  impl_->def = def;
  impl_->view.dt = impl_->tickSeconds();
  impl_->view.perceived_index_ = makeSpatialIndex(def.spatial_index);
  impl_->view.index_occluders_ = makeSpatialIndex(def.spatial_index);
  impl_->view.characters_ = &impl_->characters;
  impl_->view.character_index_ = &impl_->character_index;
}

void WorldImpl::refreshPeople() {
  view.people_live_ =
      characters.size() >= 2 &&
      std::any_of(characters.begin(), characters.end(),
                  [](const AttentionManager& c) { return c.profile().perceive_characters != 0.0; });
  if (!view.people_live_) return;
  // Ids, interests and tags change only with the characters; the poses every tick.
  if (people_stale || view.people_.size() != characters.size()) {
    view.people_.clear();
    view.people_serials_.clear();
    for (const auto& c : characters) {
      view.people_.push_back(c.perceivedAs());
      view.people_serials_.push_back(c.personSerial());
    }
    people_stale = false;
  }
  view.max_person_speed_ = 0.0;
  for (std::size_t i = 0; i < characters.size(); ++i) {
    characters[i].updatePerceived(view.people_[i]);
    view.max_person_speed_ =
        std::max(view.max_person_speed_, glm::length(characters[i].body().velocity_m_s));
  }
  view.perceived_index_->rebuildPeople(view.people_);
  refreshPoints(view.people_, view.people_serials_, view.people_points_);
}

void WorldImpl::refreshStepOrder(std::int64_t tick) {
  // Walkers cross a cell in seconds: sorting again every second keeps neighbours together.
  constexpr std::int64_t kResortTicks = 60;
  const std::size_t n = characters.size();
  if (step_order.size() == n && tick - step_order_tick < kResortTicks) return;
  step_keys.resize(n);  // kept between sorts, so a sort allocates nothing once warm
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = characters[i].body().position_m;
    step_keys[i] = {static_cast<std::int64_t>(std::floor(p.z / kCellSizeM)),
                    static_cast<std::int64_t>(std::floor(p.x / kCellSizeM)),
                    static_cast<std::uint32_t>(i)};
  }
  std::sort(step_keys.begin(), step_keys.end());  // rows, then columns, then character order
  step_order.resize(n);
  step_position.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    const std::uint32_t i = std::get<2>(step_keys[p]);
    step_order[p] = i;
    step_position[i] = static_cast<std::uint32_t>(p);
  }
  step_order_tick = tick;
}

void WorldImpl::stepCharacters(StepResult& r, const Emitter& emit) {
  // A range of at least this many characters pays for its hand-over to another thread.
  constexpr std::size_t kMinRange = 32;
  const std::size_t n = characters.size();
  const std::size_t threads = runner ? static_cast<std::size_t>(std::max(1, runner->threads())) : 1;
  // A few ranges per thread, so one slow range does not leave the others idle.
  const std::size_t ranges =
      threads == 1 ? 1 : std::max<std::size_t>(1, std::min(n / kMinRange, 4 * threads));
  refreshStepOrder(emit.tick);
  if (range_outputs.size() < ranges) range_outputs.resize(ranges);
  step_spans.resize(n);
  // Each range writes its own frames, buffers and spans and reads the view, which no one
  // writes during the characters' steps (each character's state is its own).
  const auto step_range = [&](std::size_t k) {
    RangeOutput& out = range_outputs[k];
    // One range takes its slots from the result's pools and hands them back by moving;
    // several have their own, their threads apart, and are copied.
    const Emitter range_emit{&out.events,
                             &out.awareness,
                             emit.tick,
                             emit.t,
                             ranges == 1 ? emit.event_slots : &out.event_slots,
                             ranges == 1 ? emit.awareness_slots : &out.awareness_slots};
    for (std::size_t p = k * n / ranges; p < (k + 1) * n / ranges; ++p) {
      const std::size_t i = step_order[p];
      StepSpan& span = step_spans[p];
      span.range = static_cast<std::uint32_t>(k);
      span.events_begin = static_cast<std::uint32_t>(out.events.size());
      span.awareness_begin = static_cast<std::uint32_t>(out.awareness.size());
      characters[i].step(view, range_emit, r.frames[i]);
      span.events_end = static_cast<std::uint32_t>(out.events.size());
      span.awareness_end = static_cast<std::uint32_t>(out.awareness.size());
    }
  };
  if (ranges == 1) {
    step_range(0);
  } else {
    runner->run(ranges, TaskFn(step_range));
  }
  // In character order, as if each had stepped after the one before it.
  for (std::size_t i = 0; i < n; ++i) {
    const StepSpan& span = step_spans[step_position[i]];
    RangeOutput& out = range_outputs[span.range];
    for (std::uint32_t e = span.events_begin; e < span.events_end; ++e) {
      if (ranges == 1) {
        emit.events->push_back(std::move(out.events[e]));
      } else {
        emit.event_slots->append(*emit.events) = out.events[e];
      }
    }
    for (std::uint32_t a = span.awareness_begin; a < span.awareness_end; ++a) {
      if (ranges == 1) {
        emit.awareness->push_back(std::move(out.awareness[a]));
      } else {
        emit.awareness_slots->append(*emit.awareness) = out.awareness[a];
      }
    }
  }
  for (std::size_t k = 0; k < ranges; ++k) {
    RangeOutput& out = range_outputs[k];
    if (ranges == 1) {  // moved out: nothing left to keep
      out.events.clear();
      out.awareness.clear();
    } else {
      out.event_slots.recycle(out.events);
      out.awareness_slots.recycle(out.awareness);
    }
  }
}

void World::setTaskRunner(std::shared_ptr<TaskRunner> runner) { impl_->runner = std::move(runner); }

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const WorldDef& World::def() const { return impl_->def; }
std::int64_t World::nextTick() const { return impl_->next_tick; }
double World::tickSeconds() const { return impl_->tickSeconds(); }

void WorldImpl::upsertObject(const ObjectState& object) {
  if (const auto it = view.index_.find(object.id); it != view.index_.end()) {
    view.objects_[it->second] = object;
  } else {
    view.objects_.push_back(object);
    view.serials_.push_back(view.next_serial_++);
    view.index_.emplace(object.id, view.objects_.size() - 1);
  }
  spatial_dirty = true;
  layoutChanged();
}

bool WorldImpl::removeObject(const std::string& id) {
  const auto it = view.index_.find(id);
  if (it == view.index_.end()) return false;
  const std::uint32_t serial = view.serials_[it->second];
  view.objects_.erase(view.objects_.begin() + static_cast<std::ptrdiff_t>(it->second));
  view.serials_.erase(view.serials_.begin() + static_cast<std::ptrdiff_t>(it->second));
  rebuildIdIndex();
  spatial_dirty = true;
  layoutChanged();
  refreshSpatial();
  const Emitter emit = betweenSteps();
  for (auto& c : characters) c.onObjectRemoved(id, serial, emit);
  return true;
}

const ObjectState* World::findObject(const std::string& id) const { return impl_->view.find(id); }
std::size_t World::objectCount() const { return impl_->view.objects_.size(); }

std::vector<std::string> World::objectIds() const {
  std::vector<std::string> ids;
  ids.reserve(impl_->view.objects_.size());
  for (const auto& o : impl_->view.objects_) ids.push_back(o.id);
  return ids;
}

std::vector<std::string> World::characterIds() const {
  std::vector<std::string> ids;
  ids.reserve(impl_->characters.size());
  for (const auto& c : impl_->characters) ids.push_back(c.id());
  return ids;
}

std::size_t World::characterCount() const { return impl_->characters.size(); }

const Profile* World::findProfile(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? nullptr : &c->profile();
}

const Tracking* World::findTracking(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? nullptr : &c->tracking();
}

const TrackedPose* World::findTrackedPose(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? nullptr : c->trackedPose();
}

const BodyPose* World::findBody(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? nullptr : &c->body();
}

std::vector<ControllerSpec> World::controllers(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? std::vector<ControllerSpec>{} : c->controllers();
}

std::optional<double> World::findInterest(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? std::nullopt : std::optional<double>(c->interest());
}

std::vector<std::pair<std::string, double>> World::tags(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? std::vector<std::pair<std::string, double>>{} : c->tags();
}

std::vector<World::ConversationInfo> World::conversations() const {
  std::vector<ConversationInfo> list;
  for (const auto& c : impl_->conversations) list.push_back({c.id(), c.members(), c.speaker()});
  return list;
}

std::vector<World::ActionInfo> World::actions() const {
  std::vector<ActionInfo> list;
  for (const auto& a : impl_->actions)
    list.push_back({a.character(), a.name(), a.currentPeriod(), a.requester()});
  return list;
}

std::vector<std::string> World::actionNames() const {
  std::vector<std::string> names;
  for (const auto& [name, action] : impl_->action_templates) names.push_back(name);
  return names;
}

const ActionTemplate* World::findActionTemplate(const std::string& name) const {
  const auto it = impl_->action_templates.find(name);
  return it == impl_->action_templates.end() ? nullptr : &it->second;
}

std::vector<std::string> World::awareness(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? std::vector<std::string>{} : c->awareness(impl_->view);
}

const StepResult& World::step() {
  Impl& w = *impl_;
  const std::int64_t tick = w.next_tick;
  const double t = w.timeOf(tick);
  w.view.tick = tick;
  w.view.t = t;
  w.refreshSpatial();
  for (auto& c : w.characters) c.followTrackedHead();  // R36: under their heads, whatever came
  w.refreshPeople();
  w.view.poses_.resize(w.characters.size());
  for (std::size_t i = 0; i < w.characters.size(); ++i) w.view.poses_[i] = poseOf(w.characters[i]);
  w.view.poses_live_ = true;
  StepResult& r = w.result;
  r.tick = tick;
  r.t = t;
  // The last result's events and changes go back to their pools; the commands' come first.
  w.event_slots.recycle(r.events);
  w.awareness_slots.recycle(r.awareness);
  w.contact_slots.recycle(r.contacts);
  std::move(w.pending_events.begin(), w.pending_events.end(), std::back_inserter(r.events));
  std::move(w.pending_awareness.begin(), w.pending_awareness.end(),
            std::back_inserter(r.awareness));
  w.pending_events.clear();
  w.pending_awareness.clear();
  // A new character's frame: the strings that name what it looks at get their buffers now,
  // not in the tick of its first look at another character (R26, R28), and room for a few
  // who look at it (more grow the list once, as the crowd gathers).
  constexpr std::size_t kLookedAtByReserve = 4;
  const std::size_t first_new = r.frames.size();
  r.frames.resize(w.characters.size());
  for (std::size_t i = first_new; i < r.frames.size(); ++i) {
    Frame& f = r.frames[i];
    for (std::string* s : {&f.focus_object, &f.focus_character, &f.looking_at, &f.eye_contact})
      s->reserve(kIdBufferBytes);
    f.looked_at_by.reserve(kLookedAtByReserve);
  }
  const Emitter emit{&r.events, &r.awareness, tick, t, &w.event_slots, &w.awareness_slots};
  // R29 Conversation gaze: conversations ask for their members' next looks, which this tick then
  // processes.
  for (auto& conversation : w.conversations)
    conversation.step(w.characters, w.character_index, w.view, emit);
  w.stepActions(emit);  // R33 Action templates: likewise the periods that begin now
  w.stepCharacters(r, emit);
  w.startReactions(emit);  // R34 Reactive actions
  w.updateMutualGaze(r);
  w.view.people_live_ = false;  // R27: stand-ins for this tick only, refreshed by the next
  w.view.poses_live_ = false;
  // Dead reckoning to the next tick, so that what a client sets before a tick (a snapshot
  // or a pose stamped with that tick's time) is exactly what that tick computes with.
  for (auto& o : w.view.objects_) o.position_m += o.velocity_m_s * w.view.dt;
  for (auto& c : w.characters) c.moveBody(w.view.dt);
  w.spatial_dirty = w.spatial_dirty || w.view.max_object_speed_ > 0.0;
  ++w.next_tick;
  return r;
}

StepResult World::end(Reason reason) {
  Impl& w = *impl_;
  StepResult r;
  const bool pending = !w.pending_events.empty() || !w.pending_awareness.empty();
  r.tick = pending ? w.next_tick : std::max<std::int64_t>(0, w.next_tick - 1);
  r.t = w.timeOf(r.tick);
  r.events.swap(w.pending_events);
  r.awareness.swap(w.pending_awareness);
  const Emitter emit{&r.events, &r.awareness, r.tick, r.t, nullptr, nullptr};
  for (auto& c : w.characters) c.cancelAll(reason, emit);
  for (auto& action : w.actions) action.cancel(w.find(action.character()), reason, false, emit);
  w.actions.clear();
  // R28 Mutual gaze: contact held to the end ends with the world.
  for (const auto& [a, b] : w.contacts) r.contacts.push_back({r.tick, r.t, a, b, false});
  w.contacts.clear();
  return r;
}

}  // namespace gazecast
