// World::save, World::restore and World::stateHash, and the transfer of each part's state:
// one description of the state serves all three, so what is hashed is what is saved.

#include "state/state_io.hpp"

#include "attention/attention_manager.hpp"
#include "common/rng.hpp"
#include "motor/gaze_motor.hpp"
#include "world/world_impl.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace gazecast {
namespace {

constexpr char kMagic[4] = {'G', 'Z', 'C', 'W'};
// 2: the lifelike parameters (R20-R25); 3: R21-R25 state; 4: R27 presence, R29-R30;
// 5: R33-R34 actions; 6: R36-R39 tracked characters
constexpr std::uint32_t kFormatVersion = 6;
// A clock no world reaches (2^40 ticks: 35 years at 1000 Hz), so tick arithmetic never
// overflows.
constexpr std::int64_t kMaxRestoredTick = std::int64_t{1} << 40;

// The spatial index is how queries run, not state: a world restores with the default one.
template <typename A>
void transferDef(A& a, WorldDef& def) {
  transfer(a, def.seed);
  transfer(a, def.tick_hz);
  transfer(a, def.limits.max_characters);
  transfer(a, def.limits.max_objects);
}

}  // namespace

void Rng::save(StateWriter& out) const {
  out.raw(s_, sizeof s_);
  out.raw(&spare_, sizeof spare_);
  out.raw(&has_spare_, sizeof has_spare_);
}
void Rng::load(StateReader& in) {
  in.raw(s_, sizeof s_);
  transfer(in, spare_);
  transfer(in, has_spare_);  // checked: a bool is 0 or 1
  // xoshiro256's one state it never leaves (all zero: normal() would loop for ever), and
  // a spare no normal() makes.
  if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0 || !std::isfinite(spare_)) in.fail();
}

// Every number the motor keeps, visited in one order by saving, loading and checking.
template <typename Self, typename Visit>
void GazeMotor::visitNumbers(Self& m, Visit visit) {
  for (auto* axis : {&m.shoulder_yaw_, &m.neck_yaw_, &m.neck_pitch_}) {
    visit(axis->angle_deg);
    visit(axis->velocity_deg_s);
  }
  for (auto* v : {&m.left_eye_yaw_deg_,
                  &m.right_eye_yaw_deg_,
                  &m.eye_pitch_deg_,
                  &m.head_goal_yaw_deg_,
                  &m.head_goal_pitch_deg_,
                  &m.shoulder_goal_deg_,
                  &m.saccade_elapsed_s_,
                  &m.saccade_duration_s_,
                  &m.saccade_start_.left_yaw_deg,
                  &m.saccade_start_.right_yaw_deg,
                  &m.saccade_start_.pitch_deg,
                  &m.eye_share_yaw_deg_,
                  &m.eye_share_pitch_deg_,
                  &m.shift_head_speed_deg_s_,
                  &m.shift_shoulder_speed_deg_s_,
                  &m.last_target_yaw_deg_,
                  &m.last_target_pitch_deg_,
                  &m.lag_yaw_deg_,
                  &m.lag_pitch_deg_,
                  &m.head_roll_deg_}) {
    visit(*v);
  }
}
template <typename A>
void GazeMotor::transfer(A& a) {
  visitNumbers(*this, [&a](double& v) { gazecast::transfer(a, v); });
  fields(a, mode_, neck_at_goal_, in_saccade_, settled_, head_tracked_);
}

template <typename A>
void FixationFilter::transfer(A& a) {
  for (Vec3& v : window_) gazecast::transfer(a, v);
  fields(a, count_, smoothed_, last_t_s_, fixating_, sum_, sum_left_, sum_right_, samples_,
         both_eyes_);
}
bool GazeMotor::restoredWellFormed() const {
  bool finite = true;
  visitNumbers(*this, [&finite](const double& v) { finite = finite && std::isfinite(v); });
  return finite && saccade_elapsed_s_ >= 0.0 && saccade_duration_s_ >= 0.0 &&
         shift_head_speed_deg_s_ >= 0.0 && shift_shoulder_speed_deg_s_ >= 0.0;
}

