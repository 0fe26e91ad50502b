#pragma once
/// Value types shared by the whole attention core: ids, targets, requests, outputs.
/// Units are in the names (metres, seconds, degrees); world frame is right-handed, +Y up;
/// a character's local frame is +Z forward, +Y up, +X to its left (docs/model.md).

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace gazecast {

using Vec3 = glm::dvec3;

/// Shape of an object: a sphere or an axis-aligned box, centred on the object's position.
struct Sphere {
  double radius_m = 0.1;  ///< [Limit: > 0]
};
struct Box {
  Vec3 half_extents_m{0.5, 0.5, 0.5};  ///< [Limit: each > 0]
};
using Shape = std::variant<Sphere, Box>;

/// One object of the world snapshot. Between snapshots it moves by its velocity.
struct ObjectState {
  std::string id;                                    ///< unique in its world, not empty
  Vec3 position_m{0.0};                              ///< centre of the shape
  Vec3 velocity_m_s{0.0};                            ///< dead reckoning velocity
  Shape shape = Sphere{};                            ///< extent, for occlusion and R11
  bool occluder = false;                             ///< blocks lines of sight (R9)
  double interest = 0.0;                             ///< [Limit: 0..1] undirected choice (R7)
  std::vector<std::pair<std::string, double>> tags;  ///< name -> value in [0,1]
};

/// Ids of characters, objects, requests and tags, and requester names: 1 to kMaxIdBytes of
/// letters, digits and . _ - : (a colon names a controller's or an action's requests,
/// "tag:ball"). A requester or purger may also be empty (no one hears of it).
inline constexpr std::size_t kMaxIdBytes = 128;
/// The characters an id may use besides letters and digits.
inline constexpr std::string_view kIdPunctuation = "._-:";
/// True for an id as defined above (not empty).
bool isId(std::string_view id);

inline constexpr double kMaxEyeHeightM = 10.0;  ///< BodyPose::eye_height_m limit
inline constexpr double kMaxIpdM = 0.2;         ///< BodyPose::ipd_m limit
/// The world's extent: every coordinate of a position, a location target or a direction is
/// within +-kMaxCoordinateM; every velocity component within +-kMaxSpeedMS; every radius
/// and half extent at most kMaxSizeM. So the model's arithmetic stays finite and exact
/// enough (doubles keep 0.1 nm at 1,000 km), whatever a client sends.
inline constexpr double kMaxCoordinateM = 1e6;
inline constexpr double kMaxSpeedMS = 1e4;
inline constexpr double kMaxSizeM = 1e4;

/// A character's body pose, owned by the client (the core never steers the body).
struct BodyPose {
  Vec3 position_m{0.0};        ///< root, on the ground
  double heading_deg = 0.0;    ///< yaw of the body's forward (+Z) about +Y, positive to the left
  Vec3 velocity_m_s{0.0};      ///< the body moves by it between pose updates
  double eye_height_m = 1.65;  ///< [Limit: > 0, <= kMaxEyeHeightM] above the root
  double ipd_m = 0.064;        ///< [Limit: 0..kMaxIpdM] inter-pupillary distance
};

/// R39 Gaze privacy: what watchers receive of a person's tracked eyes.
enum class EyePrivacy : std::uint8_t {
  kFiltered,  ///< fixations only, made into the model's own looks (the default)
  kRaw,       ///< the samples themselves (needs the world's admin token over gRPC)
};
/// R36 Tracked characters: what of a character a client tracks (a person in a headset).
/// `eyes` needs `head`: eye directions are read inside the tracked head.
struct Tracking {
  bool head = false;
  bool eyes = false;
  EyePrivacy eye_privacy = EyePrivacy::kFiltered;
  bool tracked() const { return head; }
  bool operator==(const Tracking&) const = default;
};
/// A rotation as a unit quaternion, x y z w (glTF's, WebXR's and OpenXR's order).
struct Quat {
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
  bool operator==(const Quat&) const = default;
};
/// How far a quaternion's length may be from 1 (TrackedPose::head_orientation) and an eye
/// direction's (TrackedPose::left_eye_dir); both are normalised once accepted.
inline constexpr double kUnitTolerance = 1e-3;
/// R36 Tracked characters: one sample of a tracked head (and eyes), in world coordinates.
struct TrackedPose {
  std::string character;
  double t_s = 0.0;           ///< the client's clock, seconds [Limit: finite, >= 0]
  Vec3 head_position_m{0.0};  ///< the midpoint between the eyes (WebXR's viewer pose)
  Quat head_orientation;      ///< the face's: +Z forward, +Y up [Limit: unit within 1e-3]
  std::optional<Vec3> left_eye_dir, right_eye_dir;  ///< world unit vectors (eye tracking)
  std::optional<double> left_lid, right_lid;        ///< closure, 0 open to 1 shut
  bool operator==(const TrackedPose&) const = default;
};

enum class TargetKind : std::uint8_t { kObject, kLocation, kLocal, kCharacter };
/// R26 Characters as targets: where on another character a look lands.
enum class CharacterPart : std::uint8_t {
  kEyes,  ///< the midpoint between the eyes (the default)
  kHead,  ///< the centre of the head
  kBody,  ///< the chest
};

/// What a request looks at.
struct Target {
  TargetKind kind = TargetKind::kLocation;
  std::string object_id;      ///< for kObject
  Vec3 point{0.0, 0.0, 1.0};  ///< world point (kLocation) or direction in the body frame (kLocal)
  std::string character_id;   ///< for kCharacter (R26): another character of the world
  CharacterPart part = CharacterPart::kEyes;  ///< for kCharacter

  static Target object(std::string id) {
    Target t;
    t.kind = TargetKind::kObject;
    t.object_id = std::move(id);
    t.point = Vec3(0.0);
    return t;
  }
  static Target location(Vec3 p) {
    Target t;
    t.kind = TargetKind::kLocation;
    t.point = p;
    return t;
  }
  static Target local(Vec3 d) {
    Target t;
    t.kind = TargetKind::kLocal;
    t.point = d;
    return t;
  }
  static Target character(std::string id, CharacterPart part = CharacterPart::kEyes) {
    Target t;
    t.kind = TargetKind::kCharacter;
    t.point = Vec3(0.0);
    t.character_id = std::move(id);
    t.part = part;
    return t;
  }
  bool operator==(const Target&) const = default;
};

enum class Glance : std::uint8_t { kDontCare, kGlance, kGaze };

inline constexpr int kMaxMonitorTimes = 1000000;  ///< Request::max_times limit
inline constexpr int kMaxPriority = 1000;         ///< |Request::priority| limit (R31)

/// An attention request from a behavioural controller (paper: Attention Requests).
struct Request {
  std::string id;         ///< chosen by the client; unique among the character's live requests
  std::string requester;  ///< who hears every outcome of this request (R15 Request events)
  Target target;
  Glance glance = Glance::kDontCare;
  double interval_s = 2.0;       ///< monitor only: approximate time between looks [Limit: >= 0]
  double min_distance_m = 0.3;   ///< signed distance along the body's forward axis (R5, R9)
  std::optional<int> max_times;  ///< monitor only: unlimited when empty [1..kMaxMonitorTimes]
  bool keep_head_still = false;  ///< head and shoulders must not move for this look (R9)
  /// Immediate only (R31 Request priorities): a higher priority takes the lock from a lower one
  /// [Limit: -kMaxPriority..kMaxPriority]. Peripheral captures (R18 Time to contact) have 0.
  int priority = 0;
  /// The look's length, from ARRIVED, instead of R10's draw [Limit: (0, kMaxLookLengthS]].
  /// Set by conversations (R29 Conversation gaze) for their phases; clients' requests leave it
  /// absent.
  std::optional<double> length_s;
};
inline constexpr double kMaxLookLengthS = 3600.0;

/// Which channel a look came from (R1 Channel priority).
/// kTracked: R38, R39: a fixation of a person's tracked eyes.
enum class Source : std::uint8_t { kImmediate, kMonitor, kUndirected, kPeripheral, kTracked };
enum class LookClass : std::uint8_t { kGlance, kGaze };
enum class Phase : std::uint8_t { kShifting, kFixating };

/// R15 event kinds.
enum class EventKind : std::uint8_t {
  kAccepted,
  kLockBusy,
  kRejected,
  kStarted,
  kArrived,
  kEnded,
  kSkipped,
  kMonitorRemoved,
  kCancelled,
  // R33 Action templates: an action's own events, to whoever started it.
  kActionStarted,
  kPeriodStarted,
  kActionEnded,      ///< terminal: it ran to its end
  kActionCancelled,  ///< terminal: stopped, its character removed, or its world ended
};

/// Why a request was refused, skipped, removed or ended.
enum class Reason : std::uint8_t {
  kNone,
  kTooClose,           ///< R9 Request rejection: nearer than min_distance_m along the forward axis
  kOccluded,           ///< R9 Request rejection: an occluder meets the line of sight
  kHeadMustStayStill,  ///< R9 Request rejection: keep_head_still and the target needs a head turn
  kUnknownObject,      ///< R9 Request rejection: the object is not in the world
  kMaxTimes,           ///< R5 Monitor removal: looked at max_times
  kPurged,             ///< R5 Monitor removal: removed by a Purge
  kObjectRemoved,      ///< R5 Monitor removal: its object left the world
  kDuplicateId,        ///< a live request of this character already has this id
  kUnknownRequest,     ///< a Purge named a request id that is not in the monitor array
  kInterrupted,        ///< ENDED: the look was cut short by a higher-priority request
  kCharacterRemoved,   ///< CANCELLED: the character left the world
  kShutdown,           ///< CANCELLED: the world ended
  kWorldDeleted,       ///< CANCELLED: the world was deleted
  kPreempted,          ///< ENDED: a higher-priority immediate request took the lock (R31)
  kConversationEnded,  ///< ENDED, MONITOR_REMOVED: its conversation ended (R29 Conversation gaze)
  kActionEnded,        ///< MONITOR_REMOVED: its action ended (R33 Action templates)
  kActionStopped,      ///< ENDED, MONITOR_REMOVED, ACTION_CANCELLED: StopAction (R33)
};

std::string_view toString(Source);
std::string_view toString(LookClass);
std::string_view toString(Phase);
std::string_view toString(EventKind);
std::string_view toString(Reason);
std::string_view toString(TargetKind);
std::string_view toString(CharacterPart);
std::string_view toString(Glance);

/// One R15 event, addressed to the request's requester.
struct Event {
  std::int64_t tick = 0;
  double t = 0.0;
  std::string character;
  std::string request;
  std::string requester;
  EventKind kind = EventKind::kAccepted;
  Reason reason = Reason::kNone;
  std::string holder;  ///< on LOCK_BUSY: the request holding the immediate lock
  /// A REJECTED (DUPLICATE_ID) answering a second submission that reused a live request's
  /// id: it ends that submission, not the live request of the same id.
  bool duplicate = false;
  /// R33 Action templates: the action of ACTION_STARTED, PERIOD_STARTED, ACTION_ENDED and
  /// ACTION_CANCELLED
  /// (`request` is empty for them), and the period of PERIOD_STARTED.
  std::string action, period;
};

/// An object joined or left a character's awareness list (R19 Awareness list).
struct AwarenessChange {
  std::int64_t tick = 0;
  double t = 0.0;
  std::string character;
  std::string object;
  bool aware = true;
};

/// R28 Mutual gaze: two characters started or stopped holding eye contact (a before b by id).
struct ContactChange {
  std::int64_t tick = 0;
  double t = 0.0;
  std::string a, b;
  bool started = true;
};

struct EyeAngles {
  double yaw_deg = 0.0;    ///< relative to the head, positive to the character's left
  double pitch_deg = 0.0;  ///< relative to the head, positive up
};

/// An aware object whose closest approach comes within the sum of the radii of it and the
/// body inside collision_horizon_s.
struct CollisionCourse {
  std::string object;
  double ttc_s = 0.0;  ///< time until first contact, seconds
};

/// Where one character looks at one tick. Angles follow the conventions: eyes relative to
/// the head, head relative to the shoulders, shoulders relative to the body's heading.
struct Frame {
  std::int64_t tick = 0;
  double t = 0.0;
  std::string character;
  std::uint64_t look_seq = 0;  ///< increments at every new look, even at the same target
  bool has_focus = false;
  TargetKind focus_kind = TargetKind::kLocation;
  std::string focus_object;                         ///< when focus_kind is kObject
  std::string focus_character;                      ///< when focus_kind is kCharacter (R26)
  CharacterPart focus_part = CharacterPart::kEyes;  ///< when focus_kind is kCharacter
  Vec3 focus_point{0.0};                            ///< world point of the focus
  Source source = Source::kUndirected;
  LookClass look = LookClass::kGaze;
  Phase phase = Phase::kShifting;
  EyeAngles left_eye, right_eye;
  double head_yaw_deg = 0.0, head_pitch_deg = 0.0;
  /// R36 Tracked characters: a tracked head's roll about its forward axis (right-handed: positive
  /// lifts the left ear); `has_head_roll` only for tracked heads.
  bool has_head_roll = false;
  double head_roll_deg = 0.0;
  /// R38 Eye-tracking handover: for tracked eyes, whether this frame's eyes come from the
  /// samples (false: the model has them, the samples stopped).
  bool has_eye_source = false;
  bool eyes_tracked = false;
  double shoulder_yaw_deg = 0.0;
  Vec3 gaze_dir{0.0, 0.0, 1.0};  ///< world-space unit direction of the cyclopean gaze
  Vec3 fixation{0.0};            ///< world point the eyes converge on
  /// Aware objects on a collision course (R19 output for navigation), soonest first.
  std::vector<CollisionCourse> collisions;
  /// R28 Mutual gaze: the character whose body is the focus (empty: none), the one it holds eye
  /// contact with (empty: none), and the characters looking at it, in character order.
  std::string looking_at, eye_contact;
  std::vector<std::string> looked_at_by;
  /// R20 Blinks and lids: each eye's lid closure, 0 open to 1 shut; `has_lids` is false for a
  /// character without lids (the `paper` preset), whose closures stay 0.
  bool has_lids = false;
  double left_lid_closure = 0.0, right_lid_closure = 0.0;
  /// Where the body stands at this tick (not a field of the simulator's frame line: the
  /// service's areas of interest measure distances from it).
  Vec3 body_position{0.0};
};

/// Everything one World::step() produced, in a deterministic order.
struct StepResult {
  std::int64_t tick = 0;
  double t = 0.0;
  std::vector<Event> events;               ///< submissions first, then processing order
  std::vector<AwarenessChange> awareness;  ///< in order of occurrence
  std::vector<Frame> frames;               ///< one per character, in character order
  std::vector<ContactChange> contacts;     ///< R28 Mutual gaze: eye contact that began or ended
};

}  // namespace gazecast
