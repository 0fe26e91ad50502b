// One tick of a character (AttentionManager::step): the motor, the lids and fixational
// movements, the monitors, perception, the channels, and the frame it shows.

#include "attention/attention_manager.hpp"

#include "common/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gazecast {

// R21 Fixational movements: how far refixations may land from the look's target: an object's
// angular radius (none for one under half a degree: a point), the whole range for R8's directions,
// none for a location.
double AttentionManager::fixationalSpreadDeg(const WorldView& view) const {
  constexpr double kPointDeg = 0.5;
  switch (look_->target.kind) {
    case TargetKind::kLocal:
      return profile_->refixation_range_deg;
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

void AttentionManager::step(const WorldView& view, const Emitter& emit, Frame& frame) {
  // Motion over the tick that just passed (tick 0 is the initial state: nothing moves).
  const EyeAngles left_before = motor_.leftEye(), right_before = motor_.rightEye();
  if (tracked_ && tracked_->tracking.eyes) trackEyes(view, emit);  // R38, R39
  if (look_ && view.tick > 0) {
    if (const auto point =
            resolvePoint(look_->target, view, look_->keep_preferred_pitch, look_->hint)) {
      look_->last_point = *point;
    }
    const bool over_the_shoulder_barred =
        profile_->drop_passed_objects != 0.0 && look_->source == Source::kUndirected;  // R24
    motor_.advance(body_, look_->last_point, *profile_, view.dt,                       // R13, R14
                   over_the_shoulder_barred ? kUndirectedMaxHeadYawDeg
                                            : std::numeric_limits<double>::infinity());
    if (!look_->arrived && motor_.settled()) arrive(view, emit);
    markAwareOf(look_->target, view, look_->hint, emit);
  }
  lids_.advance(view.t, *profile_);  // R20 Blinks and lids
  // R21 Fixational movements: small saccades while the look fixates (arrived, no saccade under
  // way), within what R25's eye speed limit leaves after the motor's own movement this tick.
  const bool fixating = look_ && look_->arrived && !motor_.inSaccade();
  const double motor_step =
      std::max(std::hypot(motor_.leftEye().yaw_deg - left_before.yaw_deg,
                          motor_.leftEye().pitch_deg - left_before.pitch_deg),
               std::hypot(motor_.rightEye().yaw_deg - right_before.yaw_deg,
                          motor_.rightEye().pitch_deg - right_before.pitch_deg));
  fixation_.advance(view.t, view.dt, fixating, fixating ? fixationalSpreadDeg(view) : 0.0,
                    GazeMotor::kEyeSpeedLimitDegS * view.dt - motor_step, *profile_);
  // R24 Passed objects: an undirected look at an object (or a character, R27) ends once it falls
  // behind, checked every tick.
  if (look_ && profile_->drop_passed_objects != 0.0 && look_->source == Source::kUndirected &&
      (look_->target.kind == TargetKind::kObject || look_->target.kind == TargetKind::kCharacter) &&
      forwardDistance(look_->last_point) < kUndirectedMinDistanceM) {
    endLook(Reason::kNone, emit);
  }
  checkMonitors(view, emit);
  // R16-R18: may take the immediate channel for an imminent object, on the ticks the
  // character perceives (R41 Perception rate); with blinks_occlude, shut lids see nothing (R20).
  // Otherwise only the threat lane is gathered, for the collision courses (R19 Awareness list).
  if (perceivesThisTick(view) &&
      (profile_->blinks_occlude == 0.0 || !lids_.shut(view.t, *profile_))) {
    perceive(view, emit);
  } else {
    gatherThreatLane(view);
  }
  // R38: while a person's eyes are tracked, requests wait for the model to have them.
  if (pending_immediate_ && !eyesLive()) processImmediate(view, emit);
  // R10 Look length: a look lasts its length from arrival, then the next request is chosen this
  // tick.
  if (look_ && look_->arrived &&
      static_cast<double>(view.tick - look_->arrived_tick) * view.dt >= look_->length_s) {
    endLook(Reason::kNone, emit);
  }
  if (!look_) chooseNext(view, emit);
  fillFrame(view, frame);
  if (tracked_) finishTrackedFrame(view, frame);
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
  // R21 Fixational movements: the fixational movements drawn on top of the motor's eyes, inside
  // their range.
  const auto withFixation = [&](EyeAngles e) {
    e.yaw_deg = std::clamp(e.yaw_deg + fixation_.yawDeg(), -profile_->eye_range_yaw_deg,
                           profile_->eye_range_yaw_deg);
    e.pitch_deg = std::clamp(e.pitch_deg + fixation_.pitchDeg(), -profile_->eye_range_pitch_deg,
                             profile_->eye_range_pitch_deg);
    return e;
  };
  frame.left_eye = withFixation(motor_.leftEye());
  frame.right_eye = withFixation(motor_.rightEye());
  frame.head_yaw_deg = motor_.headYawDeg();
  frame.head_pitch_deg = motor_.headPitchDeg();
  frame.shoulder_yaw_deg = motor_.shoulderYawDeg();
  frame.has_head_roll = false;  // R36: finishTrackedFrame's, for tracked characters
  frame.head_roll_deg = 0.0;
  frame.has_eye_source = false;
  frame.eyes_tracked = false;
  frame.has_lids = EyeLids::live(*profile_);  // R20 Blinks and lids
  frame.left_lid_closure = lids_.closure(view.t, frame.left_eye.pitch_deg, *profile_);
  frame.right_lid_closure = lids_.closure(view.t, frame.right_eye.pitch_deg, *profile_);
}

}  // namespace gazecast