template <typename A>
void MonitorTable::transfer(A& a) {
  std::size_t n = size();
  a.count(n);
  if constexpr (A::kReads) {
    requests_.resize(n);
    schedules_.resize(n);
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::optional<double> last_chosen_t = schedules_[i].lastChosen();
    int times_looked = schedules_[i].times_looked;
    fields(a, requests_[i], last_chosen_t, times_looked);
    if constexpr (A::kReads) {  // the schedule from the request, its hint found next tick
      Schedule& s = schedules_[i] = scheduleOf(requests_[i], {});
      s.chosen = last_chosen_t.has_value();
      s.last_chosen_t = last_chosen_t.value_or(0.0);
      s.times_looked = times_looked;
    }
  }
}

void MonitorTable::save(StateWriter& out) const { const_cast<MonitorTable*>(this)->transfer(out); }
void MonitorTable::load(StateReader& in) { transfer(in); }

void GazeMotor::save(StateWriter& out) const { const_cast<GazeMotor*>(this)->transfer(out); }
void GazeMotor::load(StateReader& in) { transfer(in); }

template <typename A>
void AttentionManager::transfer(A& a, const WorldView* view) {
  using gazecast::transfer;
  fields(a, id_, profile_, body_, interest_, tags_, person_serial_);
  saveOrLoad(a, rng_, motor_);
  if (transferPresence(a, look_)) {
    Look& l = *look_;
    fields(a, l.source, l.from_request, l.request_id, l.requester, l.target, l.keep_preferred_pitch,
           l.keep_head_still, l.look_class, l.length_s, l.arrived, l.arrived_tick, l.seq,
           l.last_point, l.object_serial);
  }
  saveOrLoad(a, lids_, fixation_);
  fields(a, look_seq_, pending_immediate_, pending_source_, lock_holder_, lock_requester_,
         lock_priority_);
  saveOrLoad(a, monitors_);
  // The ids too, as before the list kept serials alone: restoring checks they agree.
  if constexpr (A::kReads) restored_aware_ids_.clear();
  sequence(a, awareness_, [&](AwareEntry& e) {
    std::string id;
    if constexpr (!A::kReads) id = *view->idOf(e.serial);  // the list names only what is here
    fields(a, id, e.serial, e.last_seen_t);
    if constexpr (A::kReads) restored_aware_ids_.push_back(std::move(id));
  });
  std::vector<ControllerSpec> specs = controllers();
  transfer(a, specs);
  // An unordered set: saved in serial order, so equal states give equal bytes.
  std::vector<std::uint32_t> captured =
      aware_index_.sortedSerials([](std::uint32_t entry) { return (entry & kCaptured) != 0; });
  transfer(a, captured);
  transfer(a, peripheral_requests_);
  std::vector<std::uint32_t> reacted = reacted_.sortedSerials();
  fields(a, head_holds_, reacted);
  // R36-R39: what a client tracks, its last pose and the eyes' hand-over and fixations.
  bool tracked = tracked_ != nullptr;
  transfer(a, tracked);
  if constexpr (A::kReads) tracked_ = tracked ? std::make_unique<TrackedState>() : nullptr;
  if (tracked) {
    TrackedState& t = *tracked_;
    fields(a, t.tracking, t.has_pose, t.pose, t.fresh, t.eyes_live, t.last_sample_t, t.returned_t,
           t.handing_back, t.shown_left, t.shown_right);
    t.filter.transfer(a);
  }
  if constexpr (A::kReads) {
    reacted_.clear();
    for (const std::uint32_t serial : reacted) reacted_.insert(serial);
    // What derives from the rest: controllers' parameters, the awareness index.
    setControllers(specs);
    restored_awareness_malformed_ = false;
    indexAwareness();
    for (const std::uint32_t serial : captured) {
      std::uint32_t* entry = aware_index_.find(serial);
      if (entry == nullptr) {
        restored_awareness_malformed_ = true;
      } else {
        *entry |= kCaptured;
      }
    }
  }
}
std::optional<std::string> AttentionManager::restoredError(std::int64_t next_tick,
                                                           const WorldView& view) const {
  const auto failed = [this](const Status& s) -> std::optional<std::string> {
    if (s.ok()) return std::nullopt;
    return "character '" + id_ + "': " + s.message();
  };
  if (auto e = failed(checkId("character id", id_))) return e;
  if (auto e = failed(checkInterestAndTags(interest_, tags_, ""))) return e;
  if ((person_serial_ & WorldView::kPersonBit) == 0)
    return failed(Status::invalid("perception serial out of range"));
  if (!motor_.restoredWellFormed()) return failed(Status::invalid("gaze motor out of range"));
  if (!lids_.restoredWellFormed()) return failed(Status::invalid("lids out of range"));
  if (!fixation_.restoredWellFormed()) {
    return failed(Status::invalid("fixational movements out of range"));
  }
  if (tracked_) {  // R36-R39
    const TrackedState& t = *tracked_;
    if (auto e = failed(checkTracking(t.tracking, id_))) return e;
    if (!t.tracking.tracked() || !motor_.headTracked())
      return failed(Status::invalid("a tracked character without a tracked head"));
    if (t.has_pose) {
      TrackedPose pose = t.pose;
      pose.character = id_;
      if (auto e = failed(checkTrackedPose(pose))) return e;
    }
    if (!t.filter.restoredWellFormed() || !std::isfinite(t.last_sample_t) ||
        !std::isfinite(t.returned_t))
      return failed(Status::invalid("eye tracking out of range"));
  } else if (motor_.headTracked()) {
    return failed(Status::invalid("a tracked head on an untracked character"));
  }
  if (pending_immediate_) {
    if (auto e = failed(gazecast::checkRequest(*pending_immediate_))) return e;
  }
  for (std::size_t i = 0; i < monitors_.size(); ++i) {
    const Request& request = monitors_.request(i);
    const MonitorTable::Schedule& s = monitors_.schedule(i);
    if (auto e = failed(gazecast::checkRequest(request))) return e;
    if (!std::isfinite(s.last_chosen_t) || s.times_looked < 0 ||
        s.times_looked > kMaxMonitorTimes) {
      return failed(Status::invalid("monitor '" + request.id + "' out of range"));
    }
  }
  if (look_) {
    if (auto e = failed(checkTarget(look_->target, "look: "))) return e;
    if (auto e = failed(checkId("look request id", look_->request_id, true))) return e;
    if (auto e = failed(checkId("look requester", look_->requester, true))) return e;
    const bool point_ok = std::abs(look_->last_point.x) <= kMaxCoordinateM &&
                          std::abs(look_->last_point.y) <= kMaxCoordinateM &&
                          std::abs(look_->last_point.z) <= kMaxCoordinateM;
    if (!(look_->length_s >= 0.0 && std::isfinite(look_->length_s)) || !point_ok ||
        look_->arrived_tick < 0 || look_->arrived_tick > next_tick) {
      return failed(Status::invalid("look out of range"));
    }
  }
  if (auto e = failed(checkId("lock holder", lock_holder_, true))) return e;
  if (auto e = failed(checkId("lock requester", lock_requester_, true))) return e;
  if (std::abs(lock_priority_) > kMaxPriority) return failed(Status::invalid("lock priority"));
  if (head_holds_ < 0) return failed(Status::invalid("head holds out of range"));
  if (restored_awareness_malformed_) {
    return failed(Status::invalid(
        "awareness lists an object twice, or a captured object (R18) is not on it"));
  }
  for (std::size_t i = 0; i < awareness_.size(); ++i) {
    const AwareEntry& a = awareness_[i];
    if (!std::isfinite(a.last_seen_t) || a.serial == SerialMap::kEmpty)
      return failed(Status::invalid("awareness out of range"));
    const std::string* id = view.idOf(a.serial);
    if (i >= restored_aware_ids_.size() || id == nullptr || *id != restored_aware_ids_[i])
      return failed(Status::invalid("awareness names what is not in the world"));
  }
  return failed(checkControllers(controllers(), id_));
}

