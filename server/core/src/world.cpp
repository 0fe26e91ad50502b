#include "gazecast/world.hpp"

#include "attention_manager.hpp"
#include "geometry.hpp"
#include "world_view.hpp"

#include <cmath>
#include <sstream>
#include <unordered_map>

namespace gazecast {

bool WorldView::occluded(const Vec3& from, const Vec3& to, const ObjectState* target) const {
  return index_occluders_->segmentBlocked(from, to, target);
}

namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string quoted(const std::string& id) { return "'" + id + "'"; }

Error validateObject(const ObjectState& o) {
  const std::string where = "object " + quoted(o.id) + ": ";
  if (o.id.empty()) return "object: id must not be empty";
  if (!finite(o.position_m)) return where + "position_m must be finite";
  if (!finite(o.velocity_m_s)) return where + "velocity_m_s must be finite";
  if (const auto* s = std::get_if<Sphere>(&o.shape)) {
    if (!(std::isfinite(s->radius_m) && s->radius_m > 0.0))
      return where + "sphere radius_m must be > 0";
  } else {
    const Vec3 h = std::get<Box>(o.shape).half_extents_m;
    if (!finite(h) || h.x <= 0.0 || h.y <= 0.0 || h.z <= 0.0) {
      return where + "box half_extents_m must all be > 0";
    }
  }
  if (!(o.interest >= 0.0 && o.interest <= 1.0)) return where + "interest must be in [0, 1]";
  for (const auto& [name, value] : o.tags) {
    if (name.empty()) return where + "tag names must not be empty";
    if (!(value >= 0.0 && value <= 1.0))
      return where + "tag " + quoted(name) + " must be in [0, 1]";
  }
  return std::nullopt;
}

Error validateBody(const BodyPose& b, const std::string& character) {
  const std::string where = "character " + quoted(character) + ": ";
  if (!finite(b.position_m)) return where + "position_m must be finite";
  if (!finite(b.velocity_m_s)) return where + "velocity_m_s must be finite";
  if (!std::isfinite(b.heading_deg)) return where + "heading_deg must be finite";
  if (!(std::isfinite(b.eye_height_m) && b.eye_height_m > 0.0 && b.eye_height_m <= 10.0)) {
    return where + "eye_height_m must be in (0, 10]";
  }
  if (!(b.ipd_m >= 0.0 && b.ipd_m <= 0.2)) return where + "ipd_m must be in [0, 0.2]";
  return std::nullopt;
}

Error validateTarget(const Target& t, const std::string& where) {
  switch (t.kind) {
    case TargetKind::kObject:
      if (t.object_id.empty()) return where + "target object id must not be empty";
      return std::nullopt;
    case TargetKind::kLocation:
      if (!finite(t.point)) return where + "target location must be finite";
      return std::nullopt;
    case TargetKind::kLocal:
      if (!finite(t.point) || glm::length(t.point) < 1e-9) {
        return where + "target local direction must be finite and non-zero";
      }
      return std::nullopt;
  }
  return where + "unknown target kind";
}

Error validateRequest(const Request& r) {
  const std::string where = "request " + quoted(r.id) + ": ";
  if (r.id.empty()) return "request: id must not be empty";
  if (auto e = validateTarget(r.target, where)) return e;
  if (!(std::isfinite(r.interval_s) && r.interval_s >= 0.0))
    return where + "interval_s must be >= 0";
  if (std::isnan(r.min_distance_m)) return where + "min_distance_m must be a number";
  if (r.max_times && *r.max_times < 1) return where + "max_times must be >= 1";
  return std::nullopt;
}

}  // namespace

struct World::Impl {
  WorldDef def;
  std::int64_t next_tick = 0;
  WorldView view;
  bool spatial_dirty = true;  // objects changed since the spatial indices were built
  std::vector<AttentionManager> characters;
  std::unordered_map<std::string, std::size_t> character_index;
  // Events and awareness changes of calls made between steps, stamped with next_tick.
  std::vector<Event> pending_events;
  std::vector<AwarenessChange> pending_awareness;
  StepResult result;

  double tickSeconds() const { return 1.0 / def.tick_hz; }
  double timeOf(std::int64_t tick) const { return static_cast<double>(tick) / def.tick_hz; }

  Emitter betweenSteps() {
    return {&pending_events, &pending_awareness, next_tick, timeOf(next_tick)};
  }
  AttentionManager* find(const std::string& id) {
    const auto it = character_index.find(id);
    return it == character_index.end() ? nullptr : &characters[it->second];
  }
  void rebuildIdIndex() {
    view.index_.clear();
    for (std::size_t i = 0; i < view.objects_.size(); ++i)
      view.index_.emplace(view.objects_[i].id, i);
  }
  // The spatial indices see the objects as they stand; rebuilt (O(n)) when they changed.
  void refreshSpatial() {
    if (!spatial_dirty) return;
    view.index_all_->rebuild(view.objects_, false);
    view.index_occluders_->rebuild(view.objects_, true);
    view.max_object_speed_ = 0.0;
    for (const auto& o : view.objects_) {
      view.max_object_speed_ = std::max(view.max_object_speed_, glm::length(o.velocity_m_s));
    }
    spatial_dirty = false;
  }
};

