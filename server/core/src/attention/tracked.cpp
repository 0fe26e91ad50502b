// People in headsets (docs/model.md): R36 tracked heads, R37 the model's eyes inside a
// tracked head, R38 the hand-over between tracked and model eyes, R39 gaze privacy.

#include "attention/attention_manager.hpp"

#include "common/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace gazecast {
namespace {

const Tracking kUntracked{};

// R39: a fixation lands on an object or a character when it points within this of it (past an
// object's angular radius): eye trackers are accurate to a degree or two.
constexpr double kFixationSnapDeg = 2.5;
// R39: where the eyes' rays converge, when they do within these distances (the farthest, about
// half a degree of vergence at a usual IPD, is about what eye trackers resolve); otherwise a
// point as far as the model fixates directions.
constexpr double kNearestVergenceM = 0.2;
constexpr double kFarthestVergenceM = 7.0;
constexpr double kUnconvergedDistanceM = kLocalFocusDistanceM;

// The distance along `dir` from `a` of the point nearest the ray from `b` along `other` (both
// unit), or a negative number when the rays do not converge.
double convergence(const Vec3& a, const Vec3& dir, const Vec3& b, const Vec3& other) {
  const Vec3 w = a - b;
  const double c = glm::dot(dir, other);
  const double denominator = 1.0 - c * c;
  if (denominator < 1e-12) return -1.0;
  return (c * glm::dot(other, w) - glm::dot(dir, w)) / denominator;
}

// A checked pose's quaternion and directions made unit (within kUnitTolerance of it already).
void normalise(TrackedPose& p) {
  Quat& q = p.head_orientation;
  const double length = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  q = {q.x / length, q.y / length, q.z / length, q.w / length};
  for (auto* dir : {&p.left_eye_dir, &p.right_eye_dir}) {
    if (*dir) **dir = glm::normalize(**dir);
  }
}

EyeAngles anglesIn(const geom::Frame3& head, const Vec3& world_dir) {
  const auto a = geom::yawPitchOf(head.toLocal(world_dir));
  return {a.yaw_deg, a.pitch_deg};
}

}  // namespace

const Tracking& AttentionManager::tracking() const {
  return tracked_ ? tracked_->tracking : kUntracked;
}

void AttentionManager::setTracking(const Tracking& tracking) {
  if (!tracking.tracked()) {
    tracked_.reset();
    return;
  }
  tracked_ = std::make_unique<TrackedState>();
  tracked_->tracking = tracking;
  // R36: from the start the model never moves the head: it faces the body's heading until a
  // pose comes.
  motor_.setTrackedHead(0.0, 0.0, 0.0);
}

const TrackedPose* AttentionManager::trackedPose() const {
  return tracked_ && tracked_->has_pose ? &tracked_->pose : nullptr;
}

void AttentionManager::applyTrackedPose(const TrackedPose& pose) {
  TrackedState& s = *tracked_;
  if (s.has_pose && pose.t_s < s.pose.t_s) return;  // overtaken by a newer one
  // Field by field: the stored pose names no one (its character is this one).
  TrackedPose& kept = s.pose;
  kept.t_s = pose.t_s;
  kept.head_position_m = pose.head_position_m;
  kept.head_orientation = pose.head_orientation;
  if (s.tracking.eyes) {
    kept.left_eye_dir = pose.left_eye_dir;
    kept.right_eye_dir = pose.right_eye_dir;
    kept.left_lid = pose.left_lid;
    kept.right_lid = pose.right_lid;
  }  // else never kept: the character's eyes are not the samples'
  normalise(kept);
  s.has_pose = true;
  s.fresh = true;
  // The body follows at the tick (World::step): of poses faster than the ticks, the last.
}

void AttentionManager::followTrackedHead() {
  if (!tracked_ || !tracked_->has_pose) return;
  const TrackedPose& pose = tracked_->pose;
  const Vec3& head = pose.head_position_m;
  body_.position_m.x = head.x;
  body_.position_m.z = head.z;
  const double height = head.y - body_.position_m.y;
  if (height > 0.0 && height <= kMaxEyeHeightM) {
    body_.eye_height_m = height;
  } else {  // the head below the root (or far above it): the root goes with the head
    body_.position_m.y = head.y - body_.eye_height_m;
  }
  const auto angles = geom::yawPitchRollOf(pose.head_orientation);
  motor_.setTrackedHead(angles.yaw_deg - body_.heading_deg, angles.pitch_deg, angles.roll_deg);
}

