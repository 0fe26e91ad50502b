// TickFanout: every watcher gets every tick once, in order (on the step threads when there
// are many of them, on the strand when few), and the watchers a tick has events for first.

#include "tick_fanout.hpp"
#include "task_pool.hpp"

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>

#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace gazecast::service {
namespace {

// Records the ticks it is given, and in what order across sinks.
class RecordingSink final : public WatchSink {
 public:
  /// Without a requester: an area watcher (it awaits nothing and shares no view).
  RecordingSink(std::string requester, std::mutex& mutex, std::vector<const WatchSink*>& order)
      : requester_(std::move(requester)), mutex_(mutex), order_(order) {
    if (requester_.empty()) {
      settings_.area = AreaOfInterest{Vec3{0.0, 0.0, 0.0}, "", 10.0, 5, 0.0};
    } else {
      settings_.requesters = {requester_};
    }
  }
  const WatchSettings& settings() const override { return settings_; }
  const std::string& watchId() const override { return requester_; }
  void deliver(const TickPtr& tick) override {
    std::lock_guard lock(mutex_);
    ticks.push_back(tick->tick);
    threads[std::this_thread::get_id()] += 1;
    if (world_strand != nullptr) on_world_strand += world_strand->running_in_this_thread();
    order_.push_back(this);
  }
  bool deliverAndJoin(const TickPtr& tick, const WatchComposer*, const compact::Keys&,
                      std::optional<WatchComposer>*) override {
    deliver(tick);
    return false;  // on its own throughout
  }
  void update(const WatchSettings::Change&) override {}
  bool lagging() const override { return false; }
  void detach(const WatchComposer&) override {}
  void send(const grpc::ByteBuffer&, std::size_t, std::uint32_t,
            std::optional<std::chrono::steady_clock::time_point>) override {}
  void end(grpc::Status) override {}

  std::vector<std::int64_t> ticks;
  std::map<std::thread::id, int> threads;
  const Strand* world_strand = nullptr;  // when set: how many ticks were served on it
  int on_world_strand = 0;

 private:
  WatchSettings settings_;
  const std::string requester_;
  std::mutex& mutex_;
  std::vector<const WatchSink*>& order_;
};

StepResult tickWithEventFor(std::int64_t tick, const std::string& requester) {
  StepResult r;
  r.tick = tick;
  r.t = static_cast<double>(tick) / 60.0;
  Frame f;
  f.tick = tick;
  f.character = "ann";
  r.frames.push_back(f);
  Event e;
  e.tick = tick;
  e.character = "ann";
  e.request = "i" + std::to_string(tick);
  e.requester = requester;
  r.events.push_back(e);
  return r;
}

// A world's strand and fan-out (its runner two threads), and sinks recording into one log.
class TickFanoutTest : public testing::Test {
 protected:
  std::shared_ptr<RecordingSink> sink(const std::string& requester) {
    return std::make_shared<RecordingSink>(requester, mutex, order);
  }
  boost::asio::io_context io;
  const Strand strand = boost::asio::make_strand(io);
  TickFanout fanout{strand, "w", 1000, std::make_shared<Metrics>(), std::make_shared<TaskPool>(2)};
  std::mutex mutex;
  std::vector<const WatchSink*> order;  // the sinks served, in order
};

TEST_F(TickFanoutTest, ManyWatchersEachGetEveryTickOnceTheAwaitedFirst) {
  std::vector<std::shared_ptr<RecordingSink>> sinks;
  for (int i = 0; i < 200; ++i) sinks.push_back(sink("requester-" + std::to_string(i)));
  constexpr int kTicks = 30;
  boost::asio::post(strand, [&] {
    for (const auto& s : sinks) ASSERT_TRUE(fanout.addWatcher(s).ok());
    for (int tick = 1; tick <= kTicks; ++tick) {
      // Tick t has an event for watcher (7 t) mod 200, somewhere in the list.
      order.clear();
      const auto& awaited = sinks[static_cast<std::size_t>(7 * tick % 200)];
      fanout.onTick(tickWithEventFor(tick, awaited->watchId()));
      ASSERT_EQ(order.size(), sinks.size()) << "tick " << tick;
      EXPECT_EQ(order.front(), awaited.get()) << "tick " << tick;
    }
  });
  io.run();
  std::vector<std::int64_t> every_tick;
  for (int tick = 1; tick <= kTicks; ++tick) every_tick.push_back(tick);
  for (const auto& s : sinks) EXPECT_EQ(s->ticks, every_tick);
}

TEST_F(TickFanoutTest, FewWatchersAreServedOnTheStrand) {
  std::vector<std::shared_ptr<RecordingSink>> sinks;
  for (int i = 0; i < 5; ++i) sinks.push_back(sink("r" + std::to_string(i)));
  std::thread::id strand_thread;
  boost::asio::post(strand, [&] {
    strand_thread = std::this_thread::get_id();
    for (const auto& s : sinks) ASSERT_TRUE(fanout.addWatcher(s).ok());
    fanout.onTick(tickWithEventFor(1, "r3"));
    EXPECT_EQ(order.front(), sinks[3].get());
  });
  io.run();
  for (const auto& s : sinks) {
    EXPECT_EQ(s->ticks, std::vector<std::int64_t>{1});
    EXPECT_EQ(s->threads.size(), 1u);
    EXPECT_TRUE(s->threads.contains(strand_thread));
  }
}

// Watchers that await nothing and share nothing (an area, no requesters) are served off
// the world's strand, every tick once and in order, while the strand goes on; those with
// requesters are served on it, as the tick runs.
TEST_F(TickFanoutTest, AreaWatchersWithoutRequestersAreServedOffTheStrandInTickOrder) {
  std::vector<std::shared_ptr<RecordingSink>> areas, requesters;
  for (int i = 0; i < 60; ++i) areas.push_back(sink(""));
  for (int i = 0; i < 3; ++i) requesters.push_back(sink("r" + std::to_string(i)));
  for (auto* group : {&areas, &requesters}) {
    for (const auto& s : *group) s->world_strand = &strand;
  }
  constexpr int kTicks = 30;
  boost::asio::post(strand, [&] {
    for (auto* group : {&areas, &requesters}) {
      for (const auto& s : *group) ASSERT_TRUE(fanout.addWatcher(s).ok());
    }
    for (int tick = 1; tick <= kTicks; ++tick) {
      fanout.onTick(tickWithEventFor(tick, "r1"));
      std::lock_guard lock(mutex);
      for (const auto& s : requesters) EXPECT_EQ(s->ticks.back(), tick);  // served as it ran
    }
  });
  std::thread second([&] { io.run(); });  // the off-strand work may run beside the strand
  io.run();
  second.join();
  std::vector<std::int64_t> every_tick;
  for (int tick = 1; tick <= kTicks; ++tick) every_tick.push_back(tick);
  for (const auto& s : areas) {
    EXPECT_EQ(s->ticks, every_tick);
    EXPECT_EQ(s->on_world_strand, 0);
  }
  for (const auto& s : requesters) {
    EXPECT_EQ(s->ticks, every_tick);
    EXPECT_EQ(s->on_world_strand, kTicks);
  }
}

}  // namespace
}  // namespace gazecast::service