World::World(WorldDef def) : impl_(std::make_unique<Impl>()) {
  if (!(std::isfinite(def.tick_hz) && def.tick_hz >= 1.0 && def.tick_hz <= 1000.0))
    def.tick_hz = 60.0;
  impl_->def = def;
  impl_->view.dt = impl_->tickSeconds();
  impl_->view.index_all_ = makeSpatialIndex(def.spatial_index);
  impl_->view.index_occluders_ = makeSpatialIndex(def.spatial_index);
}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const WorldDef& World::def() const { return impl_->def; }

Error World::checkObject(const ObjectState& object) { return validateObject(object); }
Error World::checkBody(const BodyPose& body, const std::string& character) {
  return validateBody(body, character);
}
std::int64_t World::nextTick() const { return impl_->next_tick; }
double World::tickSeconds() const { return impl_->tickSeconds(); }

Error World::upsertObject(const ObjectState& object) {
  if (auto e = validateObject(object)) return e;
  auto& view = impl_->view;
  if (const auto it = view.index_.find(object.id); it != view.index_.end()) {
    view.objects_[it->second] = object;
  } else {
    view.objects_.push_back(object);
    view.serials_.push_back(view.next_serial_++);
    view.index_.emplace(object.id, view.objects_.size() - 1);
  }
  impl_->spatial_dirty = true;
  return std::nullopt;
}

