#pragma once
/// The attention world: objects, characters and their attention managers, advanced in fixed
/// ticks. Pure and deterministic: no clock, no threads of its own (a TaskRunner may lend it
/// some), no I/O, no global state. The same definition, seed and sequence of commands give
/// the same StepResults, bit for bit, and the same stateHash(), on any number of threads.

#include "gazecast/command.hpp"
#include "gazecast/controllers.hpp"
#include "gazecast/profile.hpp"
#include "gazecast/status.hpp"
#include "gazecast/task_runner.hpp"
#include "gazecast/types.hpp"
#include "gazecast/world_def.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace gazecast {

/// FNV-1a (64 bit) of `bytes`: the checksum World::save writes, for envelopes around it.
std::uint64_t checksum64(std::string_view bytes);

class World {
 public:
  /// A def that fails checkWorldDef gets the default tick rate (60 Hz).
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

  /// Applies one command (command.hpp), whole or not at all. Events it causes are stamped
  /// with nextTick() and returned by the next step().
  CommandResult apply(const Command& command);

  /// Computes tick nextTick() (tick 0 is the initial state) and returns its events,
  /// awareness changes and one frame per character; then moves objects and bodies by their
  /// velocities to the next tick (dead reckoning), so state set between steps is the state
  /// of the tick computed next, and findObject/findBody between steps show that state.
  const StepResult& step();

  /// Lends the world threads for step(): its characters are stepped side by side on the
  /// runner (null: on the caller's thread alone). Not part of the state: save() leaves it
  /// out and a restored world has none until given one.
  void setTaskRunner(std::shared_ptr<TaskRunner> runner);

  /// Ends the world (R15: every request gets its terminal event, even when its world is
  /// deleted or the service shuts down). Returns, as one last StepResult without frames,
  /// first the events and awareness changes of commands applied since the last step (they
  /// would have come with the next one), then a CANCELLED with the reason (SHUTDOWN, or
  /// WORLD_DELETED) for every live request. It is stamped with the last computed tick, or
  /// with the next one when commands came after it, so ticks never go back. The world
  /// stays usable; its live requests are gone.
  StepResult end(Reason reason = Reason::kShutdown);

  /// A 64-bit hash of the whole simulation state (objects, bodies, profiles, controllers,
  /// awareness, requests, looks, motors, random generators, pending events): two worlds
  /// with equal hashes compute the same future from the same commands. It hashes exactly
  /// what save() writes.
  std::uint64_t stateHash() const;

  /// The whole state as bytes: a versioned header, the state, a checksum. restore() of them
  /// gives a world that computes the same future, bit for bit (checkpoints, moving a world
  /// between servers, undoing a Step whose reply would be too large).
  std::string save() const;
  /// A world from save()'s bytes, or kInvalid naming why not (not a saved world, another
  /// format version, truncated, a failed checksum, a value out of its range).
  static std::variant<World, Status> restore(std::string_view bytes);

  // Reading the state.
  const ObjectState* findObject(const std::string& id) const;
  /// Every object id, in the order the objects were added.
  std::vector<std::string> objectIds() const;
  std::size_t objectCount() const;
  std::size_t characterCount() const;
  const BodyPose* findBody(const std::string& character) const;
  const Profile* findProfile(const std::string& character) const;
  /// R36 Tracked characters: what a client tracks of the character (null: no such character), and
  /// its last tracked pose (null: none yet, or not tracked).
  const Tracking* findTracking(const std::string& character) const;
  const TrackedPose* findTrackedPose(const std::string& character) const;
  /// The character's controllers, in the order they scan.
  std::vector<ControllerSpec> controllers(const std::string& character) const;
  /// Every character id, in the order the characters were added (the order of frames).
  std::vector<std::string> characterIds() const;
  /// The character's awareness list (R19 Awareness list), in the order objects joined it.
  std::vector<std::string> awareness(const std::string& character) const;
  /// R27 Characters perceive characters: how the others perceive the character: its interest
  /// (empty: no such character) and its tags.
  std::optional<double> findInterest(const std::string& character) const;
  std::vector<std::pair<std::string, double>> tags(const std::string& character) const;
  /// R29 Conversation gaze: the conversations, in the order they started.
  struct ConversationInfo {
    std::string id;
    std::vector<std::string> members;
    std::string speaker;  ///< empty: nobody speaks
  };
  std::vector<ConversationInfo> conversations() const;
  /// R33 Action templates: the actions under way, in the order they started.
  struct ActionInfo {
    std::string character, action;
    std::string period;     ///< the period under way ("" before the first)
    std::string requester;  ///< who hears its events
  };
  std::vector<ActionInfo> actions() const;
  /// R33 Action templates: the defined actions' names, sorted, and one definition (null: not
  /// defined).
  std::vector<std::string> actionNames() const;
  const ActionTemplate* findActionTemplate(const std::string& name) const;

 private:
  friend class CommandApplier;
  using Impl = WorldImpl;
  template <typename A>
  friend void transferWorld(A& a, Impl& w);
  std::unique_ptr<Impl> impl_;
};

}  // namespace gazecast
