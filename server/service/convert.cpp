#include "convert.hpp"

#include "gazecast/profile.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/reflection.h>

#include <algorithm>

namespace gazecast::convert {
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

void toCore(const pb::BodyPose& in, BodyPose& out) {
  out.position_m = toCore(in.position_m());
  out.heading_deg = in.heading_deg();
  out.velocity_m_s = toCore(in.velocity_m_s());
  if (in.has_eye_height_m()) out.eye_height_m = in.eye_height_m();
  if (in.has_ipd_m()) out.ipd_m = in.ipd_m();
}

Problem toCore(const pb::Target& in, Target& out, const std::string& where) {
  switch (in.kind_case()) {
    case pb::Target::kObjectId:
      out = Target::object(in.object_id());
      return std::nullopt;
    case pb::Target::kLocationM:
      out = Target::location(toCore(in.location_m()));
      return std::nullopt;
    case pb::Target::kLocalDirection:
      out = Target::local(toCore(in.local_direction()));
      return std::nullopt;
    case pb::Target::KIND_NOT_SET:
      break;
  }
  return where + ": target must set one of object_id, location_m, local_direction";
}

Glance toCore(pb::Glance glance) {
  switch (glance) {
    case pb::GLANCE_GLANCE:
      return Glance::kGlance;
    case pb::GLANCE_GAZE:
      return Glance::kGaze;
    default:
      return Glance::kDontCare;
  }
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
  }
}

pb::Glance toProto(Glance glance) {
  switch (glance) {
    case Glance::kGlance:
      return pb::GLANCE_GLANCE;
    case Glance::kGaze:
      return pb::GLANCE_GAZE;
    case Glance::kDontCare:
      break;
  }
  return pb::GLANCE_DONT_CARE;
}

Problem toCore(const pb::ControllerSpec& in, ControllerSpec& out, const std::string& where) {
  switch (in.kind()) {
    case pb::CONTROLLER_KIND_INTEREST:
      out.kind = ControllerKind::kInterest;
      break;
    case pb::CONTROLLER_KIND_MOVING:
      out.kind = ControllerKind::kMoving;
      break;
    case pb::CONTROLLER_KIND_PATH:
      out.kind = ControllerKind::kPath;
      break;
    case pb::CONTROLLER_KIND_TAG:
      out.kind = ControllerKind::kTag;
      break;
    default:
      return where + ": kind must be INTEREST, MOVING, PATH or TAG";
  }
  out.tag_name = in.tag_name();
  out.overrides = setParameters(in.overrides());
  return std::nullopt;
}

Problem applyProfile(const pb::Profile& in, Profile& profile, const std::string& where) {
  Profile candidate = profile;
  const auto* reflection = pb::Profile::GetReflection();
  for (const auto& info : profileParameters()) {
    const FieldDescriptor* field = profileField(info.name);
    if (field == nullptr || !reflection->HasField(in, field)) continue;
    candidate.*(info.field) = reflection->GetDouble(in, field);
  }
  // Checked as a whole, so that a pair like random_pitch_min/max may move together.
  if (auto error = validateProfile(candidate)) return where + ": " + *error;
  profile = candidate;
  return std::nullopt;
}

void toProto(const Profile& profile, pb::Profile* out) {
  const auto* reflection = pb::Profile::GetReflection();
  for (const auto& info : profileParameters()) {
    if (const FieldDescriptor* field = profileField(info.name)) {
      reflection->SetDouble(out, field, profile.*(info.field));
    }
  }
}

std::vector<std::pair<std::string, double>> setParameters(const pb::Profile& in) {
  std::vector<std::pair<std::string, double>> out;
  const auto* reflection = pb::Profile::GetReflection();
  for (const auto& info : profileParameters()) {
    const FieldDescriptor* field = profileField(info.name);
    if (field != nullptr && reflection->HasField(in, field)) {
      out.emplace_back(std::string(info.name), reflection->GetDouble(in, field));
    }
  }
  return out;
}

