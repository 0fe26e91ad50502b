#include "output.hpp"

#include <cstdint>
#include <string>

namespace gazecast {
namespace {

using OrderedJson = nlohmann::ordered_json;

OrderedJson vec3Json(const Vec3& v) { return OrderedJson::array({v.x, v.y, v.z}); }

// Computed from the tick rather than taken from the core's t, so that every consumer can
// reproduce it exactly from the tick.
double tickTime(std::int64_t tick, double tick_hz) { return static_cast<double>(tick) / tick_hz; }

// The keys every line starts with, from the record it tells of: {"type", "tick", "t"},
// and "character" for the records of one character (all but a contact's).
template <typename Record>
OrderedJson lineHead(const char* type, const Record& record, double tick_hz) {
  OrderedJson j;
  j["type"] = type;
  j["tick"] = record.tick;
  j["t"] = tickTime(record.tick, tick_hz);
  if constexpr (requires { record.character; }) j["character"] = record.character;
  return j;
}

// A key only when its value says something, so that lines without it stay as they were
// byte for byte (the paper's output has none of R28's or R33's keys).
template <typename Value>
void putIfAny(OrderedJson& j, const char* key, const Value& value) {
  if (!value.empty()) j[key] = value;
}

OrderedJson eyeJson(const EyeAngles& eye) {
  OrderedJson j;
  j["yaw_deg"] = eye.yaw_deg;
  j["pitch_deg"] = eye.pitch_deg;
  return j;
}

}  // namespace

OrderedJson frameToJson(const Frame& frame, double tick_hz) {
  OrderedJson j = lineHead("frame", frame, tick_hz);
  j["look_seq"] = frame.look_seq;
  OrderedJson focus;
  if (frame.has_focus) {
    focus["kind"] = std::string(toString(frame.focus_kind));
    if (frame.focus_kind == TargetKind::kObject) focus["object"] = frame.focus_object;
    if (frame.focus_kind == TargetKind::kCharacter) {  // R26
      focus["character"] = frame.focus_character;
      focus["part"] = std::string(toString(frame.focus_part));
    }
    focus["point"] = vec3Json(frame.focus_point);
  } else {
    focus["kind"] = "none";  // no point: the frame's fixation says where the eyes are
  }
  j["focus"] = std::move(focus);
  j["source"] = std::string(toString(frame.source));
  j["look"] = std::string(toString(frame.look));
  j["phase"] = std::string(toString(frame.phase));
  OrderedJson eyes;
  eyes["left"] = eyeJson(frame.left_eye);
  eyes["right"] = eyeJson(frame.right_eye);
  j["eyes"] = std::move(eyes);
  if (frame.has_lids) {  // R20; a character without lids (the paper preset) has no key
    OrderedJson lids;
    lids["left"] = frame.left_lid_closure;
    lids["right"] = frame.right_lid_closure;
    j["lids"] = std::move(lids);
  }
  OrderedJson head;
  head["yaw_deg"] = frame.head_yaw_deg;
  head["pitch_deg"] = frame.head_pitch_deg;
  if (frame.has_head_roll) head["roll_deg"] = frame.head_roll_deg;  // R36: tracked heads only
  j["head"] = std::move(head);
  // R38: where a person's tracked eyes come from this frame (eye-tracked characters only).
  if (frame.has_eye_source) j["eye_source"] = frame.eyes_tracked ? "tracked" : "model";
  OrderedJson shoulders;
  shoulders["yaw_deg"] = frame.shoulder_yaw_deg;
  j["shoulders"] = std::move(shoulders);
  j["gaze_dir"] = vec3Json(frame.gaze_dir);
  j["fixation"] = vec3Json(frame.fixation);
  OrderedJson collisions = OrderedJson::array();
  for (const CollisionCourse& c : frame.collisions) {
    OrderedJson entry;
    entry["object"] = c.object;
    entry["ttc_s"] = c.ttc_s;
    collisions.push_back(std::move(entry));
  }
  j["collision"] = std::move(collisions);
  putIfAny(j, "looking_at", frame.looking_at);  // R28 Mutual gaze
  putIfAny(j, "eye_contact", frame.eye_contact);
  putIfAny(j, "looked_at_by", frame.looked_at_by);
  return j;
}

OrderedJson eventToJson(const Event& event, double tick_hz) {
  OrderedJson j = lineHead("event", event, tick_hz);
  j["request"] = event.request;
  j["requester"] = event.requester;
  j["event"] = std::string(toString(event.kind));
  if (event.reason != Reason::kNone) j["reason"] = std::string(toString(event.reason));
  if (event.kind == EventKind::kLockBusy) j["holder"] = event.holder;
  if (event.duplicate) j["duplicate"] = true;
  putIfAny(j, "action", event.action);  // R33 Action templates
  putIfAny(j, "period", event.period);
  return j;
}

OrderedJson awarenessToJson(const AwarenessChange& change, double tick_hz) {
  OrderedJson j = lineHead("aware", change, tick_hz);
  j["object"] = change.object;
  j["aware"] = change.aware;
  return j;
}

OrderedJson contactToJson(const ContactChange& change, double tick_hz) {
  OrderedJson j = lineHead("contact", change, tick_hz);  // R28 Mutual gaze
  j["a"] = change.a;
  j["b"] = change.b;
  j["started"] = change.started;
  return j;
}

void JsonLinesWriter::write(const StepResult& result) {
  for (const Event& event : result.events) line(eventToJson(event, tick_hz_));
  for (const AwarenessChange& change : result.awareness) line(awarenessToJson(change, tick_hz_));
  for (const ContactChange& change : result.contacts) line(contactToJson(change, tick_hz_));
  for (const Frame& frame : result.frames) line(frameToJson(frame, tick_hz_));
}

void JsonLinesWriter::line(const OrderedJson& value) {
  // Doubles come out as nlohmann's shortest round-trip form: exact and deterministic.
  // Invalid UTF-8 in ids (only possible from API callers, not from parsed scenes) is
  // replaced rather than aborting the run.
  out_ << value.dump(-1, ' ', false, OrderedJson::error_handler_t::replace) << '\n';
}

}  // namespace gazecast
