// World::stateHash and the hashState of the parts it is made of (Jolt's and Box2D's
// determinism checks hash raw state, not printed output).

#include "state_hash.hpp"

#include "attention_manager.hpp"
#include "gaze_motor.hpp"
#include "rng.hpp"
#include "world_impl.hpp"

#include <algorithm>

namespace gazecast {
namespace {

void hashProfile(StateHasher& h, const Profile& p) {
  for (const auto& info : profileParameters()) h.number(p.*(info.field));
}

void hashBody(StateHasher& h, const BodyPose& b) {
  h.vec(b.position_m);
  h.number(b.heading_deg);
  h.vec(b.velocity_m_s);
  h.number(b.eye_height_m);
  h.number(b.ipd_m);
}

void hashTarget(StateHasher& h, const Target& t) {
  h.u64(static_cast<std::uint64_t>(t.kind));
  h.text(t.object_id);
  h.vec(t.point);
}

void hashRequest(StateHasher& h, const Request& r) {
  h.text(r.id);
  h.text(r.requester);
  hashTarget(h, r.target);
  h.u64(static_cast<std::uint64_t>(r.glance));
  h.number(r.interval_s);
  h.number(r.min_distance_m);
  h.optional(r.max_times, [&](int times) { h.i64(times); });
  h.flag(r.keep_head_still);
}

void hashObject(StateHasher& h, const ObjectState& o) {
  h.text(o.id);
  h.vec(o.position_m);
  h.vec(o.velocity_m_s);
  h.u64(o.shape.index());
  if (const auto* sphere = std::get_if<Sphere>(&o.shape)) {
    h.number(sphere->radius_m);
  } else {
    h.vec(std::get<Box>(o.shape).half_extents_m);
  }
  h.flag(o.occluder);
  h.number(o.interest);
  h.u64(o.tags.size());
  for (const auto& [name, value] : o.tags) {
    h.text(name);
    h.number(value);
  }
}

void hashEvent(StateHasher& h, const Event& e) {
  h.i64(e.tick);
  h.text(e.character);
  h.text(e.request);
  h.text(e.requester);
  h.u64(static_cast<std::uint64_t>(e.kind));
  h.u64(static_cast<std::uint64_t>(e.reason));
  h.text(e.holder);
}

}  // namespace

void Rng::hashState(StateHasher& h) const {
  for (std::uint64_t word : s_) h.u64(word);
  h.number(spare_);
  h.flag(has_spare_);
}

void GazeMotor::hashState(StateHasher& h) const {
  for (const SmoothAxis* axis : {&shoulder_yaw_, &neck_yaw_, &neck_pitch_}) {
    h.number(axis->angle_deg);
    h.number(axis->velocity_deg_s);
  }
  h.number(left_eye_yaw_deg_);
  h.number(right_eye_yaw_deg_);
  h.number(eye_pitch_deg_);
  h.u64(static_cast<std::uint64_t>(mode_));
  h.number(head_goal_yaw_deg_);
  h.number(head_goal_pitch_deg_);
  h.number(shoulder_goal_deg_);
  h.flag(neck_at_goal_);
  h.flag(in_saccade_);
  h.number(saccade_elapsed_s_);
  h.number(saccade_duration_s_);
  h.number(saccade_start_.left_yaw_deg);
  h.number(saccade_start_.right_yaw_deg);
  h.number(saccade_start_.pitch_deg);
  h.flag(settled_);
}

void AttentionManager::hashState(StateHasher& h) const {
  h.text(id_);
  hashProfile(h, profile_);
  hashBody(h, body_);
  rng_.hashState(h);
  motor_.hashState(h);
  h.optional(look_, [&](const Look& look) {
    h.u64(static_cast<std::uint64_t>(look.source));
    h.flag(look.from_request);
    h.text(look.request_id);
    h.text(look.requester);
    hashTarget(h, look.target);
    h.flag(look.keep_preferred_pitch);
    h.flag(look.keep_head_still);
    h.u64(static_cast<std::uint64_t>(look.look_class));
    h.number(look.length_s);
    h.flag(look.arrived);
    h.i64(look.arrived_tick);
    h.u64(look.seq);
    h.vec(look.last_point);
    h.u64(look.object_serial);
  });
  h.u64(look_seq_);
  h.optional(pending_immediate_, [&](const Request& r) { hashRequest(h, r); });
  h.u64(static_cast<std::uint64_t>(pending_source_));
  h.text(lock_holder_);
  h.text(lock_requester_);
  h.u64(monitors_.size());
  for (const Monitor& m : monitors_) {
    hashRequest(h, m.request);
    h.optional(m.last_chosen_t, [&](double t) { h.number(t); });
    h.i64(m.times_looked);
  }
  h.u64(awareness_.size());
  for (const AwareEntry& a : awareness_) {
    h.text(a.object_id);
    h.u64(a.serial);
    h.number(a.last_seen_t);
  }
  h.u64(controllers_.size());
  for (const Controller& c : controllers_) {
    h.u64(static_cast<std::uint64_t>(c.spec.kind));
    h.text(c.spec.tag_name);
    for (const auto& [name, value] : c.spec.overrides) {
      h.text(name);
      h.number(value);
    }
  }
  // An unordered set: hashed in serial order, so the hash does not depend on bucket order.
  std::vector<std::uint32_t> captured(captured_.begin(), captured_.end());
  std::sort(captured.begin(), captured.end());
  h.u64(captured.size());
  for (std::uint32_t serial : captured) h.u64(serial);
  h.u64(peripheral_requests_);
}

std::uint64_t World::stateHash() const {
  const Impl& w = *impl_;
  StateHasher h;
  h.u64(w.def.seed);
  h.number(w.def.tick_hz);
  h.i64(w.next_tick);
  h.u64(w.view.objects_.size());
  for (std::size_t i = 0; i < w.view.objects_.size(); ++i) {
    hashObject(h, w.view.objects_[i]);
    h.u64(w.view.serials_[i]);
  }
  h.u64(w.view.next_serial_);
  h.u64(w.characters.size());
  for (const AttentionManager& c : w.characters) c.hashState(h);
  h.u64(w.pending_events.size());
  for (const Event& e : w.pending_events) hashEvent(h, e);
  h.u64(w.pending_awareness.size());
  for (const AwarenessChange& a : w.pending_awareness) {
    h.i64(a.tick);
    h.text(a.character);
    h.text(a.object);
    h.flag(a.aware);
  }
  return h.value();
}

}  // namespace gazecast
