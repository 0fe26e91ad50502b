#pragma once
// TickFanout: a world's watchers. It hears the host's ticks on the world's strand, converts
// each once (tick_wire) with what its watchers need, and serves every watcher the tick;
// when the world ends, it sends the closing events and ends every watcher.
//
// Views: watchers whose messages would be byte-identical share them. A view is the
// watchers of one character set, encoding, rate and phase, and requesters (without an area
// or a budget, whose choices depend on each watcher's own history); its one composer makes
// each message once, and every watcher in step with it is written the same buffer
// (reference-counted slices). A watcher joins a view at a message of the view's that it
// can send at once, having named every id the view's clients know; one that falls more
// than a few messages behind leaves it, with a copy of the view's composer, and is served
// on its own (latest-wins, as before) until it can join again. So a slow reader costs only
// itself, and a thousand watchers of one view cost one encode a tick.
//
// A tick's work is shared out over the server's step threads when it has them (--threads):
// views compose, then their watchers are written, then the watchers on their own are
// served, each phase in parallel; a watcher still gets its ticks one at a time, in order.
// Views and watchers whose requesters have events in the tick go first, on the strand: a
// client waiting for its Immediate's answer does not wait behind a thousand others' frames.

#include "frame_selector.hpp"
#include "tick_wire.hpp"
#include "watch_composer.hpp"
#include "world_host.hpp"

#include <grpcpp/support/byte_buffer.h>
#include <grpcpp/support/status.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gazecast::service {

/// The fan-out's side of a Watch stream. Called on the world's strand, or on the step
/// threads during a tick (while the strand waits); never two calls on one sink at once.
class WatchSink {
 public:
  virtual ~WatchSink() = default;
  /// What it asked for, as at its start (the fan-out keeps track of updates).
  virtual const WatchSettings& settings() const = 0;
  /// Names it to UpdateWatch.
  virtual const std::string& watchId() const = 0;

  // Served on its own, by its own composer.
  /// Hears the tick, and sends its next message when it can (its rate, its pace).
  virtual void deliver(const TickPtr& tick) = 0;
  /// As deliver, and when idle and due composes its message at this tick and joins a view:
  /// `view` (which has composed this tick) is named in full first, and true returned; or
  /// without one, its composer is moved into `founder`, a new view's. False: not now.
  virtual bool deliverAndJoin(const TickPtr& tick, const WatchComposer* view,
                              const compact::Keys& keys, std::optional<WatchComposer>* founder) = 0;
  /// UpdateWatch's change, to its own composer (it is on its own by then).
  virtual void update(const WatchSettings::Change& change) = 0;

  // Served by a view.
  /// Whether it is too far behind the view's messages to take another.
  virtual bool lagging() const = 0;
  /// Leaves the view: from now on on its own, with a copy of the view's composer (which
  /// has composed the last message it was given).
  virtual void detach(const WatchComposer& view) = 0;
  /// One of the view's messages: `frames` character frames, `skipped` ticks skipped; with
  /// events its requesters await, decided at `decided`.
  virtual void send(const grpc::ByteBuffer& message, std::size_t frames, std::uint32_t skipped,
                    std::optional<std::chrono::steady_clock::time_point> decided) = 0;

  /// The world is going away (deleted, shutdown): send what is queued, then this status.
  /// Only on its own.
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
  /// UpdateWatch: the watcher of `watch_id` takes `change`; false: there is none.
  bool updateWatcher(const std::string& watch_id, const WatchSettings::Change& change);
  std::size_t watcherCount() const;

 private:
  struct View;
  struct Member {
    std::shared_ptr<WatchSink> sink;
    WatchSettings settings;  // the sink's, with its updates
    View* view = nullptr;    // null: on its own
    // Served off the world's strand, in tick order (off_strand_), for its whole life: it
    // awaits no events and joins no view (an area or a budget when it started).
    bool off_strand = false;
  };
  struct View {
    explicit View(WatchComposer c) : composer(std::move(c)) {}
    WatchComposer composer;
    std::vector<Member*> members;
    std::optional<grpc::ByteBuffer> message;  // this tick's, once composed
    std::size_t frames = 0;
    std::uint32_t skipped = 0;
    // The first tick since its last message with events its requesters await, and that of
    // this tick's message.
    std::optional<std::chrono::steady_clock::time_point> decided, sent_decided;
  };

  /// Whether `settings` can share a view at all (no area, no budget).
  static bool viewable(const WatchSettings& settings) { return !settings.selective(); }
  static bool sameView(const WatchSettings& a, const WatchSettings& b);
  /// The view `member` may join at `tick` (one that has composed it), or null.
  View* viewFor(const Member& member, const TickData& tick);
  /// Whether a watcher is sent its set's frames as they are (full, not choosing): only
  /// those sets are serialised.
  static bool readsSetFrames(const WatchSettings& settings) {
    return !settings.compact && !settings.selective();
  }
  /// `tick`, with `settings`' set's frames serialised if the watcher reads them.
  static TickPtr withFramesFor(const TickPtr& tick, const WatchSettings& settings) {
    return readsSetFrames(settings) ? withFrames(tick, settings.characters) : tick;
  }
  /// What the ticks must hold for a watcher: keys for compact or choosing streams, each
  /// frame's bytes for full ones that choose.
  TickNeeds needsOf(const WatchSettings& settings) {
    return {settings.compact || settings.selective() ? &keys_ : nullptr,
            !settings.compact && settings.selective()};
  }
  /// Lets a view's laggards go, then composes its message if one is due.
  void composeView(View& view, const TickPtr& tick);
  /// Writes a composed view's message to its members.
  void sendView(View& view);
  /// A watcher on its own: hears the tick, and joins or founds a view when it can.
  void serveAlone(Member& member, const TickPtr& tick);
  void serveAll(const TickPtr& tick);
  /// Runs `work(i)` for i in [0, count), on the runner's threads when worth it.
  static void forEach(TaskRunner* runner, std::size_t count,
                      const std::function<void(std::size_t)>& work);
  void forEach(std::size_t count, const std::function<void(std::size_t)>& work) {
    forEach(runner_.get(), count, work);
  }
  /// Serves `sinks` the tick on off_strand_, after the ticks posted before it.
  void serveOffStrand(const TickPtr& tick, std::vector<std::shared_ptr<WatchSink>> sinks);
  void detachAll();
  void dropEmptyViews();

  Strand strand_;
  // Where the watchers that await nothing and share nothing are served, one tick after the
  // other, while the world's strand goes on with its calls and its next tick.
  Strand off_strand_;
  std::string world_id_;
  std::size_t max_watchers_;
  std::shared_ptr<Metrics> metrics_;
  std::shared_ptr<TaskRunner> runner_;
  bool closed_ = false;
  TickPtr last_tick_;
  std::vector<std::unique_ptr<Member>> watchers_;
  std::vector<std::unique_ptr<View>> views_;
  std::vector<const CharacterSet*> watched_sets_;  // scratch of onTick, kept for its capacity
  // Scratch of serveAll, kept for their capacity: who is where as a tick starts.
  std::vector<View*> awaited_views_, view_work_;
  std::vector<Member*> awaited_alone_, joining_, member_work_;
  std::vector<std::pair<View*, Member*>> writes_;
  compact::Keys keys_;  // the compact streams' keys for ids
};

}  // namespace gazecast::service
