#pragma once
// Compact frames (FRAME_ENCODING_COMPACT): each tick's frames quantised once for the whole
// world, and each stream's records written as the changes against what that stream last
// sent. The format is CompactFrames in service.proto; the field numbers here follow it.

#include "gazecast/v1/service.pb.h"

#include <absl/container/flat_hash_map.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace gazecast::service::compact {

namespace pb = ::gazecast::v1;

/// CompactFrames' integer fields 0-21, then the two lists' mask bits and a tracked head's roll
/// (R36).
enum Field : int {
  kFixationX,
  kFixationZ,
  kFixationY,
  kFocusX,
  kFocusZ,
  kFocusY,
  kLeftEyeYaw,
  kHeadYaw,
  kGazeYaw,
  kLeftEyePitch,
  kHeadPitch,
  kGazePitch,
  kRightEyeYawMinusLeft,
  kRightEyePitchMinusLeft,
  kShoulderYaw,
  kLeftLid,
  kRightLidMinusLeft,
  kLookSeq,
  kState,
  kFocusKey,
  kLookingAtKey,
  kEyeContactKey,
  kScalarFields,
  kLookedAtByBit = kScalarFields,
  kCollisionsBit,
  kHeadRollBit,  // field 22, after the lists: head.roll_deg x100 (0 for untracked heads)
};

/// One character's frame as the integers a compact stream sends.
struct Quantised {
  std::array<std::int64_t, kScalarFields> values{};
  std::int64_t head_roll = 0;              // x100, R36 (tracked heads only)
  std::vector<std::int64_t> looked_at_by;  // keys
  std::vector<std::int64_t> collisions;    // object key, ttc in ms, ...
  /// How often each list has changed, the character's own count (0: never, empty): equal
  /// counts mean equal lists, so a stream compares two numbers, not two lists.
  std::uint64_t looked_at_by_changes = 0, collisions_changes = 0;
};

/// Keys for the ids frames use, world-wide: given on first use and kept for the world's
/// life (so a stream names each id once). Used on the world's strand only.
class Keys {
 public:
  std::uint32_t keyOf(const std::string& id);
  /// The id of a key keyOf gave.
  const std::string& idOf(std::uint32_t key) const { return *ids_[key]; }
  /// Counts a change of the lists in `q` against character `key`'s last ones, and stamps
  /// `q` with its counts.
  void countListChanges(std::uint32_t key, Quantised& q);

 private:
  std::unordered_map<std::string, std::uint32_t> keys_;
  std::vector<const std::string*> ids_;  // by key, into keys_ (its nodes stay put)
  struct Lists {
    std::vector<std::int64_t> looked_at_by, collisions;
    std::uint64_t looked_at_by_changes = 0, collisions_changes = 0;
  };
  std::unordered_map<std::uint32_t, Lists> lists_;  // by character key
};

/// An awareness change (R19) by keys.
struct KeyedAwareness {
  std::int64_t tick = 0;
  std::uint32_t character = 0, object = 0;
  bool aware = false;
};

/// A tick's frames and awareness changes by keys: shared, read-only, by every compact
/// stream of the world.
struct TickFrames {
  std::vector<std::uint32_t> character_keys;  // frame i's character
  std::vector<Quantised> frames;              // in character order, as the tick's
  std::vector<KeyedAwareness> awareness;      // entry i is the tick's awareness change i
  /// (character key, entry index) of every awareness change, ascending: an area's
  /// characters' changes found without reading the others'.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> awareness_by_character;
  /// Every key this tick uses, with its id, ascending by key.
  std::vector<std::pair<std::uint32_t, std::string>> names;
  const std::string& nameOf(std::uint32_t key) const;
  /// The id of `key` if this tick uses it, else null.
  const std::string* findName(std::uint32_t key) const;
};

/// The tick's frames (WorldTick.frames) quantised, and its awareness changes, with keys
/// from `keys`. Characters get their keys first, so that records' key steps stay small.
TickFrames quantise(const pb::WorldTick& frames, const std::vector<pb::AwarenessChange>& awareness,
                    Keys& keys);

/// One stream's memory of what it sent, so that each record carries only the changes.
class StreamEncoder {
 public:
  /// Writes into `out` the records of `tick`'s frames `indices` (ascending), names the keys
  /// the stream has not used yet, and lists in `gone` the characters it sent before that
  /// are neither here nor in `kept` (still watched, held back this time).
  void encode(const TickFrames& tick, std::span<const std::uint32_t> indices,
              std::span<const std::uint32_t> kept, pb::CompactFrames* out);
  /// An upper bound of what frame `index`'s record would add to the next message (a byte
  /// budget's estimate; nothing changes).
  std::size_t recordBytes(const TickFrames& tick, std::uint32_t index) const;
  /// Every frame of the tick, none held back.
  void encodeAll(const TickFrames& tick, pb::CompactFrames* out);
  /// Queues the tick's awareness change `i` in `out` (the next message), with the tick it
  /// happened at in place of its age: agesAt makes it one.
  void queueAwareness(const TickFrames& tick, std::size_t i, pb::CompactFrames* out);
  /// Names in `out` every key `other` has named and this stream has not (ids from `keys`).
  void nameAsIn(const StreamEncoder& other, const Keys& keys, pb::CompactFrames* out);
  /// The queued awareness changes' ticks as their ages at `message_tick`.
  static void agesAt(std::int64_t message_tick, pb::CompactFrames* out);

 private:
  /// What the stream last sent of a character: its values, and its lists' change counts
  /// (enough to tell whether they changed since).
  struct Sent {
    std::array<std::int64_t, kScalarFields> values{};
    std::int64_t head_roll = 0;
    std::uint64_t looked_at_by_changes = 0, collisions_changes = 0;
    std::uint64_t epoch = 0;  // the encode that last saw the character
  };
  void name(const TickFrames& tick, std::int64_t key_plus_one, pb::CompactFrames* out);
  void name(const TickFrames& tick, std::uint32_t key, pb::CompactFrames* out);
  void record(const TickFrames& tick, std::uint32_t index, std::int64_t& last_key,
              pb::CompactFrames* out);

  std::vector<bool> named_;                        // by key: already in an earlier message's `ids`
  absl::flat_hash_map<std::uint32_t, Sent> sent_;  // by character key
  std::uint64_t epoch_ = 0;
  std::vector<std::uint32_t> all_;  // scratch of encodeAll
};

}  // namespace gazecast::service::compact
