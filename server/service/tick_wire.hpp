#pragma once
// The tick on the wire: each tick converted once into a TickData shared (read-only) by
// every watcher, and a Watch message assembled from its shared bytes without copying them.

#include "compact_frames.hpp"
#include "gazecast/task_runner.hpp"
#include "gazecast/v1/service.pb.h"
#include "gazecast/world.hpp"
#include "ground_grid.hpp"

#include <google/protobuf/arena.h>
#include <grpcpp/support/byte_buffer.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace gazecast::service {

namespace pb = ::gazecast::v1;

/// A set of watched characters; empty means all of them.
using CharacterSet = std::set<std::string>;

/// Repeated WorldTick entries (events, awareness changes or contacts) as they stand on the
/// wire, each with its tag and length, one after another: serialised once per tick, so a
/// watcher's message copies the bytes of the entries it takes instead of the messages.
struct WireItems {
  std::string wire;
  std::vector<std::uint32_t> ends;  // entry i is wire[i ? ends[i - 1] : 0, ends[i])
  std::size_t size() const { return ends.size(); }
  std::size_t sizeOf(std::size_t i) const { return ends[i] - (i == 0 ? 0 : ends[i - 1]); }
  void appendTo(std::string& out, std::size_t i) const {
    const std::uint32_t begin = i == 0 ? 0 : ends[i - 1];
    out.append(wire, begin, ends[i] - begin);
  }
};

/// What one watcher's next message carries besides frames: WorldTick's awareness, events and
/// contacts entries (field bytes, in that order on the wire), gathered over the ticks since
/// its last message.
struct WireBatch {
  std::string awareness, events, contacts;
  std::size_t count = 0;  // entries held, for the backlog limit
  void clear() {
    awareness.clear();
    events.clear();
    contacts.clear();
    count = 0;
  }
};

/// What one tick produced, converted once. Immutable once built: every subset of frames a
/// watcher needs is serialised when the tick is built (on the world's strand), never later.
struct TickData {
  TickData();
  TickData(const TickData& other);  ///< a copy on an arena of its own
  TickData& operator=(const TickData&) = delete;

  std::int64_t tick = 0;
  double t_s = 0.0;
  /// When the tick was converted, right after its step: when its events were decided.
  std::chrono::steady_clock::time_point decided_at = std::chrono::steady_clock::now();
  /// Holds `frames`: a few large blocks a tick instead of some ten allocations a frame.
  std::unique_ptr<google::protobuf::Arena> arena;
  /// Every character's frame, in character order (only WorldTick.frames is set).
  pb::WorldTick* frames;
  /// Frames on the wire (WorldTick field `frames`, repeated), by watched set; the empty
  /// set holds every character's.
  struct Frames {
    std::shared_ptr<const std::string> wire;
    std::size_t count = 0;
  };
  std::map<CharacterSet, Frames> frames_by_set;
  /// The frames quantised for compact streams and areas of interest (null while none
  /// watches).
  std::shared_ptr<const compact::TickFrames> quantised;
  /// Each frame as a WorldTick `frames` entry, for full streams that choose frames by area
  /// or budget (empty while none watches).
  WireItems frame_entries;
  /// Where each frame's character stands (Frame::body_position), in frame order.
  std::vector<Vec3> positions;
  /// The positions bucketed for areas of interest (with `quantised`, else null).
  std::shared_ptr<const GroundGrid> ground;
  std::vector<pb::RequestEvent> events;
  std::vector<pb::AwarenessChange> awareness;
  std::vector<pb::ContactChange> contacts;  // R28
  /// The same three, serialised (entry i of each is the i-th above).
  WireItems events_wire, awareness_wire, contacts_wire;
  void serialiseEntries();

  /// The serialised frames of `characters` (serialised now when the set is new to this
  /// tick, which only a caller building a copy should need).
  Frames framesOf(const CharacterSet& characters) const;
};
using TickPtr = std::shared_ptr<const TickData>;

/// What the watchers of a tick need besides their sets' frames.
struct TickNeeds {
  compact::Keys* keys = nullptr;  ///< quantise with these (compact or choosing streams)
  bool frame_entries = false;     ///< full streams choosing frames by area or budget
};

/// One tick, with the frames of every set in `sets` serialised (each distinct set once;
/// framesOf makes any other on demand), and what `needs` asks for; on `runner`'s threads
/// when it has two.
TickPtr encodeTick(const StepResult& result, const std::vector<const CharacterSet*>& sets,
                   TickNeeds needs = {}, TaskRunner* runner = nullptr);
/// `tick` with the frames of `characters` serialised too (a watcher joining with a new set).
TickPtr withFrames(const TickPtr& tick, const CharacterSet& characters);
/// `tick` with what `needs` asks for too (a watcher joining).
TickPtr withNeeds(const TickPtr& tick, TickNeeds needs);
/// The last message of a closing world: the last tick's frames (if any) with the events and
/// awareness changes World::end returned, at its tick (quantised with `keys` when the last
/// tick was).
TickPtr closingTick(const TickPtr& last, const StepResult& end, compact::Keys& keys);

/// The whole tick as a Step reply carries it.
void toProto(const StepResult& result, pb::WorldTick* out);

/// One Watch message, serialised: a WatchResponse in three parts, the middle one the tick's
/// shared frame bytes (never copied: gRPC sends them from the tick).
struct WireMessage {
  std::string head;
  std::shared_ptr<const std::string> frames;
  std::string tail;
  std::size_t size() const { return head.size() + frames->size() + tail.size(); }
};
/// The message as gRPC sends it. Copies of the buffer share its slices (reference-counted),
/// so watchers of one view are written the same bytes without a copy each.
grpc::ByteBuffer toByteBuffer(const WireMessage& message);

/// WatchResponse { tick = WorldTick { frames, tick, t_s, awareness, events, contacts },
/// skipped_ticks, initial_state, compact, watch_id }, with `frames` the shared bytes (none
/// for a compact stream, whose frames are `compact`, emptied) and the rest of the tick from
/// `batch`.
WireMessage watchMessage(const TickData& tick, const TickData::Frames& frames,
                         const WireBatch& batch, std::uint32_t skipped_ticks, bool initial_state,
                         pb::CompactFrames* compact = nullptr, const std::string& watch_id = "");

}  // namespace gazecast::service
