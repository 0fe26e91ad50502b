#pragma once
/// The attention world: objects, characters and their attention managers, advanced in fixed
/// ticks. Pure and deterministic: no clock, no threads, no I/O, no global state. The same
/// definition, seed and sequence of calls give the same StepResults, bit for bit.

#include "gazecast/controllers.hpp"
#include "gazecast/profile.hpp"
#include "gazecast/types.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gazecast {

/// How spatial queries find objects: a uniform grid (the default), or by testing every
/// object (the reference implementation, for tests and benchmarks). Both give identical
/// results.
enum class SpatialIndexKind : std::uint8_t { kGrid, kBruteForce };

struct WorldDef {
  std::uint64_t seed = 1;  ///< world seed; each character's generator mixes it with its id
  double tick_hz = 60.0;   ///< [Limit: 1..1000]
  SpatialIndexKind spatial_index = SpatialIndexKind::kGrid;
};

inline WorldDef defaultWorldDef() { return {}; }

struct CharacterDef {
  std::string id;  ///< unique in its world, not empty
  Profile profile;
  BodyPose body;
  std::vector<std::string> aware_of;  ///< objects known from the start (R17, R19)
  /// Peripheral controllers (R17); empty optional: the walking task's interest, moving, path.
  std::optional<std::vector<ControllerSpec>> controllers;
};

/// The answer to a submission (R3, R9): exactly one of these, at once.
struct SubmitOutcome {
  EventKind kind = EventKind::kAccepted;  ///< kAccepted, kLockBusy or kRejected
  Reason reason = Reason::kNone;          ///< on kRejected
  std::string holder;                     ///< on kLockBusy: request id holding the lock
  std::string holder_requester;           ///< on kLockBusy: its requester
};

/// What a Purge removes (R5): one request, all monitors of a requester or of a target.
struct PurgeFilter {
  enum class By { kRequest, kRequester, kTarget } by = By::kRequest;
  std::string name;    ///< request id or requester, for kRequest / kRequester
  Target target;       ///< for kTarget
  std::string purger;  ///< who asked, told of an unknown request id (may be empty)
};

/// A malformed call (bad id, NaN, out of range): a message that says what and where.
/// The world is unchanged when one is returned.
using Error = std::optional<std::string>;

class World {
 public:
  explicit World(WorldDef def = defaultWorldDef());
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const WorldDef& def() const;
  /// The tick the next step() computes.
  std::int64_t nextTick() const;
  double tickSeconds() const;

  /// The checks upsertObject and setBody make, without changing anything: a snapshot can
  /// be checked whole before any of it applies.
  static Error checkObject(const ObjectState& object);
  static Error checkBody(const BodyPose& body, const std::string& character);

  // Objects (world snapshot). An upsert replaces the whole state of an existing id.
  Error upsertObject(const ObjectState& object);
  /// Removes an object: monitors on it go (R5 OBJECT_REMOVED), awareness lists drop it (R19).
  bool removeObject(const std::string& id);
  const ObjectState* findObject(const std::string& id) const;
  /// Every object id, in the order the objects were added.
  std::vector<std::string> objectIds() const;
  std::size_t objectCount() const;

  // Characters.
  Error addCharacter(const CharacterDef& def);
  Error setBody(const std::string& character, const BodyPose& body);
  Error setProfile(const std::string& character, const Profile& profile);
  /// Removes a character; its live requests get CANCELLED (reason CHARACTER_REMOVED).
  bool removeCharacter(const std::string& character);
  /// R17: replaces a character's peripheral controllers (at any time).
  Error setControllers(const std::string& character,
                       const std::vector<ControllerSpec>& controllers);
  /// R17: adds one controller (an error if one of that name is there already).
  Error addController(const std::string& character, const ControllerSpec& controller);
  /// R17: removes the controller of that name ("moving", "tag:ball", ...).
  Error removeController(const std::string& character, const std::string& name);
  /// The character's controllers, in the order they scan.
  std::vector<ControllerSpec> controllers(const std::string& character) const;
  std::size_t characterCount() const;
  const BodyPose* findBody(const std::string& character) const;
  const Profile* findProfile(const std::string& character) const;
  /// Every character id, in the order the characters were added (the order of frames).
  std::vector<std::string> characterIds() const;
  /// The character's awareness list (R19), in the order objects joined it.
  std::vector<std::string> awareness(const std::string& character) const;

  // Requests (R2-R5). Events of a submission are stamped with nextTick() and returned by the
  // next step(). An Error means the call was malformed and nothing happened.
  std::variant<SubmitOutcome, std::string> submitImmediate(const std::string& character,
                                                           const Request& request);
  std::variant<SubmitOutcome, std::string> submitMonitor(const std::string& character,
                                                         const Request& request);
  /// Returns how many monitors were removed, or an error for a malformed call.
  std::variant<int, std::string> purge(const std::string& character, const PurgeFilter& filter);

  /// Computes tick nextTick() (tick 0 is the initial state) and returns its events,
  /// awareness changes and one frame per character; then moves objects and bodies by their
  /// velocities to the next tick (dead reckoning), so state set between steps is the state
  /// of the tick computed next, and findObject/findBody between steps show that state.
  const StepResult& step();

  /// Ends the world: every live request gets CANCELLED with the reason (SHUTDOWN, or
  /// WORLD_DELETED), stamped with the last computed tick. Returns those events; the world
  /// stays usable.
  std::vector<Event> cancelAll(Reason reason = Reason::kShutdown);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gazecast
