#include "convert.hpp"
#include "wire_enum.hpp"

#include "gazecast/profile.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/reflection.h>

#include <algorithm>
#include <cmath>

namespace gazecast::convert {

std::optional<Profile> namedPreset(const std::string& name,
                                   const std::map<std::string, Profile>& server_presets) {
  if (const auto it = server_presets.find(name); it != server_presets.end()) return it->second;
  return presetProfile(name.empty() ? "default" : name);
}
namespace {

using google::protobuf::FieldDescriptor;

// Profile fields and core parameters share their canonical names: reach them by name.
const FieldDescriptor* profileField(std::string_view name) {
  return pb::Profile::descriptor()->FindFieldByName(std::string(name));
}

}  // namespace

Vec3 toCore(const pb::Vec3& v) { return {v.x(), v.y(), v.z()}; }

void toProto(const Vec3& v, pb::Vec3* out) {
  out->set_x(v.x);
  out->set_y(v.y);
  out->set_z(v.z);
}

void toCore(const pb::ObjectState& in, ObjectState& out) {
  out = ObjectState{};
  out.id = in.id();
  out.position_m = toCore(in.position_m());
  out.velocity_m_s = toCore(in.velocity_m_s());
  switch (in.shape().kind_case()) {
    case pb::Shape::kSphere:
      out.shape = Sphere{in.shape().sphere().radius_m()};
      break;
    case pb::Shape::kBox:
      out.shape = Box{toCore(in.shape().box().half_extents_m())};
      break;
    case pb::Shape::KIND_NOT_SET:
      out.shape = Sphere{0.1};
      break;
  }
  out.occluder = in.occluder();
  out.interest = in.interest();
  // Tags in name order: map iteration order is unspecified, the core's must be stable.
  for (const auto& [name, value] : in.tags()) out.tags.emplace_back(name, value);
  std::sort(out.tags.begin(), out.tags.end());
}

void toProto(const ObjectState& in, pb::ObjectState* out) {
  out->set_id(in.id);
  toProto(in.position_m, out->mutable_position_m());
  toProto(in.velocity_m_s, out->mutable_velocity_m_s());
  if (const auto* sphere = std::get_if<Sphere>(&in.shape)) {
    out->mutable_shape()->mutable_sphere()->set_radius_m(sphere->radius_m);
  } else {
    toProto(std::get<Box>(in.shape).half_extents_m,
            out->mutable_shape()->mutable_box()->mutable_half_extents_m());
  }
  out->set_occluder(in.occluder);
  out->set_interest(in.interest);
  for (const auto& [name, value] : in.tags) (*out->mutable_tags())[name] = value;
}

void toProto(const BodyPose& in, pb::BodyPose* out) {
  toProto(in.position_m, out->mutable_position_m());
  out->set_heading_deg(in.heading_deg);
  toProto(in.velocity_m_s, out->mutable_velocity_m_s());
  out->set_eye_height_m(in.eye_height_m);
  out->set_ipd_m(in.ipd_m);
}

Converted<Tracking> toCore(const pb::Tracking& in) {
  Tracking t;
  t.head = in.head();
  t.eyes = in.eyes();
  if (in.eye_privacy() != pb::EYE_PRIVACY_UNSPECIFIED) {
    const auto privacy = WireEnum<pb::EyePrivacy, EyePrivacy>::get().toCore(in.eye_privacy());
    if (!privacy) {
      return Status(StatusCode::kInvalid,
                    "tracking.eye_privacy: " + std::to_string(in.eye_privacy()) +
                        " is not an EyePrivacy (EYE_PRIVACY_FILTERED, "
                        "EYE_PRIVACY_RAW)");
    }
    t.eye_privacy = *privacy;
  }
  return t;
}

void toProto(const Tracking& in, pb::Tracking* out) {
  out->set_head(in.head);
  out->set_eyes(in.eyes);
  out->set_eye_privacy(toWire<pb::EyePrivacy>(in.eye_privacy));
}

Quat toCore(const pb::Quat& q) { return {q.x(), q.y(), q.z(), q.w()}; }
void toProto(const Quat& q, pb::Quat* out) {
  out->set_x(q.x);
  out->set_y(q.y);
  out->set_z(q.z);
  out->set_w(q.w);
}

TrackedPose toCore(const pb::TrackedPose& in) {
  TrackedPose p;
  p.character = in.character_id();
  p.t_s = in.t_s();
  p.head_position_m = toCore(in.head_position_m());
  // An absent orientation is the zero quaternion, refused by the core as not unit.
  p.head_orientation = in.has_head_orientation() ? toCore(in.head_orientation()) : Quat{0, 0, 0, 0};
  if (in.has_left_eye_dir()) p.left_eye_dir = toCore(in.left_eye_dir());
  if (in.has_right_eye_dir()) p.right_eye_dir = toCore(in.right_eye_dir());
  if (in.has_left_lid()) p.left_lid = in.left_lid();
  if (in.has_right_lid()) p.right_lid = in.right_lid();
  return p;
}

void toProto(const TrackedPose& in, pb::TrackedPose* out) {
  out->set_character_id(in.character);
  out->set_t_s(in.t_s);
  toProto(in.head_position_m, out->mutable_head_position_m());
  toProto(in.head_orientation, out->mutable_head_orientation());
  if (in.left_eye_dir) toProto(*in.left_eye_dir, out->mutable_left_eye_dir());
  if (in.right_eye_dir) toProto(*in.right_eye_dir, out->mutable_right_eye_dir());
  if (in.left_lid) out->set_left_lid(*in.left_lid);
  if (in.right_lid) out->set_right_lid(*in.right_lid);
}

Status toCore(const pb::Target& in, Target& out, const std::string& where) {
  switch (in.kind_case()) {
    case pb::Target::kObjectId:
      out = Target::object(in.object_id());
      return {};
    case pb::Target::kLocationM:
      out = Target::location(toCore(in.location_m()));
      return {};
    case pb::Target::kLocalDirection:
      out = Target::local(toCore(in.local_direction()));
      return {};
    case pb::Target::kCharacter: {  // R26
      const auto part =
          fromWire<pb::CharacterPart, CharacterPart>(in.character().part(), CharacterPart::kEyes);
      if (!part) {
        return Status::invalid(where + ".character.part: " + std::to_string(in.character().part()) +
                               " is not a CharacterPart (EYES, HEAD, BODY)");
      }
      out = Target::character(in.character().character_id(), *part);
      return {};
    }
    case pb::Target::KIND_NOT_SET:
      break;
  }
  return Status::invalid(where +
                         ": target must set one of object_id, location_m, local_direction, "
                         "character");
}

Status toCore(int glance, Glance& out, const std::string& where) {
  const auto value = fromWire<pb::Glance, Glance>(glance, Glance::kDontCare);
  if (!value) {
    return Status::invalid(where + ": " + std::to_string(glance) +
                           " is not a Glance (GLANCE_GLANCE, GLANCE_GAZE, GLANCE_DONT_CARE)");
  }
  out = *value;
  return {};
}

void toProto(const Target& in, pb::Target* out) {
  switch (in.kind) {
    case TargetKind::kObject:
      out->set_object_id(in.object_id);
      break;
    case TargetKind::kLocation:
      toProto(in.point, out->mutable_location_m());
      break;
    case TargetKind::kLocal:
      toProto(in.point, out->mutable_local_direction());
      break;
    case TargetKind::kCharacter:
      out->mutable_character()->set_character_id(in.character_id);
      out->mutable_character()->set_part(toProto(in.part));
      break;
  }
}

pb::CharacterPart toProto(CharacterPart part) { return toWire<pb::CharacterPart>(part); }

pb::Glance toProto(Glance glance) { return toWire<pb::Glance>(glance); }

Status toCore(const pb::ControllerSpec& in, ControllerSpec& out, const std::string& where) {
  const auto kind = fromWire<pb::ControllerKind, ControllerKind>(in.kind());
  if (!kind) return Status::invalid(where + ": kind must be INTEREST, MOVING, PATH, TAG or REACT");
  out.kind = *kind;
  out.tag_name = in.tag_name();
  out.action = in.action_id();
  if (in.has_within_m()) out.within_m = in.within_m();
  if (in.overrides().has_traits() || in.overrides().has_look_rules()) {
    return Status::invalid(where +
                           ": overrides: traits and look_rules belong to a character's profile");
  }
  out.overrides = setParameters(in.overrides());
  return {};
}

void toProto(const cmd::ProfileExtras& extras, pb::Profile* out) {
  if (extras.traits) {
    const Traits& t = *extras.traits;
    pb::Traits* traits = out->mutable_traits();
    if (t.curiosity) traits->set_curiosity(*t.curiosity);
    if (t.shyness) traits->set_shyness(*t.shyness);
    if (t.alertness) traits->set_alertness(*t.alertness);
    if (t.sociability) traits->set_sociability(*t.sociability);
  }
  if (extras.look_rules) {
    pb::LookRules* rules = out->mutable_look_rules();
    for (const LookRule& r : *extras.look_rules) {
      pb::LookRule* rule = rules->add_rules();
      switch (r.match) {
        case LookRule::Match::kTag:
          rule->set_tag(r.name);
          break;
        case LookRule::Match::kCharacter:
          rule->set_character(true);
          break;
        case LookRule::Match::kId:
          rule->set_id(r.name);
          break;
      }
      if (r.p_glance) rule->set_p_glance(*r.p_glance);
      rule->set_length_scale(r.length_scale);
    }
  }
}

void toProto(const Profile& profile, pb::Profile* out) {
  const auto* reflection = pb::Profile::GetReflection();
  for (const auto& info : profileParameters()) {
    if (const FieldDescriptor* field = profileField(info.name)) {
      reflection->SetDouble(out, field, profile.*(info.field));
    }
  }
  cmd::ProfileExtras extras;
  if (profile.traits.any()) extras.traits = profile.traits;
  if (!profile.look_rules.empty()) extras.look_rules = profile.look_rules;
  toProto(extras, out);
}

Converted<cmd::ProfileExtras> extrasOf(const pb::Profile& in) {
  cmd::ProfileExtras extras;
  if (in.has_traits()) {
    const pb::Traits& t = in.traits();
    Traits traits;
    if (t.has_curiosity()) traits.curiosity = t.curiosity();
    if (t.has_shyness()) traits.shyness = t.shyness();
    if (t.has_alertness()) traits.alertness = t.alertness();
    if (t.has_sociability()) traits.sociability = t.sociability();
    extras.traits = traits;  // ranges: the core checks them
  }
  if (in.has_look_rules()) {
    std::vector<LookRule> rules;
    for (int i = 0; i < in.look_rules().rules_size(); ++i) {
      const pb::LookRule& r = in.look_rules().rules(i);
      const std::string where = "profile.look_rules[" + std::to_string(i) + "]: ";
      LookRule rule;
      switch (r.match_case()) {
        case pb::LookRule::kTag:
          rule.match = LookRule::Match::kTag;
          rule.name = r.tag();
          break;
        case pb::LookRule::kCharacter:
          if (!r.character()) return Status::invalid(where + "character must be true");
          rule.match = LookRule::Match::kCharacter;
          break;
        case pb::LookRule::kId:
          rule.match = LookRule::Match::kId;
          rule.name = r.id();
          break;
        case pb::LookRule::MATCH_NOT_SET:
          return Status::invalid(where + "match: one of tag, character, id is required");
      }
      if (r.has_p_glance()) rule.p_glance = r.p_glance();
      if (r.has_length_scale()) rule.length_scale = r.length_scale();
      rules.push_back(std::move(rule));
    }
    extras.look_rules = std::move(rules);
  }
  return extras;
}

// Parameters by canonical name into the Profile fields of the same names.
void toProto(const ParameterList& parameters, pb::Profile* out) {
  for (const auto& [name, value] : parameters) {
    if (const FieldDescriptor* field = profileField(name)) {
      pb::Profile::GetReflection()->SetDouble(out, field, value);
    }
  }
}

ParameterList setParameters(const pb::Profile& in) {
  ParameterList out;
  const auto* reflection = pb::Profile::GetReflection();
  for (const auto& info : profileParameters()) {
    const FieldDescriptor* field = profileField(info.name);
    if (field != nullptr && reflection->HasField(in, field)) {
      out.emplace_back(std::string(info.name), reflection->GetDouble(in, field));
    }
  }
  return out;
}

pb::Reason toProto(Reason reason) { return toWire<pb::Reason>(reason); }

pb::EventKind toProto(EventKind kind) { return toWire<pb::EventKind>(kind); }

void toProto(const ContactChange& in, pb::ContactChange* out) {
  out->set_tick(in.tick);
  out->set_a(in.a);
  out->set_b(in.b);
  out->set_started(in.started);
}

void toProto(const Frame& f, pb::CharacterFrame* out) {
  out->set_character_id(f.character);
  out->set_looking_at(f.looking_at);  // R28
  out->set_eye_contact(f.eye_contact);
  for (const auto& id : f.looked_at_by) out->add_looked_at_by(id);
  out->set_look_seq(f.look_seq);
  auto* focus = out->mutable_focus();
  if (!f.has_focus) {
    focus->set_kind(pb::FOCUS_KIND_NONE);
  } else {
    focus->set_kind(toWire<pb::FocusKind>(f.focus_kind));
    if (f.focus_kind == TargetKind::kObject) focus->set_object_id(f.focus_object);
    if (f.focus_kind == TargetKind::kCharacter) {  // R26 Characters as targets
      focus->set_character_id(f.focus_character);
      focus->set_part(toProto(f.focus_part));
    }
    toProto(f.focus_point, focus->mutable_point_m());
  }
  out->set_source(toWire<pb::Source>(f.source));
  out->set_look(toWire<pb::LookClass>(f.look));
  out->set_phase(toWire<pb::Phase>(f.phase));
  out->mutable_left_eye()->set_yaw_deg(f.left_eye.yaw_deg);
  out->mutable_left_eye()->set_pitch_deg(f.left_eye.pitch_deg);
  out->mutable_right_eye()->set_yaw_deg(f.right_eye.yaw_deg);
  out->mutable_right_eye()->set_pitch_deg(f.right_eye.pitch_deg);
  out->mutable_head()->set_yaw_deg(f.head_yaw_deg);
  out->mutable_head()->set_pitch_deg(f.head_pitch_deg);
  if (f.has_head_roll) out->mutable_head()->set_roll_deg(f.head_roll_deg);  // R36
  if (f.has_eye_source) out->set_eyes_tracked(f.eyes_tracked);              // R38
  out->set_shoulder_yaw_deg(f.shoulder_yaw_deg);
  toProto(f.gaze_dir, out->mutable_gaze_dir());
  toProto(f.fixation, out->mutable_fixation_m());
  out->set_has_lids(f.has_lids);
  out->set_left_lid_closure(f.left_lid_closure);
  out->set_right_lid_closure(f.right_lid_closure);
  for (const auto& c : f.collisions) {
    auto* entry = out->add_collisions();
    entry->set_object_id(c.object);
    entry->set_ttc_s(c.ttc_s);
  }
}

void toProto(const Event& e, pb::RequestEvent* out) {
  out->set_tick(e.tick);
  out->set_character_id(e.character);
  out->set_request_id(e.request);
  out->set_requester(e.requester);
  out->set_event(toProto(e.kind));
  out->set_reason(toProto(e.reason));
  if (e.kind == EventKind::kLockBusy) out->set_holder_request_id(e.holder);
  out->set_duplicate_submission(e.duplicate);
  out->set_action_id(e.action);
  out->set_period(e.period);
}

// R33: the template as sent; checkActionTemplate (in the core) judges it.
Status toCore(const pb::ActionTemplate& in, ActionTemplate& out) {
  out.name = in.name();
  out.targets.assign(in.targets().begin(), in.targets().end());
  if (in.has_duration_s()) out.duration_s = in.duration_s();
  for (int i = 0; i < in.periods_size(); ++i) {
    const pb::ActionPeriod& p = in.periods(i);
    ActionPeriod period;
    period.name = p.name();
    if (p.has_at_s()) period.at_s = p.at_s();
    period.keep_head_still = p.keep_head_still();
    for (int j = 0; j < p.requests_size(); ++j) {
      const pb::ActionRequest& r = p.requests(j);
      const std::string where =
          "action.periods[" + std::to_string(i) + "].requests[" + std::to_string(j) + "]";
      ActionRequest request;
      const auto kind = fromWire<pb::ActionRequestKind, ActionRequest::Kind>(
          r.kind(), ActionRequest::Kind::kImmediate);
      if (!kind) {
        return Status::invalid(where + ".kind: " + std::to_string(r.kind()) +
                               " is not an ActionRequestKind");
      }
      request.kind = *kind;
      request.target = r.target();
      if (Status s = toCore(r.glance(), request.glance, where + ".glance"); !s.ok()) return s;
      request.keep_head_still = r.keep_head_still();
      if (r.has_interval_s()) request.interval_s = r.interval_s();
      if (r.has_max_times()) request.max_times = r.max_times();
      if (r.has_min_distance_m()) request.min_distance_m = r.min_distance_m();
      request.priority = r.priority();
      if (r.has_length_s()) request.length_s = r.length_s();
      period.requests.push_back(std::move(request));
    }
    out.periods.push_back(std::move(period));
  }
  return {};
}

void toProto(const ActionTemplate& in, pb::ActionTemplate* out) {
  out->set_name(in.name);
  for (const auto& t : in.targets) out->add_targets(t);
  if (in.duration_s) out->set_duration_s(*in.duration_s);
  for (const ActionPeriod& p : in.periods) {
    pb::ActionPeriod* period = out->add_periods();
    period->set_name(p.name);
    if (p.at_s) period->set_at_s(*p.at_s);
    period->set_keep_head_still(p.keep_head_still);
    for (const ActionRequest& r : p.requests) {
      pb::ActionRequest* request = period->add_requests();
      request->set_kind(toWire<pb::ActionRequestKind>(r.kind));
      request->set_target(r.target);
      request->set_glance(toProto(r.glance));
      request->set_keep_head_still(r.keep_head_still);
      request->set_interval_s(r.interval_s);
      if (r.max_times) request->set_max_times(*r.max_times);
      if (std::isfinite(r.min_distance_m)) request->set_min_distance_m(r.min_distance_m);
      request->set_priority(r.priority);
      if (r.length_s) request->set_length_s(*r.length_s);
    }
  }
}

void toProto(const AwarenessChange& a, pb::AwarenessChange* out) {
  out->set_tick(a.tick);
  out->set_character_id(a.character);
  out->set_object_id(a.object);
  out->set_aware(a.aware);
}

}  // namespace gazecast::convert
