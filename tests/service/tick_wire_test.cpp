// tick_wire: a tick converted once, its frames serialised once per watched set when the tick
// is built, and Watch messages assembled from those shared bytes.

#include "tick_wire.hpp"
#include "task_pool.hpp"

#include <gtest/gtest.h>

namespace gazecast::service {
namespace {

StepResult threeCharacters() {
  StepResult r;
  r.tick = 12;
  r.t = 0.2;
  for (const char* id : {"ann", "bob", "cy"}) {
    Frame f;
    f.tick = r.tick;
    f.character = id;
    r.frames.push_back(f);
  }
  Event e;
  e.tick = r.tick;
  e.character = "ann";
  e.request = "i1";
  e.requester = "nav";
  r.events.push_back(e);
  return r;
}

std::vector<std::string> idsOf(const std::string& wire) {
  pb::WorldTick decoded;
  EXPECT_TRUE(decoded.ParseFromString(wire));
  std::vector<std::string> ids;
  for (const auto& f : decoded.frames()) ids.push_back(f.character_id());
  return ids;
}

// Watchers of the same characters share one serialisation of a tick's frames for them.
TEST(TickWireTest, EveryWatchedSetIsSerialisedOnceWhenTheTickIsBuilt) {
  const CharacterSet pair_set{"cy", "ann"}, bob{"bob"}, pair_again{"ann", "cy"};
  const TickPtr tick = encodeTick(threeCharacters(), {&pair_set, &bob, &pair_again});
  ASSERT_EQ(tick->frames_by_set.size(), 2u);  // {ann, cy}, {bob}: only the sets asked for
  const auto pair = tick->framesOf({"ann", "cy"});
  EXPECT_EQ(pair.wire.get(), tick->framesOf({"cy", "ann"}).wire.get());  // shared, not copied
  EXPECT_EQ(pair.count, 2u);
  EXPECT_EQ(idsOf(*pair.wire), (std::vector<std::string>{"ann", "cy"}));  // character order
  EXPECT_EQ(tick->framesOf({}).count, 3u);                                // made on demand
  EXPECT_EQ(idsOf(*tick->framesOf({"bob"}).wire), std::vector<std::string>{"bob"});
  ASSERT_EQ(tick->events.size(), 1u);
  EXPECT_EQ(tick->events[0].request_id(), "i1");
}

// A late joiner with a new set gets a copy that has it; the shared tick is never changed.
TEST(TickWireTest, ANewSetMakesACopyAndLeavesTheSharedTickAlone) {
  const CharacterSet everyone;
  const TickPtr tick = encodeTick(threeCharacters(), {&everyone});
  EXPECT_EQ(withFrames(tick, {}).get(), tick.get());
  const TickPtr joined = withFrames(tick, {"bob"});
  EXPECT_NE(joined.get(), tick.get());
  EXPECT_EQ(tick->frames_by_set.size(), 1u);
  EXPECT_EQ(joined->frames_by_set.size(), 2u);
  EXPECT_EQ(joined->frames_by_set.at({}).wire.get(), tick->frames_by_set.at({}).wire.get());
  // Ids that would run together without a separator are different sets.
  const TickPtr split = withFrames(withFrames(tick, {"a", "bc"}), {"ab", "c"});
  EXPECT_EQ(split->frames_by_set.size(), 3u);
}

// The assembled bytes are a WatchResponse: shared frames, then the rest of the tick.
TEST(TickWireTest, WatchMessageParsesAsAWatchResponse) {
  const CharacterSet pair_set{"ann", "cy"};
  const TickPtr tick = encodeTick(threeCharacters(), {&pair_set});
  WireBatch batch;
  batch.events = tick->events_wire.wire;
  grpc::ByteBuffer buffer = toByteBuffer(watchMessage(*tick, tick->framesOf({"ann", "cy"}), batch,
                                                      /*skipped_ticks=*/3, /*initial_state=*/true));
  grpc::Slice slice;
  ASSERT_TRUE(buffer.DumpToSingleSlice(&slice).ok());
  pb::WatchResponse message;
  ASSERT_TRUE(message.ParseFromArray(slice.begin(), static_cast<int>(slice.size())));
  EXPECT_EQ(message.tick().tick(), 12);
  EXPECT_DOUBLE_EQ(message.tick().t_s(), 0.2);
  ASSERT_EQ(message.tick().frames_size(), 2);
  EXPECT_EQ(message.tick().frames(1).character_id(), "cy");
  ASSERT_EQ(message.tick().events_size(), 1);
  EXPECT_EQ(message.tick().events(0).requester(), "nav");
  EXPECT_EQ(message.skipped_ticks(), 3u);
  EXPECT_TRUE(message.initial_state());
}

// The two halves of a tick's encoding (frames; events, awareness, contacts) run side by
// side on a pool: the tick is the one encoded on one thread, byte for byte.
TEST(TickWireTest, ATickEncodedOnTwoThreadsIsTheOneEncodedOnOne) {
  StepResult r = threeCharacters();
  r.awareness.push_back({r.tick, r.t, "bob", "ball", true});
  r.contacts.push_back({r.tick, r.t, "ann", "cy", true});
  const CharacterSet pair_set{"ann", "cy"};
  compact::Keys keys_one, keys_two;
  TaskPool pool(2);
  const TickPtr one = encodeTick(r, {&pair_set}, {&keys_one, true});
  const TickPtr two = encodeTick(r, {&pair_set}, {&keys_two, true}, &pool);
  EXPECT_EQ(two->frames->SerializeAsString(), one->frames->SerializeAsString());
  EXPECT_EQ(*two->framesOf(pair_set).wire, *one->framesOf(pair_set).wire);
  EXPECT_EQ(two->frames_by_set.size(), 1u);
  for (const auto& [a, b] : {std::pair{&one->events_wire, &two->events_wire},
                             {&one->awareness_wire, &two->awareness_wire},
                             {&one->contacts_wire, &two->contacts_wire},
                             {&one->frame_entries, &two->frame_entries}}) {
    EXPECT_EQ(b->wire, a->wire);
    EXPECT_EQ(b->ends, a->ends);
  }
  ASSERT_TRUE(one->quantised && two->quantised);
  EXPECT_EQ(two->quantised->names, one->quantised->names);
  EXPECT_EQ(two->quantised->character_keys, one->quantised->character_keys);
  EXPECT_EQ(two->positions.size(), 3u);
}

// A watcher's message carries the tick's entries as serialised once for every watcher: it
// reads back as the WatchResponse built as one message, entry for entry.
TEST(TickWireTest, EntriesSerialisedOnceGiveTheSameBytesAsTheWholeMessage) {
  StepResult r = threeCharacters();
  r.awareness.push_back({r.tick, r.t, "bob", "ball", true});
  r.awareness.push_back({r.tick, r.t, "cy", "ann", true});
  r.contacts.push_back({r.tick, r.t, "ann", "cy", true});
  Event second = r.events[0];
  second.request = "i2";
  second.kind = EventKind::kStarted;
  r.events.push_back(second);
  const TickPtr tick = encodeTick(r, {});
  ASSERT_EQ(tick->awareness_wire.size(), 2u);
  ASSERT_EQ(tick->events_wire.size(), 2u);
  WireBatch batch;
  tick->awareness_wire.appendTo(batch.awareness, 1);
  tick->events_wire.appendTo(batch.events, 0);
  tick->events_wire.appendTo(batch.events, 1);
  batch.contacts = tick->contacts_wire.wire;
  grpc::Slice slice;
  ASSERT_TRUE(toByteBuffer(watchMessage(*tick, tick->framesOf({}), batch, 0, false))
                  .DumpToSingleSlice(&slice)
                  .ok());

  pb::WatchResponse expected;
  pb::WorldTick& t = *expected.mutable_tick();
  toProto(r, &t);
  t.mutable_awareness()->DeleteSubrange(0, 1);  // the batch took the second only
  pb::WatchResponse message;
  ASSERT_TRUE(message.ParseFromArray(slice.begin(), static_cast<int>(slice.size())));
  EXPECT_EQ(message.SerializeAsString(), expected.SerializeAsString());  // canonical order
  EXPECT_EQ(message.tick().awareness(0).object_id(), "ann");
}

}  // namespace
}  // namespace gazecast::service