bool AttentionManager::eyesReach(const Vec3& point) const {
  const auto from_head = motor_.targetRelativeToHead(body_, point);
  return std::abs(from_head.yaw_deg) <= profile_->eye_range_yaw_deg - profile_->eye_margin_deg &&
         std::abs(from_head.pitch_deg) <= profile_->eye_range_pitch_deg - profile_->eye_margin_deg;
}

Vec3 AttentionManager::headToBodyLocal(const Vec3& head_dir) const {
  const Vec3 world = motor_.headFrame(body_).toWorld(head_dir);
  return geom::Frame3::fromYawPitch(body_.heading_deg, 0.0).toLocal(world);
}

Target AttentionManager::fixationTarget(const WorldView& view) const {
  const FixationFilter& filter = tracked_->filter;
  const Vec3 eye = GazeMotor::eyeCentre(body_);
  const Vec3 dir = filter.direction();
  // What it points at: the nearest in angle, past its own angular radius.
  double best = kFixationSnapDeg;
  Target target;
  bool found = false;
  const auto consider = [&](const Vec3& point, double radius_m) {
    const Vec3 to = point - eye;
    const double distance = glm::length(to);
    if (distance < 1e-6) return false;
    const double off = geom::angleBetweenDeg(dir, to) - geom::toDeg(std::atan2(radius_m, distance));
    if (!(off < best)) return false;
    best = off;
    return true;
  };
  for (const AwareEntry& entry : awareness_) {
    if ((entry.serial & WorldView::kPersonBit) != 0) continue;  // characters below, by the eyes
    const ObjectState* object = view.findPerceived(entry.serial);
    if (object != nullptr && consider(object->position_m, geom::boundingRadius(object->shape))) {
      target = Target::object(object->id);
      found = true;
    }
  }
  for (std::size_t i = 0; i < view.characterCount(); ++i) {
    if (view.characterId(i) == id_) continue;
    const WorldView::Pose pose = view.characterPose(i);
    if (consider(partPoint(pose, CharacterPart::kEyes), 0.0)) {
      target = Target::character(view.characterId(i), CharacterPart::kEyes);
      found = true;
    }
  }
  return found ? target : Target::location(fixationPoint());
}

Vec3 AttentionManager::fixationPoint() const {
  const FixationFilter& filter = tracked_->filter;
  const Vec3 eye = GazeMotor::eyeCentre(body_);
  double distance = kUnconvergedDistanceM;
  Vec3 left, right;
  if (filter.eyes(left, right)) {
    const Vec3 half_ipd = motor_.headFrame(body_).left * (0.5 * body_.ipd_m);
    const double along = convergence(eye + half_ipd, left, eye - half_ipd, right);
    if (along >= kNearestVergenceM && along <= kFarthestVergenceM) distance = along;
  }
  return eye + filter.direction() * distance;
}

void AttentionManager::trackEyes(const WorldView& view, const Emitter& emit) {
  TrackedState& s = *tracked_;
  const TrackedPose& pose = s.pose;
  const bool sample = s.fresh && (pose.left_eye_dir || pose.right_eye_dir);
  s.fresh = false;
  if (sample) {
    s.last_sample_t = view.t;
    if (!s.eyes_live) {  // R38: the samples are back; R39: a fixation begins with them
      s.eyes_live = true;
      s.returned_t = view.t;
      s.handing_back = true;
      s.filter.reset();
    }
  } else if (s.eyes_live && view.t - s.last_sample_t >= profile_->tracking_timeout_s - 1e-9) {
    // R38: no sample for tracking_timeout_s: the model takes the eyes from where they are shown.
    s.eyes_live = false;
    if (s.tracking.eye_privacy == EyePrivacy::kRaw) motor_.placeEyes(s.shown_left, s.shown_right);
    if (look_ && look_->source == Source::kTracked) endLook(Reason::kNone, emit);
    return;
  }
  if (!sample) return;
  const Vec3* left = pose.left_eye_dir ? &*pose.left_eye_dir : nullptr;
  const Vec3* right = pose.right_eye_dir ? &*pose.right_eye_dir : nullptr;
  switch (s.filter.add(pose.t_s, left, right)) {
    case FixationFilter::Step::kOnset: {
      // R39: each fixation becomes a look at its point, the model's own (saccade, fixational
      // movements). What the person looks at is theirs: a look under way ends for it.
      if (look_) endLook(Reason::kInterrupted, emit);
      Request& request = undirected_request_;
      resetKeepingBuffers(request);
      request.glance = Glance::kGaze;
      request.min_distance_m = kNoMinimumDistance;
      request.length_s = kMaxLookLengthS;  // until the next fixation, or the samples stop
      request.target = fixationTarget(view);
      startLook(Source::kTracked, request, false, view, emit);
      break;
    }
    case FixationFilter::Step::kFixating:
      // The fixation's point, from more of its samples (an object or a character stays itself).
      if (look_ && look_->source == Source::kTracked &&
          look_->target.kind == TargetKind::kLocation) {
        look_->target.point = fixationPoint();
      }
      break;
    case FixationFilter::Step::kNone:
    case FixationFilter::Step::kSaccade:
      break;
  }
}

