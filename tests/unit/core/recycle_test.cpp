// The buffer recycling behind the steady tick's zero allocations (recycle.hpp): what a pool
// keeps, and that resets keep strings' buffers.

#include "common/recycle.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace gazecast {
namespace {

const std::string kLongId = "a-request-id-longer-than-a-string-holds-inline";

// One tick of a pool serving `used`: `n` slots taken, then given back.
void tick(SlotPool<std::string>& pool, std::vector<std::string>& used, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) pool.append(used) = kLongId;
  pool.recycle(used);
}

TEST(SlotPoolTest, SlotsComeBackWithTheirBuffers) {
  SlotPool<std::string> pool;
  std::vector<std::string> used;
  tick(pool, used, 3);
  ASSERT_EQ(pool.size(), 3u);
  EXPECT_TRUE(used.empty());
  std::string& slot = pool.append(used);
  EXPECT_GE(slot.capacity(), kLongId.size());  // the last use's buffer, not a new one
  EXPECT_EQ(pool.size(), 2u);
}

TEST(SlotPoolTest, KeepsTheMostASteadyUseNeededAndGivesABurstBack) {
  SlotPool<std::string> pool;
  std::vector<std::string> used;
  tick(pool, used, 5000);  // a world's first sweep
  for (int t = 0; t < 255; ++t) tick(pool, used, t % 2 == 0 ? 5 : 50);
  EXPECT_EQ(pool.size(), 5000u);  // the burst is in this window still
  for (int t = 0; t < 256; ++t) tick(pool, used, t % 2 == 0 ? 5 : 50);
  // Over eight times the window's most: the mark falls to twice that (and some slack).
  EXPECT_EQ(pool.size(), 2u * 50u + 64u);
  for (int t = 0; t < 1024; ++t) tick(pool, used, t % 2 == 0 ? 5 : 50);
  EXPECT_EQ(pool.size(), 2u * 50u + 64u);  // steady: kept, never falls below what it serves
}

TEST(ResetKeepingBuffersTest, ARequestIsItsDefaultWithItsStringsBuffersKept) {
  Request request;
  request.id = kLongId;
  request.requester = kLongId;
  request.target = Target::character(kLongId, CharacterPart::kHead);
  request.target.object_id = kLongId;
  request.interval_s = 7.0;
  request.max_times = 3;
  request.length_s = 1.5;
  resetKeepingBuffers(request);
  EXPECT_TRUE(request.id.empty());
  EXPECT_TRUE(request.requester.empty());
  EXPECT_EQ(request.target, Target{});
  EXPECT_EQ(request.interval_s, Request{}.interval_s);
  EXPECT_FALSE(request.max_times);
  EXPECT_FALSE(request.length_s);
  for (const std::string* s :
       {&request.id, &request.requester, &request.target.object_id, &request.target.character_id})
    EXPECT_GE(s->capacity(), kLongId.size());
}

TEST(RetainedTest, ResetEndsTheValueButKeepsItForTheNext) {
  Retained<Request> held;
  EXPECT_FALSE(held);
  held.emplace().id = kLongId;
  EXPECT_TRUE(held.has_value());
  held.reset();
  EXPECT_FALSE(held);
  EXPECT_EQ(held.last().id, kLongId);  // what reset() ended can still be read
  Request& next = held.emplace();
  EXPECT_TRUE(next.id.empty());
  EXPECT_GE(next.id.capacity(), kLongId.size());
}

}  // namespace
}  // namespace gazecast