// A part with a random stream of its own (R20's lids, R21's movements): the stream, then
// the part's fields.
struct StreamedState {
  template <typename Part>
  static void save(const Part& part, StateWriter& out) {
    part.rng_.save(out);
    const_cast<Part&>(part).transfer(out);
  }
  template <typename Part>
  static void load(Part& part, StateReader& in) {
    part.rng_.load(in);
    part.transfer(in);
  }
};

template <typename A>
void EyeLids::transfer(A& a) {
  fields(a, blinking_, blink_start_t_, scheduled_, next_blink_t_);
}
void EyeLids::save(StateWriter& out) const { StreamedState::save(*this, out); }
void EyeLids::load(StateReader& in) { StreamedState::load(*this, in); }
bool EyeLids::restoredWellFormed() const {
  return std::isfinite(blink_start_t_) && std::isfinite(next_blink_t_);
}

template <typename A>
void FixationalMovements::transfer(A& a) {
  fields(a, yaw_deg_, pitch_deg_, moving_, from_yaw_deg_, from_pitch_deg_, to_yaw_deg_,
         to_pitch_deg_, elapsed_s_, duration_s_, scheduled_, next_t_);
}
void FixationalMovements::save(StateWriter& out) const { StreamedState::save(*this, out); }
void FixationalMovements::load(StateReader& in) { StreamedState::load(*this, in); }
bool FixationalMovements::restoredWellFormed() const {
  // Offsets of fixational size only: R21 keeps them within refixation_range_deg's bound.
  for (double v :
       {yaw_deg_, pitch_deg_, from_yaw_deg_, from_pitch_deg_, to_yaw_deg_, to_pitch_deg_}) {
    if (!(std::abs(v) <= 45.0)) return false;
  }
  return std::isfinite(next_t_) && elapsed_s_ >= 0.0 && std::isfinite(elapsed_s_) &&
         duration_s_ >= 0.0 && std::isfinite(duration_s_);
}

