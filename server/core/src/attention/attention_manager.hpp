#pragma once
// AttentionManager: one character's attention (paper: The Attention Manager). Arbitrates
// the immediate channel, the monitor array and undirected attention (R1-R8), processes the
// chosen request (R9-R11), drives the GazeMotor (R12-R14), reports R15 events and keeps the
// awareness list with the default interest controller (R17, R19).

#include "attention/monitor_table.hpp"
#include "common/geometry.hpp"
#include "common/recycle.hpp"
#include "common/rng.hpp"
#include "common/serial_map.hpp"
#include "gazecast/command.hpp"
#include "gazecast/controllers.hpp"
#include "gazecast/profile.hpp"
#include "gazecast/types.hpp"
#include "gazecast/world_def.hpp"
#include "motor/eyelids.hpp"
#include "motor/fixation.hpp"
#include "motor/gaze_motor.hpp"
#include "perception/spatial_index.hpp"
#include "perception/threat_lane.hpp"
#include "tracking/fixation_filter.hpp"
#include "world/world_view.hpp"

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gazecast {

// The immediate channel (R2, R3) carries clients' immediate requests and the peripheral
// controllers' captures (R18 Time to contact).
inline bool isImmediateChannel(Source source) {
  return source == Source::kImmediate || source == Source::kPeripheral;
}

class StateReader;
class StateWriter;

/// Distance at which a Local (direction) target is fixated: far enough that vergence is
/// negligible, so only the direction matters.
inline constexpr double kLocalFocusDistanceM = 10.0;

class AttentionManager {
 public:
  AttentionManager(std::string id, std::shared_ptr<const Profile> profile, const BodyPose& body,
                   std::uint64_t world_seed);

  const std::string& id() const { return id_; }
  const BodyPose& body() const { return body_; }
  void setBody(const BodyPose& body) { body_ = body; }
  /// Dead reckoning of the body between pose updates; a tracked head is held where its last
  /// pose put it (R36), and the body with it.
  void moveBody(double dt_s) {
    if (!tracked_) body_.position_m += body_.velocity_m_s * dt_s;
  }
  const Profile& profile() const { return *profile_; }
  /// The profile itself, for the world to share it with characters of an equal one.
  const std::shared_ptr<const Profile>& sharedProfile() const { return profile_; }
  void setProfile(std::shared_ptr<const Profile> profile);
  /// Takes `equal`, a profile equal to its own, to share it (no behaviour changes).
  void shareProfile(std::shared_ptr<const Profile> equal) { profile_ = std::move(equal); }
  /// R36 Tracked characters: what a client tracks of this character (nothing, for the model's own).
  const Tracking& tracking() const;
  /// Set once, when the character is added (a checked Tracking: eyes only with the head).
  void setTracking(const Tracking& tracking);
  /// A checked pose of the tracked head (and eyes), kept normalised: it applies at the next
  /// tick. A pose older (by t_s) than the last one is dropped.
  void applyTrackedPose(const TrackedPose& pose);
  /// The last tracked pose, or null (none yet, or not tracked).
  const TrackedPose* trackedPose() const;
  /// R36: the body stands under the tracked head (the eyes' midpoint at head_position_m, the
  /// root's height kept where it can be) and the motor's head is the tracked one. Before each
  /// tick (the last pose since the one before applies), and after a body is set.
  void followTrackedHead();

  /// R27 Characters perceive characters: how the others perceive this character: interest, tags,
  /// and its serial (WorldView::kPersonBit | n, unique in its world).
  void setPresence(double interest, std::vector<std::pair<std::string, double>> tags,
                   std::uint32_t serial) {
    interest_ = interest;
    tags_ = std::move(tags);
    person_serial_ = serial;
  }
  std::uint32_t personSerial() const { return person_serial_; }
  double interest() const { return interest_; }
  const std::vector<std::pair<std::string, double>>& tags() const { return tags_; }
  /// R27 Characters perceive characters: this character's stand-in in the others' perception, as it
  /// stands now.
  ObjectState perceivedAs() const;
  /// Moves an existing stand-in to where this character stands now (no allocation).
  void updatePerceived(ObjectState& stand_in) const;
  /// R17 Peripheral controllers: the peripheral controllers, each with its own view of the
  /// parameters.
  void setControllers(const std::vector<ControllerSpec>& controllers);
  std::vector<ControllerSpec> controllers() const;
  /// R19 Awareness list: the ids on the awareness list, in the order they joined it.
  std::vector<std::string> awareness(const WorldView& view) const;

  /// R19 Awareness list: the object joins the awareness list (an AwarenessChange), or is seen again
  /// now. R19. Returns the object's entry in aware_index_ (valid until the next change to it).
  std::uint32_t* markAware(const ObjectState& object, const WorldView& view, const Emitter& emit);

  SubmitOutcome submitImmediate(const Request& request, const WorldView& view, const Emitter& emit);
  SubmitOutcome submitMonitor(Request request, const WorldView& view, const Emitter& emit);
  int purge(const PurgeFilter& filter, const Emitter& emit);
  void onObjectRemoved(const std::string& object_id, std::uint32_t serial, const Emitter& emit);
  /// R26 Characters as targets: another character left the world: monitors on it go, a look at it
  /// ends (both with reason CHARACTER_REMOVED). R27 Characters perceive characters: it also leaves
  /// the awareness list.
  void onCharacterRemoved(const std::string& character_id, std::uint32_t serial,
                          const Emitter& emit);
  /// R29 Conversation gaze: the requester's live requests end (ENDED, or MONITOR_REMOVED) with the
  /// reason.
  void endRequestsOf(const std::string& requester, Reason reason, const Emitter& emit);
  /// Every live request gets CANCELLED with the reason (R15 Request events).
  void cancelAll(Reason reason, const Emitter& emit);
  /// A request of this id is waiting, looked at or monitored.
  bool hasLive(const std::string& request_id) const { return isLive(request_id); }
  /// The requester's monitors (on `target` only, when given) go with MONITOR_REMOVED and
  /// the reason; returns how many.
  int removeMonitorsOf(const std::string& requester, const Target* target, Reason reason,
                       const Emitter& emit);
  /// R33 Action templates: while any hold lasts, every look keeps the head and shoulders still (R9
  /// refuses those that need them); taking the first hold stops them where they are.
  void holdHead(bool hold);
  int headHolds() const { return head_holds_; }

  /// R34 Reactive actions: a react controller found its object within reach on a collision course
  /// this tick. The world starts the action and then calls markReacted, so one object starts it
  /// once.
  struct Reaction {
    std::string controller;  ///< the controller's name, the action's requester
    std::string action;
    Target target;
    std::uint32_t serial = 0;
  };
  const std::vector<Reaction>& reactions() const { return reactions_; }
  void markReacted(std::uint32_t serial) { reacted_.insert(serial); }

  /// One tick: motion, arrival, R5 checks, perception (R16-R18), arbitration, awareness,
  /// collision courses, and the frame.
  void step(const WorldView& view, const Emitter& emit, Frame& frame);

  /// Everything that decides the character's future (not per-tick scratch or derived
  /// indices), for World::save and World::stateHash; load rebuilds the derived parts.
  /// `view` names the objects and characters on the awareness list, which keeps serials.
  void save(StateWriter& out, const WorldView& view) const;
  void load(StateReader& in);
  /// What a restored state holds that no command could have made (a request no check would
  /// pass, a look that arrived after now, a non-finite angle, an awareness list naming what
  /// is not in `view` or not by its serial), or nothing.
  std::optional<std::string> restoredError(std::int64_t next_tick, const WorldView& view) const;
  /// After restoredError: the ids the saved awareness list carried are no longer needed.
  void dropRestoredIds() { restored_aware_ids_ = {}; }

 private:
  static constexpr double kNoMinimumDistance = -std::numeric_limits<double>::infinity();
  // Undirected looks at objects refuse, like a default request, what is not in front.
  static constexpr double kUndirectedMinDistanceM = 0.3;
  // R24 Passed objects: walkers do not look back over the shoulder: an undirected look
  // turns head and shoulders at most this far from the body's heading (the eyes may go
  // further).
  static constexpr double kUndirectedMaxHeadYawDeg = 90.0;
  // R26 Characters as targets: the parts of another character, from its eyes' midpoint.
  static constexpr double kEyesAheadOfHeadCentreM = 0.09;
  static constexpr double kChestBelowEyesM = 0.35;
  struct Look {
    Source source = Source::kUndirected;
    bool from_request = false;  // immediate or monitor: its requester hears of it
    std::string request_id, requester;
    Target target;
    bool keep_preferred_pitch = false;  // R11 Preferred gaze angle, object targets
    bool keep_head_still = false;
    LookClass look_class = LookClass::kGaze;
    double length_s = 0.0;  // R10 Look length: counted from arrival
    bool arrived = false;
    std::int64_t arrived_tick = 0;
    std::uint64_t seq = 0;
    Vec3 last_point{0.0};
    std::uint32_t object_serial = 0xFFFFFFFFu;  // for object targets: the object's serial
    mutable TargetHint hint;                    // a cache: where the target was found last tick

    friend void resetKeepingBuffers(Look& look) {
      resetKeepingMembers(look, &Look::request_id, &Look::requester, &Look::target);
    }
  };
  struct AwareEntry {  // the object's (or character's) serial: its id is the world's
    std::uint32_t serial = 0;
    double last_seen_t = 0.0;
  };
  // What a peripheral controller reads of the profile (R17, R18), with its overrides: a few
  // numbers, not a whole Profile per controller.
  struct ControllerParams {
    double moving_speed_threshold_m_s = 0.0, path_length_m = 0.0, path_half_width_m = 0.0;  // R17
    double imminent_ttc_s = 0.0, p_monitor_peripheral = 0.0, peripheral_monitor_interval_s = 0.0;
  };
  struct Controller {
    ControllerSpec spec;
    std::string name;         // the requester of its requests
    ControllerParams params;  // the character's profile with the controller's overrides
    std::optional<CorridorQuery> corridor;  // kPath: this tick's corridor, if walking
  };
  // The most imminent object of a tick's scan, to become an immediate request (R18 Time to
  // contact).
  struct Imminent {
    const ObjectState* object = nullptr;
    double ttc_s = 0.0;
    const Controller* controller = nullptr;
  };

  template <typename Archive>
  void transfer(Archive& a, const WorldView* view);
  bool isLive(const std::string& request_id) const;
  std::optional<Vec3> resolvePoint(const Target& target, const WorldView& view,
                                   bool keep_preferred_pitch) const {
    TargetHint once;
    return resolvePoint(target, view, keep_preferred_pitch, once);
  }
  std::optional<Vec3> resolvePoint(const Target& target, const WorldView& view,
                                   bool keep_preferred_pitch, TargetHint& hint) const;
  /// R26 Characters as targets: the midpoint of another character's eyes, its head's centre
  /// (behind the eyes) or its chest.
  static Vec3 partPoint(const WorldView::Pose& other, CharacterPart part) {
    const Vec3 eyes = GazeMotor::eyeCentre(other.position_m, other.eye_height_m);
    switch (part) {
      case CharacterPart::kEyes:
        return eyes;
      case CharacterPart::kHead:
        return eyes - geom::directionOf(other.heading_deg, 0.0) * kEyesAheadOfHeadCentreM;
      case CharacterPart::kBody:
        return eyes - Vec3(0.0, kChestBelowEyesM, 0.0);
    }
    return eyes;
  }
  /// The body's forward axis (horizontal, along its heading), cached while the heading stays.
  const Vec3& forwardAxis() const;
  /// R5, R9: how far ahead of the eyes `point` lies along the forward axis.
  double forwardDistance(const Vec3& point) const;
  /// R9; `hint` caches where the target was found (a monitor's, or a scratch one).
  Reason checkRequest(const Request& request, const WorldView& view, TargetHint& hint) const;
  Reason checkRequest(const Request& request, const WorldView& view) const {
    TargetHint once;
    return checkRequest(request, view, once);
  }
  LookClass chooseLookClass(Glance glance, const Vec3& point, std::optional<double> p_glance);
  /// R30 Target-dependent looks: the first look rule matching the target, or null.
  const LookRule* lookRuleFor(const Target& target, const WorldView& view) const;

  void startLook(Source source, const Request& request, bool from_request, const WorldView& view,
                 const Emitter& emit);
  SubmitOutcome acceptImmediate(Request request, Source source, const WorldView& view,
                                const Emitter& emit);
  void endLook(Reason reason, const Emitter& emit);
  void arrive(const WorldView& view, const Emitter& emit);
  void removeMonitor(std::size_t index, Reason reason, const Emitter& emit);
  void releaseLockIf(const std::string& request_id);
  void preemptLockHolder(const Emitter& emit);

  void checkMonitors(const WorldView& view, const Emitter& emit);
  void processImmediate(const WorldView& view, const Emitter& emit);
  void chooseNext(const WorldView& view, const Emitter& emit);
  bool chooseMonitor(const WorldView& view, const Emitter& emit);
  void undirected(const WorldView& view, const Emitter& emit);
  /// R6-R8: what an undirected look aims at, written into `request`.
  void aimUndirected(const WorldView& view, Request& request);
  void perceive(const WorldView& view, const Emitter& emit);
  /// R41 Perception rate: ticks between two perceptions (1: every tick), and whether this is one of
  /// them.
  int perceptionPeriodTicks(const WorldView& view) const;
  bool perceivesThisTick(const WorldView& view) const;
  /// The threat lane alone into candidates_ (sorted); whether characters are in it.
  bool gatherThreatLane(const WorldView& view);
  bool selects(const Controller& c, const ObjectState& object,
               const WorldView::PerceivedPoint& point) const;
  bool selects(const Controller& c,
               const WorldView::PerceivedPoint& point) const;  // kMoving, kPath
  bool mayAskFor(const WorldView::PerceivedPoint& point) const;
  bool busyWith(const ObjectState& object, const WorldView& view) const;
  void submitPeripheralMonitor(const Controller& c, const ObjectState& object,
                               const WorldView& view, const Emitter& emit);
  void submitPeripheralImmediate(const Imminent& imminent, const WorldView& view,
                                 const Emitter& emit);
  void findCollisions(const WorldView& view, Frame& frame);
  void findReactions(const WorldView& view, const Frame& frame);
  /// The target's object, or its character when this one perceives characters (R27 Characters
  /// perceive characters).
  void markAwareOf(const Target& target, const WorldView& view, TargetHint& hint,
                   const Emitter& emit);
  /// aware_index_ from a restored awareness_, none captured; a serial listed twice makes
  /// the state malformed.
  void indexAwareness() {
    aware_index_.clear();
    for (std::size_t i = 0; i < awareness_.size(); ++i) {
      if (!aware_index_.tryEmplace(awareness_[i].serial, static_cast<std::uint32_t>(i) << 1).second)
        restored_awareness_malformed_ = true;
    }
  }
  /// R19 Awareness list: an object or character that leaves the world leaves the awareness list.
  void forget(std::uint32_t serial, const std::string& id, const Emitter& emit);
  /// What a look at a perceived object or character aims at (R27: a character's eyes),
  /// written into `target` (its strings' buffers kept).
  static void aimAt(const ObjectState& perceived, const WorldView& view, Target& target);
  static Target targetOf(const ObjectState& perceived, const WorldView& view) {
    Target target;
    aimAt(perceived, view, target);
    return target;
  }
  void fillFrame(const WorldView& view, Frame& frame) const;

  // R36-R39 (attention/tracked.cpp).
  struct TrackedState {
    Tracking tracking;
    bool has_pose = false;
    TrackedPose pose;           // the last, normalised (its character id cleared)
    bool fresh = false;         // arrived since the last tick
    bool eyes_live = false;     // R38: samples within tracking_timeout_s
    double last_sample_t = 0;   // R38: the tick time the last eye sample applied at
    double returned_t = 0;      // R38: when the samples last came back (the handover's start)
    bool handing_back = false;  // R38, RAW: the frames' eyes are still on their way to the samples
    EyeAngles shown_left, shown_right;  // the last frame's eyes
    FixationFilter filter;              // R39
  };
  /// R38, R39, at the start of a tick: the samples' liveness, the fixations and their looks.
  void trackEyes(const WorldView& view, const Emitter& emit);
  bool eyesLive() const { return tracked_ && tracked_->eyes_live; }
  /// R39: the current fixation's target: what the person looks at (an object on the awareness
  /// list or a character, within kFixationSnapDeg) or the point the eyes converge on.
  Target fixationTarget(const WorldView& view) const;
  /// R39: the point the current fixation's rays converge on (or far along its direction).
  Vec3 fixationPoint() const;
  /// R36-R38: a tracked character's frame: the head's roll, where its eyes come from and, with
  /// RAW privacy, the samples' eyes (blended over handover_s as they return) and lids.
  void finishTrackedFrame(const WorldView& view, Frame& frame);
  void showSampledEyes(const WorldView& view, Frame& frame);
  /// R37 Head-only headset eyes: the eyes reach `point` inside the tracked head (less
  /// eye_margin_deg).
  bool eyesReach(const Vec3& point) const;
  /// R37: a direction given relative to the tracked head, as a kLocal target (the body's frame).
  Vec3 headToBodyLocal(const Vec3& head_dir) const;
  double fixationalSpreadDeg(const WorldView& view) const;

  std::string id_;
  std::shared_ptr<const Profile> profile_;  // shared by the characters whose profiles are equal
  std::vector<LookRule> look_rules_;        // R30, R32: effectiveLookRules(profile_)
  BodyPose body_;
  double interest_ = 0.5;                                // R27 Characters perceive characters
  std::vector<std::pair<std::string, double>> tags_;     // R27 Characters perceive characters
  std::uint32_t person_serial_ = WorldView::kPersonBit;  // R27 Characters perceive characters
  Rng rng_;
  GazeMotor motor_;
  EyeLids lids_;                  // R20 Blinks and lids, its own random stream
  FixationalMovements fixation_;  // R21 Fixational movements, its own random stream

  Retained<Look> look_;  // the last look's strings kept for the next (no allocation a look)
  std::uint64_t look_seq_ = 0;
  std::optional<Request> pending_immediate_;    // accepted, processed at the next step (R2)
  Source pending_source_ = Source::kImmediate;  // kPeripheral for captures (R18 Time to contact)
  std::string lock_holder_, lock_requester_;    // R3 Immediate lock: empty when the channel is free
  int lock_priority_ = 0;                       // R31 Request priorities: the holder's priority
  MonitorTable monitors_;                       // R4 Monitor scheduling: in order of submission
  std::vector<AwareEntry> awareness_;           // R19 Awareness list: in order of joining
  // serial -> awareness_ index << 1, | kCaptured once a controller took the object up (R18;
  // only what is on the list can have been), so perception asks both in one probe.
  static constexpr std::uint32_t kCaptured = 1;
  SerialMap aware_index_;
  // A restored state listed an object twice, or captured one not on the list (restoredError).
  bool restored_awareness_malformed_ = false;
  // The ids a restored state gave its awareness list, checked against the serials by
  // restoredError, then dropped.
  std::vector<std::string> restored_aware_ids_;
  std::vector<Controller> controllers_;
  // Numbers the controllers' request ids, "CONTROLLER:OBJECT:monitor|immediate:N".
  std::uint64_t peripheral_requests_ = 0;
  int head_holds_ = 0;                     // R33: keep-head-still periods under way
  SerialMap reacted_;                      // R34: objects that started a react action
  std::vector<Reaction> reactions_;        // R34 Reactive actions: this tick's, for the world
  std::vector<std::uint32_t> candidates_;  // scratch: this tick's perceived objects
  // Scratch: requests that ended (removed monitors, processed immediates), kept with their
  // strings' buffers for the controllers' next requests.
  SpareValues<Request, 2> spare_requests_;
  Request undirected_request_;              // scratch: R6-R8's next look, its buffers kept
  SlotPool<CollisionCourse> course_slots_;  // scratch: the last frame's collision courses
  ThreatLane threat_lane_;
  std::unique_ptr<TrackedState> tracked_;  // R36-R39: null for the model's characters
  double threat_radius_m_ = 0.0;           // this tick's threat lane, around the eyes
  // A cache of bodyForward(body_) for forwardDistance, valid while the heading is this.
  mutable double forward_heading_deg_ = std::numeric_limits<double>::quiet_NaN();
  mutable Vec3 forward_{0.0};
};

}  // namespace gazecast
