#pragma once
// Compact frames (FRAME_ENCODING_COMPACT): each tick's frames quantised once for the whole
// world, and each stream's records written as the changes against what that stream last
// sent. The format is CompactFrames in service.proto; the field numbers here follow it.

#include "gazecast/v1/service.pb.h"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace gazecast::service::compact {

namespace pb = ::gazecast::v1;

/// CompactFrames' integer fields 0-21, then the two lists' mask bits.
enum Field : int {
  kLeftEyeYaw,
  kLeftEyePitch,
  kHeadYaw,
  kHeadPitch,
  kGazeYaw,
  kGazePitch,
  kRightEyeYawMinusLeft,
  kRightEyePitchMinusLeft,
  kShoulderYaw,
  kFixationX,
  kFixationY,
  kFixationZ,
  kLeftLid,
  kRightLidMinusLeft,
  kFocusX,
  kFocusY,
  kFocusZ,
  kLookSeq,
  kState,
  kFocusKey,
  kLookingAtKey,
  kEyeContactKey,
  kScalarFields,
  kLookedAtByBit = kScalarFields,
  kCollisionsBit,
};

/// One character's frame as the integers a compact stream sends.
struct Quantised {
  std::array<std::int64_t, kScalarFields> values{};
  std::vector<std::int64_t> looked_at_by;  // keys
  std::vector<std::int64_t> collisions;    // object key, ttc in ms, ...
};

/// Keys for the ids frames use, world-wide: given on first use and kept for the world's
/// life (so a stream names each id once). Used on the world's strand only.
class Keys {
 public:
  std::uint32_t keyOf(const std::string& id);

 private:
  std::unordered_map<std::string, std::uint32_t> keys_;
};

/// A tick's frames, quantised: shared, read-only, by every compact stream of the world.
struct TickFrames {
  std::vector<std::uint32_t> character_keys;  // frame i's character
  std::vector<Quantised> frames;              // in character order, as the tick's
  /// Every key this tick's frames use, with its id, ascending by key.
  std::vector<std::pair<std::uint32_t, std::string>> names;
  const std::string& nameOf(std::uint32_t key) const;
};

/// The tick's frames (WorldTick.frames), quantised, with keys from `keys`.
TickFrames quantise(const pb::WorldTick& frames, Keys& keys);

/// One stream's memory of what it sent, so that each record carries only the changes.
class StreamEncoder {
 public:
  /// Writes into `out` the records of `tick`'s frames `indices` (ascending), names the keys
  /// the stream has not used yet, and lists in `gone` the characters it sent before that
  /// are neither here nor in `kept` (still watched, held back this time).
  void encode(const TickFrames& tick, std::span<const std::uint32_t> indices,
              std::span<const std::uint32_t> kept, pb::CompactFrames* out);
  /// Every frame of the tick, none held back.
  void encodeAll(const TickFrames& tick, pb::CompactFrames* out);

 private:
  struct Sent {
    Quantised frame;
    std::uint64_t epoch = 0;  // the encode that last saw the character
  };
  void name(const TickFrames& tick, std::int64_t key_plus_one, pb::CompactFrames* out);
  void name(const TickFrames& tick, std::uint32_t key, pb::CompactFrames* out);
  void record(const TickFrames& tick, std::uint32_t index, std::int64_t& last_key,
              pb::CompactFrames* out);

  std::vector<bool> named_;  // by key: already in an earlier message's `ids`
  std::unordered_map<std::uint32_t, Sent> sent_;
  std::uint64_t epoch_ = 0;
};

}  // namespace gazecast::service::compact
