// R6 Undirected attention, R7 Looking around, R8 Random direction: where the eyes go when
// nothing asks for them.

#include "attention/attention_manager.hpp"

#include "common/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace gazecast {

// R6-R8: undirected attention, when nothing else asks for the eyes.
void AttentionManager::undirected(const WorldView& view, const Emitter& emit) {
  Request& request = undirected_request_;
  resetKeepingBuffers(request);
  request.glance = Glance::kDontCare;
  aimUndirected(view, request);
  startLook(Source::kUndirected, request, false, view, emit);
}

namespace {

// Target::local(direction), written into `target` (its strings' buffers kept).
void aimLocal(const Vec3& direction, Target& target) {
  resetKeepingBuffers(target);
  target.kind = TargetKind::kLocal;
  target.point = direction;
}

}  // namespace

void AttentionManager::aimUndirected(const WorldView& view, Request& request) {
  request.min_distance_m = kNoMinimumDistance;
  // R37 Head-only headset eyes: inside a tracked head, directions are the head's and choices
  // only what the eyes reach.
  const bool head_tracked = motor_.headTracked();
  const auto aimDirection = [&](double yaw_deg, double pitch_deg) {
    const Vec3 d = geom::directionOf(yaw_deg, pitch_deg);
    aimLocal(head_tracked ? headToBodyLocal(d) : d, request.target);
  };
  if (!rng_.bernoulli(profile_->p_look_around)) {
    // R6 Undirected attention: the default direction, forward and pitched by the preferred angle,
    // no variation.
    aimDirection(0.0, profile_->preferred_pitch_deg);
    return;
  }
  if (!rng_.bernoulli(profile_->p_random_location) && !awareness_.empty()) {
    // R7 Looking around: a uniform pick from the awareness list, accepted with probability =
    // interest; R27 Characters perceive characters: the list holds characters too, looked at in the
    // eyes.
    const int tries = static_cast<int>(profile_->max_object_tries);
    for (int attempt = 0; attempt < tries; ++attempt) {
      const AwareEntry& pick = awareness_[rng_.index(awareness_.size())];
      const ObjectState* object = view.findPerceived(pick.serial);
      if (object == nullptr || !rng_.bernoulli(object->interest)) continue;
      aimAt(*object, view, request.target);
      request.min_distance_m = kUndirectedMinDistanceM;
      if (checkRequest(request, view) == Reason::kNone &&
          (!head_tracked || eyesReach(resolvePoint(request.target, view, false).value()))) {
        return;
      }
      request.min_distance_m = kNoMinimumDistance;  // behind or hidden: try another
    }
  }
  // R8 Random direction: a random direction in the front half, at the preferred pitch with its
  // probability; R37: within the eyes' reach of a tracked head.
  const double reach_yaw = std::max(0.0, profile_->eye_range_yaw_deg - profile_->eye_margin_deg);
  const double reach_pitch =
      std::max(0.0, profile_->eye_range_pitch_deg - profile_->eye_margin_deg);
  const double yaw = head_tracked ? rng_.uniform(-reach_yaw, reach_yaw) : rng_.uniform(-90.0, 90.0);
  double pitch = rng_.bernoulli(profile_->p_keep_preferred_pitch)
                     ? profile_->preferred_pitch_deg
                     : rng_.uniform(profile_->random_pitch_min_deg, profile_->random_pitch_max_deg);
  if (head_tracked) pitch = std::clamp(pitch, -reach_pitch, reach_pitch);
  aimDirection(yaw, pitch);
}

}  // namespace gazecast
