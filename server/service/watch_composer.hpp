#pragma once
// What a watcher is sent, decided in one place. WatchSettings is a Watch request checked
// (the same parse serves UpdateWatch's changes); WatchComposer turns the ticks a watcher
// hears into its messages: the frames its set, area and budget choose, compact or full,
// with the events, awareness changes and contacts queued since its last message. Pure: no
// gRPC calls, no locks; the caller serialises the calls (a stream's mutex, or the fan-out
// for a view that many watchers share).

#include "frame_selector.hpp"
#include "tick_wire.hpp"

#include <grpcpp/support/status.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

namespace gazecast::service {

/// How far a watcher may fall behind (the server's, for every watcher).
struct WatchLimits {
  /// Entries (events, awareness changes, contacts) held for a watcher beyond which it is
  /// ended if its client has taken no message for `stall_s` (it stopped reading), or in
  /// any case at kHardFactor times this many (memory).
  std::size_t max_backlog = 10000;
  double stall_s = 10.0;
  static constexpr std::size_t kHardFactor = 16;
};

/// A Watch request, checked: what a watcher asked for.
struct WatchSettings {
  CharacterSet characters;  ///< empty: every character
  bool compact = false;
  bool omit_awareness = false;
  std::set<std::string> requesters;  ///< whose request events it is sent
  double rate_hz = 0.0;              ///< 0: every tick
  std::optional<AreaOfInterest> area;
  double max_bytes_per_s = 0.0;  ///< 0: no budget

  /// An UpdateWatch: the new area (none: every watched character), and the budget when set.
  struct Change {
    std::optional<AreaOfInterest> area;
    std::optional<double> max_bytes_per_s;
  };

  /// The request checked, or INVALID_ARGUMENT naming the field. Whether its characters and
  /// the area's centre exist is the world's to say (on its strand).
  static std::variant<WatchSettings, grpc::Status> parse(const pb::WatchRequest& request);
  static std::variant<Change, grpc::Status> parse(const pb::UpdateWatchRequest& request);
  void apply(const Change& change);

  /// Ticks between messages at the world's `tick_hz`.
  std::int64_t ticksPerMessage(double tick_hz) const;
  /// Whether frames are chosen (by area or budget) rather than all watched ones sent.
  bool selective() const { return area.has_value() || max_bytes_per_s > 0.0; }
  bool watches(const std::string& character) const {
    return characters.empty() || characters.contains(character);
  }
  /// Whether `tick` has events for its requesters (an Immediate's STARTED, say).
  bool awaits(const TickData& tick) const;
};

class WatchComposer {
 public:
  WatchComposer(WatchSettings settings, double tick_hz);

  const WatchSettings& settings() const { return settings_; }
  void update(const WatchSettings::Change& change);

  /// Takes what `tick` brings for this watcher (its requesters' events, its awareness
  /// changes and contacts) for the next message; returns how many entries it held from
  /// earlier ticks, unsent (the backlog).
  std::size_t hear(const TickData& tick);
  /// Whether the watcher's rate makes a message due at `tick` (never twice for one tick).
  bool due(const TickData& tick) const;
  /// Whether entries are waiting to go.
  bool pending() const { return batch_.count > 0; }
  std::int64_t lastSentTick() const { return last_sent_tick_; }

  /// The message at `tick`: its frames, every pending entry. None when nothing can go
  /// (no frame due or within the budget, no entries) unless `flush` (a stream ending).
  /// The first message is the initial state and names the watch (`watch_id`).
  std::optional<WireMessage> compose(const TickData& tick, const std::string& watch_id,
                                     bool flush = false);
  /// What the last message carried: its character frames, and the ticks it skipped.
  std::size_t lastFrames() const { return last_frames_; }
  std::uint32_t lastSkipped() const { return last_skipped_; }

  /// A compact stream's keys named by `other` and not by this one, named in the next
  /// message (ids from `keys`): after that, this composer's client knows every id that
  /// `other`'s does, so it can take `other`'s messages (see TickFanout's views).
  void nameAsIn(const WatchComposer& other, const compact::Keys& keys);

 private:
  void queueAwareness(const TickData& tick);
  /// The tick's awareness changes that are this watcher's, by index in order.
  const std::vector<std::uint32_t>& awarenessOf(const TickData& tick);
  /// Whether `character` was in the area at the last message (R28: its contacts go).
  bool inArea(const TickData& tick, const std::string& character) const;
  /// The watched characters' frame indices in `tick` (all: null).
  const std::vector<std::uint32_t>* watched(const TickData& tick);
  /// By area and budget: the frames of the next message into choice_; false: none.
  bool choose(const TickData& tick);
  /// The tick's compact records into compact_ (the chosen ones, or every watched
  /// character's); returns how many.
  std::size_t encodeCompact(const TickData& tick, bool chosen);

  WatchSettings settings_;
  std::int64_t ticks_per_message_;
  WireBatch batch_;  // entries not yet sent (R28: contacts too)
  std::int64_t last_sent_tick_ = -1;
  compact::StreamEncoder encoder_;
  pb::CompactFrames compact_;  // the next message's compact part: ids, awareness queued
  FrameSelector selector_;
  FrameSelector::Choice choice_;
  std::vector<std::uint32_t> area_members_;                 // keys, ascending
  std::vector<std::uint32_t> indices_, awareness_indices_;  // scratch
  std::size_t last_frames_ = 0;
  std::uint32_t last_skipped_ = 0;
};

}  // namespace gazecast::service