pb::Reason toProto(Reason reason) {
  switch (reason) {
    case Reason::kNone:
      return pb::REASON_UNSPECIFIED;
    case Reason::kTooClose:
      return pb::REASON_TOO_CLOSE;
    case Reason::kOccluded:
      return pb::REASON_OCCLUDED;
    case Reason::kHeadMustStayStill:
      return pb::REASON_HEAD_MUST_STAY_STILL;
    case Reason::kUnknownObject:
      return pb::REASON_UNKNOWN_OBJECT;
    case Reason::kMaxTimes:
      return pb::REASON_MAX_TIMES;
    case Reason::kPurged:
      return pb::REASON_PURGED;
    case Reason::kObjectRemoved:
      return pb::REASON_OBJECT_REMOVED;
    case Reason::kDuplicateId:
      return pb::REASON_DUPLICATE_ID;
    case Reason::kUnknownRequest:
      return pb::REASON_UNKNOWN_REQUEST;
    case Reason::kInterrupted:
      return pb::REASON_INTERRUPTED;
    case Reason::kCharacterRemoved:
      return pb::REASON_CHARACTER_REMOVED;
    case Reason::kShutdown:
      return pb::REASON_SHUTDOWN;
    case Reason::kWorldDeleted:
      return pb::REASON_WORLD_DELETED;
  }
  return pb::REASON_UNSPECIFIED;
}

pb::EventKind toProto(EventKind kind) {
  switch (kind) {
    case EventKind::kAccepted:
      return pb::EVENT_KIND_ACCEPTED;
    case EventKind::kLockBusy:
      return pb::EVENT_KIND_LOCK_BUSY;
    case EventKind::kRejected:
      return pb::EVENT_KIND_REJECTED;
    case EventKind::kStarted:
      return pb::EVENT_KIND_STARTED;
    case EventKind::kArrived:
      return pb::EVENT_KIND_ARRIVED;
    case EventKind::kEnded:
      return pb::EVENT_KIND_ENDED;
    case EventKind::kSkipped:
      return pb::EVENT_KIND_SKIPPED;
    case EventKind::kMonitorRemoved:
      return pb::EVENT_KIND_MONITOR_REMOVED;
    case EventKind::kCancelled:
      return pb::EVENT_KIND_CANCELLED;
  }
  return pb::EVENT_KIND_UNSPECIFIED;
}

void toProto(const Frame& f, pb::CharacterFrame* out) {
  out->set_character_id(f.character);
  out->set_look_seq(f.look_seq);
  auto* focus = out->mutable_focus();
  if (!f.has_focus) {
    focus->set_kind(pb::FOCUS_KIND_NONE);
  } else {
    switch (f.focus_kind) {
      case TargetKind::kObject:
        focus->set_kind(pb::FOCUS_KIND_OBJECT);
        focus->set_object_id(f.focus_object);
        break;
      case TargetKind::kLocation:
        focus->set_kind(pb::FOCUS_KIND_LOCATION);
        break;
      case TargetKind::kLocal:
        focus->set_kind(pb::FOCUS_KIND_LOCAL);
        break;
    }
    toProto(f.focus_point, focus->mutable_point_m());
  }
  switch (f.source) {
    case Source::kImmediate:
      out->set_source(pb::SOURCE_IMMEDIATE);
      break;
    case Source::kMonitor:
      out->set_source(pb::SOURCE_MONITOR);
      break;
    case Source::kUndirected:
      out->set_source(pb::SOURCE_UNDIRECTED);
      break;
    case Source::kPeripheral:
      out->set_source(pb::SOURCE_PERIPHERAL);
      break;
  }
  out->set_look(f.look == LookClass::kGlance ? pb::LOOK_CLASS_GLANCE : pb::LOOK_CLASS_GAZE);
  out->set_phase(f.phase == Phase::kShifting ? pb::PHASE_SHIFTING : pb::PHASE_FIXATING);
  out->mutable_left_eye()->set_yaw_deg(f.left_eye.yaw_deg);
  out->mutable_left_eye()->set_pitch_deg(f.left_eye.pitch_deg);
  out->mutable_right_eye()->set_yaw_deg(f.right_eye.yaw_deg);
  out->mutable_right_eye()->set_pitch_deg(f.right_eye.pitch_deg);
  out->mutable_head()->set_yaw_deg(f.head_yaw_deg);
  out->mutable_head()->set_pitch_deg(f.head_pitch_deg);
  out->set_shoulder_yaw_deg(f.shoulder_yaw_deg);
  toProto(f.gaze_dir, out->mutable_gaze_dir());
  toProto(f.fixation, out->mutable_fixation_m());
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
}

void toProto(const AwarenessChange& a, pb::AwarenessChange* out) {
  out->set_tick(a.tick);
  out->set_character_id(a.character);
  out->set_object_id(a.object);
  out->set_aware(a.aware);
}

}  // namespace gazecast::convert