void AttentionManager::save(StateWriter& out, const WorldView& view) const {
  const_cast<AttentionManager*>(this)->transfer(out, &view);
}
void AttentionManager::load(StateReader& in) {
  transfer(in, nullptr);
  look_rules_ = effectiveLookRules(*profile_);  // derived, not saved
}

template <typename A>
void Conversation::transfer(A& a) {
  using gazecast::transfer;
  fields(a, id_, requester_, speaker_);
  sequence(a, members_, [&](Member& m) {
    fields(a, m.id, m.at_partner, m.phase_end_t, m.due, m.partner, m.looks);
  });
  if constexpr (A::kReads) {
    rng_.load(a);
  } else {
    rng_.save(a);
  }
}

template <typename A>
void ActionRun::transfer(A& a) {
  fields(a, character_, requester_, request_requester_, action_, bound_, start_tick_,
         periods_started_, advances_, holding_head_, requests_, last_period_looks_);
}

// The payload: the definition, the clock, the objects, the characters, pending output.
template <typename A>
void transferWorld(A& a, WorldImpl& w) {
  transferDef(a, w.def);
  fields(a, w.next_tick, w.view.objects_, w.view.serials_, w.view.next_serial_,
         w.next_person_serial);
  std::size_t characters = w.characters.size();
  a.count(characters);
  if constexpr (A::kReads) {
    w.characters.clear();
    for (std::size_t i = 0; i < characters && a.ok(); ++i) {
      w.characters.emplace_back("", std::make_shared<const Profile>(), BodyPose{}, 0);
      w.characters.back().load(a);
      w.characters.back().shareProfile(w.shareProfile(w.characters.back().profile()));
    }
  } else {
    for (const AttentionManager& c : w.characters) c.save(a, w.view);
  }
  fields(a, w.pending_events, w.pending_awareness);
  sequence(a, w.contacts,
           [&](std::pair<std::string, std::string>& p) { fields(a, p.first, p.second); });
  std::size_t conversations = w.conversations.size();
  a.count(conversations);
  if constexpr (A::kReads) {
    w.conversations.clear();
    for (std::size_t i = 0; i < conversations && a.ok(); ++i) {
      w.conversations.emplace_back("", std::vector<std::string>{}, "", 0);
      w.conversations.back().transfer(a);
    }
  } else {
    for (Conversation& c : w.conversations) c.transfer(a);
  }
  // R33 Action templates: templates in name order, then the actions under way.
  std::vector<ActionTemplate> templates;
  for (const auto& [name, action] : w.action_templates) templates.push_back(action);
  transfer(a, templates);
  if constexpr (A::kReads) {
    w.action_templates.clear();
    for (ActionTemplate& t : templates) w.action_templates.emplace(t.name, std::move(t));
  }
  sequence(a, w.actions, [&](ActionRun& run) { run.transfer(a); });
}

