#pragma once
// TickFanout: a world's watchers. It hears the host's ticks on the world's strand, converts
// each once (tick_wire) with the frames every watched set needs, and hands the shared tick
// to every watcher; when the world ends, it sends the closing events and ends every watcher.
// A tick's watchers are served on the server's step threads when it has them (--threads):
// each watcher's message is chosen, encoded and written independently of the others', and
// the strand waits for them all, so a watcher still gets its ticks one at a time, in order.
// Watchers whose requesters have events in the tick go first: a client waiting for its
// Immediate's answer does not wait behind a thousand others' frames.

#include "tick_wire.hpp"
#include "watch_area.hpp"
#include "world_host.hpp"

#include <grpcpp/support/status.h>

#include <memory>
#include <string>
#include <vector>

namespace gazecast::service {

/// The fan-out's side of a Watch stream. Called on the world's strand, except deliver:
/// different sinks' may run at once on the step threads while the strand waits for them.
class WatchSink {
 public:
  virtual ~WatchSink() = default;
  /// The characters it watches (empty: all).
  virtual const CharacterSet& characters() const = 0;
  /// Whether it sends compact frames (which need each tick's frames quantised).
  virtual bool compact() const = 0;
  /// Whether it chooses frames by area or budget (which needs keys, positions, and for
  /// full frames each frame's bytes).
  virtual bool selective() const = 0;
  /// Names it to UpdateWatch.
  virtual const std::string& watchId() const = 0;
  /// UpdateWatch: the new area (none: every watched character) and, when given, budget.
  virtual void update(std::optional<AreaOfInterest> area, std::optional<double> budget) = 0;
  /// Whether `tick` has events for its requesters (an Immediate's STARTED, say): such a
  /// watcher is served before the others.
  virtual bool awaits(const TickData& tick) const = 0;
  virtual void deliver(const TickPtr& tick) = 0;
  /// The world is going away (deleted, shutdown): send what is queued, then this status.
  virtual void end(grpc::Status status) = 0;
};

class TickFanout final : public TickListener {
 public:
  /// `runner`: the threads a tick's watchers are served on (null: the strand alone).
  TickFanout(Strand strand, std::string world_id, std::size_t max_watchers,
             std::shared_ptr<Metrics> metrics, std::shared_ptr<TaskRunner> runner = {});

  // On the strand only.
  void onTick(const StepResult& result) override;
  void onClose(const StepResult& last, Reason reason) override;
  /// Adds a watcher, which first gets the last tick, if any, as the current state; else
  /// why not (UNAVAILABLE once closed, RESOURCE_EXHAUSTED at the watcher limit).
  grpc::Status addWatcher(const std::shared_ptr<WatchSink>& sink);
  void removeWatcher(const WatchSink* sink);
  /// The watcher of that watch id, or null.
  WatchSink* findWatcher(const std::string& watch_id) const;
  std::size_t watcherCount() const;

 private:
  Strand strand_;
  std::string world_id_;
  std::size_t max_watchers_;
  std::shared_ptr<Metrics> metrics_;
  std::shared_ptr<TaskRunner> runner_;
  bool closed_ = false;
  TickPtr last_tick_;
  std::vector<std::shared_ptr<WatchSink>> watchers_;
  std::vector<const CharacterSet*> watched_sets_;  // scratch of onTick, kept for its capacity
  std::vector<WatchSink*> later_;                  // scratch of deliverToAll
  compact::Keys keys_;                             // the compact streams' keys for ids
  /// Delivers `tick` to every watcher, on the runner's threads when there are enough.
  void deliverToAll(const TickPtr& tick);
  /// What the ticks must hold for `sink`: keys for compact or choosing streams, each
  /// frame's bytes for full ones that choose.
  TickNeeds needsOf(const WatchSink& sink) {
    return {sink.compact() || sink.selective() ? &keys_ : nullptr,
            !sink.compact() && sink.selective()};
  }
};

}  // namespace gazecast::service