void AttentionManager::finishTrackedFrame(const WorldView& view, Frame& frame) {
  TrackedState& s = *tracked_;
  frame.has_head_roll = true;  // R36: the head in the usual chain, and its roll
  frame.head_roll_deg = motor_.headRollDeg();
  frame.has_eye_source = s.tracking.eyes;
  frame.eyes_tracked = s.eyes_live;
  if (s.eyes_live && s.tracking.eye_privacy == EyePrivacy::kRaw) showSampledEyes(view, frame);
  s.shown_left = frame.left_eye;
  s.shown_right = frame.right_eye;
}

void AttentionManager::showSampledEyes(const WorldView& view, Frame& frame) {
  TrackedState& s = *tracked_;
  const TrackedPose& pose = s.pose;
  const geom::Frame3& head = motor_.headFrame(body_);
  const Vec3& left_dir = pose.left_eye_dir ? *pose.left_eye_dir : *pose.right_eye_dir;
  const Vec3& right_dir = pose.right_eye_dir ? *pose.right_eye_dir : *pose.left_eye_dir;
  const auto inRange = [&](EyeAngles e) {
    e.yaw_deg = std::clamp(e.yaw_deg, -profile_->eye_range_yaw_deg, profile_->eye_range_yaw_deg);
    e.pitch_deg =
        std::clamp(e.pitch_deg, -profile_->eye_range_pitch_deg, profile_->eye_range_pitch_deg);
    return e;
  };
  EyeAngles left = inRange(anglesIn(head, left_dir));
  EyeAngles right = inRange(anglesIn(head, right_dir));
  if (s.handing_back) {
    // R38: handed back over handover_s, from the model's eyes (this frame's) to the samples'; and
    // no eye faster than 700 deg/s from the last frame, so the hand-over lasts until it is there.
    const double since = view.t - s.returned_t;
    const double w = profile_->handover_s > 0.0 ? std::min(1.0, since / profile_->handover_s) : 1.0;
    const double cap = GazeMotor::kEyeSpeedLimitDegS * view.dt;
    bool capped = false;
    const auto handOver = [&](const EyeAngles& model, const EyeAngles& sampled,
                              const EyeAngles& last) {
      const EyeAngles wanted{model.yaw_deg + w * (sampled.yaw_deg - model.yaw_deg),
                             model.pitch_deg + w * (sampled.pitch_deg - model.pitch_deg)};
      const double d_yaw = wanted.yaw_deg - last.yaw_deg;
      const double d_pitch = wanted.pitch_deg - last.pitch_deg;
      const double step = std::hypot(d_yaw, d_pitch);
      if (step <= cap) return wanted;
      capped = true;
      return EyeAngles{last.yaw_deg + d_yaw * cap / step, last.pitch_deg + d_pitch * cap / step};
    };
    left = handOver(frame.left_eye, left, s.shown_left);
    right = handOver(frame.right_eye, right, s.shown_right);
    s.handing_back = w < 1.0 || capped;
  }
  frame.left_eye = left;
  frame.right_eye = right;
  const Vec3 cyclopean = head.toWorld(geom::directionOf(0.5 * (left.yaw_deg + right.yaw_deg),
                                                        0.5 * (left.pitch_deg + right.pitch_deg)));
  const Vec3 eye = GazeMotor::eyeCentre(body_);
  frame.fixation = eye + cyclopean * glm::length(frame.fixation - eye);
  frame.gaze_dir = cyclopean;
  if (pose.left_lid || pose.right_lid) {  // the samples' lids, where given
    frame.left_lid_closure = pose.left_lid.value_or(pose.right_lid.value_or(0.0));
    frame.right_lid_closure = pose.right_lid.value_or(pose.left_lid.value_or(0.0));
  }
}

}  // namespace gazecast