bool World::removeObject(const std::string& id) {
  auto& view = impl_->view;
  const auto it = view.index_.find(id);
  if (it == view.index_.end()) return false;
  const std::uint32_t serial = view.serials_[it->second];
  view.objects_.erase(view.objects_.begin() + static_cast<std::ptrdiff_t>(it->second));
  view.serials_.erase(view.serials_.begin() + static_cast<std::ptrdiff_t>(it->second));
  impl_->rebuildIdIndex();
  impl_->spatial_dirty = true;
  impl_->refreshSpatial();
  const Emitter emit = impl_->betweenSteps();
  for (auto& c : impl_->characters) c.onObjectRemoved(id, serial, emit);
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

const Profile* World::findProfile(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? nullptr : &c->profile();
}

Error World::addCharacter(const CharacterDef& def) {
  if (def.id.empty()) return "character: id must not be empty";
  if (impl_->character_index.contains(def.id))
    return "character " + quoted(def.id) + ": already exists";
  if (auto e = validateBody(def.body, def.id)) return e;
  if (auto e = validateProfile(def.profile)) return "character " + quoted(def.id) + ": " + *e;
  const auto controllers = def.controllers.value_or(defaultControllers());
  if (auto e = validateControllers(controllers)) return "character " + quoted(def.id) + ": " + *e;
  for (const auto& object_id : def.aware_of) {
    if (impl_->view.find(object_id) == nullptr) {
      return "character " + quoted(def.id) + ": aware_of names unknown object " + quoted(object_id);
    }
  }
  impl_->characters.emplace_back(def.id, def.profile, def.body, impl_->def.seed);
  impl_->characters.back().setControllers(controllers);
  impl_->character_index.emplace(def.id, impl_->characters.size() - 1);
  const Emitter emit = impl_->betweenSteps();
  for (const auto& object_id : def.aware_of) {
    impl_->characters.back().markAware(*impl_->view.find(object_id), impl_->view, emit);
  }
  return std::nullopt;
}

Error World::setBody(const std::string& character, const BodyPose& body) {
  AttentionManager* c = impl_->find(character);
  if (c == nullptr) return "character " + quoted(character) + ": not found";
  if (auto e = validateBody(body, character)) return e;
  c->setBody(body);
  return std::nullopt;
}

Error World::setProfile(const std::string& character, const Profile& profile) {
  AttentionManager* c = impl_->find(character);
  if (c == nullptr) return "character " + quoted(character) + ": not found";
  if (auto e = validateProfile(profile)) return "character " + quoted(character) + ": " + *e;
  c->setProfile(profile);
  return std::nullopt;
}

Error World::setControllers(const std::string& character,
                            const std::vector<ControllerSpec>& controllers) {
  AttentionManager* c = impl_->find(character);
  if (c == nullptr) return "character " + quoted(character) + ": not found";
  if (auto e = validateControllers(controllers))
    return "character " + quoted(character) + ": " + *e;
  c->setControllers(controllers);
  return std::nullopt;
}

Error World::addController(const std::string& character, const ControllerSpec& controller) {
  const AttentionManager* c = impl_->find(character);
  if (c == nullptr) return "character " + quoted(character) + ": not found";
  auto list = c->controllers();
  list.push_back(controller);
  return setControllers(character, list);
}

Error World::removeController(const std::string& character, const std::string& name) {
  const AttentionManager* c = impl_->find(character);
  if (c == nullptr) return "character " + quoted(character) + ": not found";
  auto list = c->controllers();
  const auto erased =
      std::erase_if(list, [&](const ControllerSpec& s) { return s.name() == name; });
  if (erased == 0) return "character " + quoted(character) + ": no controller " + quoted(name);
  return setControllers(character, list);
}

std::vector<ControllerSpec> World::controllers(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? std::vector<ControllerSpec>{} : c->controllers();
}

bool World::removeCharacter(const std::string& character) {
  const auto it = impl_->character_index.find(character);
  if (it == impl_->character_index.end()) return false;
  const std::size_t index = it->second;
  impl_->characters[index].cancelAll(Reason::kCharacterRemoved, impl_->betweenSteps());
  impl_->characters.erase(impl_->characters.begin() + static_cast<std::ptrdiff_t>(index));
  impl_->character_index.clear();
  for (std::size_t i = 0; i < impl_->characters.size(); ++i) {
    impl_->character_index.emplace(impl_->characters[i].id(), i);
  }
  return true;
}

std::size_t World::characterCount() const { return impl_->characters.size(); }

const BodyPose* World::findBody(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? nullptr : &c->body();
}

std::vector<std::string> World::awareness(const std::string& character) const {
  const AttentionManager* c = impl_->find(character);
  return c == nullptr ? std::vector<std::string>{} : c->awareness();
}

std::variant<SubmitOutcome, std::string> World::submitImmediate(const std::string& character,
                                                                const Request& request) {
  AttentionManager* c = impl_->find(character);
  if (c == nullptr) return "character " + quoted(character) + ": not found";
  if (auto e = validateRequest(request)) return *e;
  impl_->refreshSpatial();
  return c->submitImmediate(request, impl_->view, impl_->betweenSteps());
}

std::variant<SubmitOutcome, std::string> World::submitMonitor(const std::string& character,
                                                              const Request& request) {
  AttentionManager* c = impl_->find(character);
  if (c == nullptr) return "character " + quoted(character) + ": not found";
  if (auto e = validateRequest(request)) return *e;
  impl_->refreshSpatial();
  return c->submitMonitor(request, impl_->view, impl_->betweenSteps());
}

std::variant<int, std::string> World::purge(const std::string& character,
                                            const PurgeFilter& filter) {
  AttentionManager* c = impl_->find(character);
  if (c == nullptr) return "character " + quoted(character) + ": not found";
  if (filter.by == PurgeFilter::By::kTarget) {
    if (auto e = validateTarget(filter.target, "purge: ")) return *e;
  } else if (filter.name.empty()) {
    return std::string("purge: request id or requester must not be empty");
  }
  return c->purge(filter, impl_->betweenSteps());
}

const StepResult& World::step() {
  Impl& w = *impl_;
  const std::int64_t tick = w.next_tick;
  const double t = w.timeOf(tick);
  w.view.tick = tick;
  w.view.t = t;
  w.refreshSpatial();
  StepResult& r = w.result;
  r.tick = tick;
  r.t = t;
  r.events.swap(w.pending_events);
  r.awareness.swap(w.pending_awareness);
  w.pending_events.clear();
  w.pending_awareness.clear();
  r.frames.resize(w.characters.size());
  const Emitter emit{&r.events, &r.awareness, tick, t};
  for (std::size_t i = 0; i < w.characters.size(); ++i) {
    w.characters[i].step(w.view, emit, r.frames[i]);
  }
  // Dead reckoning to the next tick, so that what a client sets before a tick (a snapshot
  // or a pose stamped with that tick's time) is exactly what that tick computes with.
  for (auto& o : w.view.objects_) o.position_m += o.velocity_m_s * w.view.dt;
  for (auto& c : w.characters) c.moveBody(w.view.dt);
  w.spatial_dirty = w.spatial_dirty || w.view.max_object_speed_ > 0.0;
  ++w.next_tick;
  return r;
}

std::vector<Event> World::cancelAll(Reason reason) {
  std::vector<Event> events;
  std::vector<AwarenessChange> unused;
  const std::int64_t last = std::max<std::int64_t>(0, impl_->next_tick - 1);
  const Emitter emit{&events, &unused, last, impl_->timeOf(last)};
  for (auto& c : impl_->characters) c.cancelAll(reason, emit);
  return events;
}

}  // namespace gazecast