std::uint64_t checksum64(std::string_view bytes) { return fnv1a64(bytes); }

std::string World::save() const {
  StateWriter payload;
  transferWorld(payload, *impl_);
  std::string out(kMagic, sizeof kMagic);
  out.append(reinterpret_cast<const char*>(&kFormatVersion), sizeof kFormatVersion);
  const auto size = static_cast<std::uint64_t>(payload.bytes().size());
  out.append(reinterpret_cast<const char*>(&size), sizeof size);
  out += payload.bytes();
  const std::uint64_t checksum = checksum64(payload.bytes());
  out.append(reinterpret_cast<const char*>(&checksum), sizeof checksum);
  return out;
}

std::uint64_t World::stateHash() const {
  StateWriter payload;
  transferWorld(payload, *impl_);
  return checksum64(payload.bytes());
}

std::variant<World, Status> World::restore(std::string_view bytes) {
  constexpr std::size_t kHeader = sizeof kMagic + sizeof(std::uint32_t) + sizeof(std::uint64_t);
  if (bytes.size() < kHeader + sizeof(std::uint64_t) ||
      std::string_view(bytes.data(), sizeof kMagic) != std::string_view(kMagic, sizeof kMagic)) {
    return Status::invalid("not a saved gazecast world");
  }
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + sizeof kMagic, sizeof version);
  if (version != kFormatVersion) {
    return Status::invalid("saved world format " + std::to_string(version) + ", this build reads " +
                           std::to_string(kFormatVersion));
  }
  std::uint64_t size = 0;
  std::memcpy(&size, bytes.data() + sizeof kMagic + sizeof version, sizeof size);
  if (size != bytes.size() - kHeader - sizeof(std::uint64_t)) {
    return Status::invalid("saved world is truncated or has trailing bytes");
  }
  const std::string_view payload = bytes.substr(kHeader, size);
  std::uint64_t checksum = 0;
  std::memcpy(&checksum, bytes.data() + kHeader + size, sizeof checksum);
  if (checksum != checksum64(payload)) return Status::invalid("saved world fails its checksum");

  StateReader in(payload);
  WorldDef def;
  transferDef(in, def);
  if (!in.ok()) return Status::invalid("saved world is corrupt");
  if (Status s = checkWorldDef(def); !s.ok()) return s.prefixed("saved world: ");
  World world(def);
  StateReader all(payload);
  transferWorld(all, *world.impl_);
  if (!all.ok() || !all.atEnd()) return Status::invalid("saved world is corrupt");
  WorldImpl& w = *world.impl_;
  // What a well-formed world cannot hold is refused, however it got into the bytes.
  if (w.next_tick < 0 || w.next_tick > kMaxRestoredTick)
    return Status::invalid("saved world is corrupt: its clock is out of range");
  if (w.view.serials_.size() != w.view.objects_.size())
    return Status::invalid("saved world is corrupt: objects and serials differ");
  // Serials name one object (or character) each for its life, and grow in the order of the
  // objects (and of the characters): lookups trust them and search them.
  for (std::size_t i = 0; i < w.view.serials_.size(); ++i) {
    const std::uint32_t serial = w.view.serials_[i];
    if (serial >= w.view.next_serial_ || (serial & WorldView::kPersonBit) != 0 ||
        (i > 0 && serial <= w.view.serials_[i - 1]))
      return Status::invalid("saved world is corrupt: object serials out of range or order");
  }
  for (std::size_t i = 0; i < w.characters.size(); ++i) {
    const std::uint32_t serial = w.characters[i].personSerial();
    if ((serial & WorldView::kPersonBit) == 0 ||
        (serial & ~WorldView::kPersonBit) >= w.next_person_serial ||
        (i > 0 && serial <= w.characters[i - 1].personSerial()))
      return Status::invalid("saved world is corrupt: character serials out of range or order");
  }
  for (const ObjectState& o : w.view.objects_) {
    if (Status s = checkObjectState(o); !s.ok()) return s.prefixed("saved world: ");
  }
  w.rebuildIdIndex();
  if (w.view.index_.size() != w.view.objects_.size())
    return Status::invalid("saved world: two objects of one id");
  for (const AttentionManager& c : w.characters) {
    if (Status s = checkBodyPose(c.body(), c.id()); !s.ok()) return s.prefixed("saved world: ");
    if (auto e = validateProfile(c.profile())) return Status::invalid("saved world: " + *e);
    if (auto e = c.restoredError(w.next_tick, w.view)) return Status::invalid("saved world: " + *e);
    const auto index = static_cast<std::size_t>(&c - w.characters.data());
    if (!w.character_index.emplace(c.id(), index).second)
      return Status::invalid("saved world: character '" + c.id() + "' twice");
  }
  // R28 Mutual gaze: contact only between characters of the world, each pair once, in order.
  for (std::size_t i = 0; i < w.contacts.size(); ++i) {
    const auto& [a, b] = w.contacts[i];
    if (!(a < b) || !w.character_index.contains(a) || !w.character_index.contains(b) ||
        (i > 0 && !(w.contacts[i - 1] < w.contacts[i]))) {
      return Status::invalid("saved world: eye contact between unknown characters");
    }
  }
  // R29 Conversation gaze: members are characters of the world, each in one conversation; speakers
  // members.
  std::set<std::string> in_conversation;
  for (const Conversation& c : w.conversations) {
    const auto members = c.members();
    const bool well_formed =
        checkId("conversation id", c.id()).ok() && c.requester() == "conversation:" + c.id() &&
        members.size() >= 2 && (c.speaker().empty() || c.hasMember(c.speaker())) &&
        std::all_of(members.begin(), members.end(), [&](const std::string& m) {
          return w.character_index.contains(m) && in_conversation.insert(m).second;
        });
    if (!well_formed) return Status::invalid("saved world: a conversation is malformed");
  }
  // R33 Action templates: well-formed templates and runs, one run of a name per character, head
  // holds that match the runs holding them.
  for (const auto& [name, action] : w.action_templates) {
    if (Status s = checkActionTemplate(action); !s.ok() || name != action.name)
      return Status::invalid("saved world: a malformed action template");
  }
  std::map<std::string, int> holds;
  std::set<std::pair<std::string, std::string>> runs;
  for (const ActionRun& run : w.actions) {
    if (auto e = run.restoredError(w.next_tick)) return Status::invalid("saved world: " + *e);
    if (!w.character_index.contains(run.character()) ||
        !runs.emplace(run.character(), run.name()).second) {
      return Status::invalid("saved world: an action of an unknown character, or twice");
    }
    const std::string period = run.currentPeriod();
    if (!period.empty()) {
      for (const ActionPeriod& p : run.definition().periods)
        holds[run.character()] += p.name == period && p.keep_head_still;
    }
  }
  for (const AttentionManager& c : w.characters) {
    const auto it = holds.find(c.id());
    if (c.headHolds() != (it == holds.end() ? 0 : it->second))
      return Status::invalid("saved world: character '" + c.id() + "': head holds out of step");
  }
  for (AttentionManager& c : w.characters) c.dropRestoredIds();
  w.spatial_dirty = true;
  return world;
}

}  // namespace gazecast
