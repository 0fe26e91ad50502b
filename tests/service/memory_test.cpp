// Memory: a stalled watcher costs the server no growing memory (a heap probe).

#include "service_fixture.hpp"

#include <malloc.h>

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using grpc::StatusCode;
using testing::ServiceTest;
using testing::sphere;

std::size_t heapInUse() {
  const struct mallinfo2 info = mallinfo2();
  return info.uordblks + info.hblkhd;
}

// A watcher that stops reading costs the server no growing memory (its frames are
// latest-wins), while a watcher that keeps reading on the same world keeps getting ticks.
TEST_F(ServiceTest, SlowWatcherKeepsMemoryFlatWhileFastOneKeepsUp) {
  const std::string t = createWorld("live", pb::CLOCK_MODE_REALTIME);
  // A crowd 2 m apart with the paper's eyes: R27's perception of 199 others each would make
  // the sanitizer build's ticks too slow for the test's 480 ticks; memory is the subject.
  for (int i = 0; i < 200; ++i) {
    const Vec3 at(2.0 * (i % 20), 0.0, 2.0 * (i / 20));
    ASSERT_TRUE(
        addCharacter("live", t, testing::numbered("c", static_cast<std::size_t>(i)), "paper", at)
            .ok());
  }
  pb::WatchRequest request;
  request.set_world_id("live");
  auto slow_context = with(t);
  auto slow = stub_->Watch(slow_context.get(), request);
  pb::WatchResponse message;
  ASSERT_TRUE(slow->Read(&message));  // then never reads again

  auto fast_context = with(t);
  auto fast = stub_->Watch(fast_context.get(), request);
  do {  // the world ticks (REALTIME) while the characters join: start once all are in
    ASSERT_TRUE(fast->Read(&message));
  } while (message.tick().frames_size() < 200);
  std::int64_t last = -1, received = 0, first_tick = -1;
  std::size_t heap_mid = 0;
  while (received < 480) {
    ASSERT_TRUE(fast->Read(&message));
    ASSERT_EQ(message.tick().frames_size(), 200);
    if (first_tick < 0) first_tick = message.tick().tick();
    EXPECT_GT(message.tick().tick(), last);
    last = message.tick().tick();
    ++received;
    if (received == 240)
      heap_mid = heapInUse();  // the slow stream's transport window is full by now
  }
  const std::size_t heap_end = heapInUse();
  // Queuing the slow watcher's frames would grow by about 240 ticks x 200 frames x ~200 B.
  EXPECT_LT(heap_end, heap_mid + (4u << 20)) << "heap grew from " << heap_mid << " to " << heap_end;
  // The fast watcher got most ticks (it shares two cores with the world and the slow client).
  EXPECT_GE(received * 2, last - first_tick);
  slow_context->TryCancel();
  fast_context->TryCancel();
}

}  // namespace
}  // namespace gazecast
