// FRAME_ENCODING_COMPACT: a compact stream decoded
// (client_examples/cpp/lib/include/gazecast/client/compact_decoder.hpp) gives the full stream's
// frames within the quantum, tick for tick, and is smaller.

#include <gazecast/client/compact_decoder.hpp>
#include "service_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <vector>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using testing::ServiceTest;
using testing::sphere;

// The format's quanta (CompactFrames): hundredths of a degree, millimetres, thousandths.
constexpr double kHalfDegreeQuantum = 0.005 + 1e-9;
constexpr double kHalfMillimetre = 0.0005 + 1e-9;
constexpr double kHalfThousandth = 0.0005 + 1e-9;
// A unit vector from yaw and pitch each within 0.005 deg: components within about 1.2e-4.
constexpr double kDirection = 1.3e-4;

void expectSameFrame(const pb::CharacterFrame& full, const pb::CharacterFrame& decoded,
                     std::int64_t tick) {
  SCOPED_TRACE("tick " + std::to_string(tick) + ", character " + full.character_id());
  EXPECT_EQ(decoded.character_id(), full.character_id());
  EXPECT_EQ(decoded.look_seq(), full.look_seq());
  EXPECT_EQ(decoded.focus().kind(), full.focus().kind());
  EXPECT_EQ(decoded.focus().object_id(), full.focus().object_id());
  EXPECT_EQ(decoded.focus().character_id(), full.focus().character_id());
  EXPECT_EQ(decoded.focus().part(), full.focus().part());
  EXPECT_EQ(decoded.focus().has_point_m(), full.focus().has_point_m());
  EXPECT_NEAR(decoded.focus().point_m().x(), full.focus().point_m().x(), kHalfMillimetre);
  EXPECT_NEAR(decoded.focus().point_m().y(), full.focus().point_m().y(), kHalfMillimetre);
  EXPECT_NEAR(decoded.focus().point_m().z(), full.focus().point_m().z(), kHalfMillimetre);
  EXPECT_EQ(decoded.source(), full.source());
  EXPECT_EQ(decoded.look(), full.look());
  EXPECT_EQ(decoded.phase(), full.phase());
  EXPECT_NEAR(decoded.left_eye().yaw_deg(), full.left_eye().yaw_deg(), kHalfDegreeQuantum);
  EXPECT_NEAR(decoded.left_eye().pitch_deg(), full.left_eye().pitch_deg(), kHalfDegreeQuantum);
  EXPECT_NEAR(decoded.right_eye().yaw_deg(), full.right_eye().yaw_deg(), kHalfDegreeQuantum);
  EXPECT_NEAR(decoded.right_eye().pitch_deg(), full.right_eye().pitch_deg(), kHalfDegreeQuantum);
  EXPECT_NEAR(decoded.head().yaw_deg(), full.head().yaw_deg(), kHalfDegreeQuantum);
  EXPECT_NEAR(decoded.head().pitch_deg(), full.head().pitch_deg(), kHalfDegreeQuantum);
  EXPECT_NEAR(decoded.shoulder_yaw_deg(), full.shoulder_yaw_deg(), kHalfDegreeQuantum);
  EXPECT_NEAR(decoded.gaze_dir().x(), full.gaze_dir().x(), kDirection);
  EXPECT_NEAR(decoded.gaze_dir().y(), full.gaze_dir().y(), kDirection);
  EXPECT_NEAR(decoded.gaze_dir().z(), full.gaze_dir().z(), kDirection);
  EXPECT_NEAR(decoded.fixation_m().x(), full.fixation_m().x(), kHalfMillimetre);
  EXPECT_NEAR(decoded.fixation_m().y(), full.fixation_m().y(), kHalfMillimetre);
  EXPECT_NEAR(decoded.fixation_m().z(), full.fixation_m().z(), kHalfMillimetre);
  // R36, R38: a tracked head's roll and where tracked eyes come from, only where set.
  EXPECT_EQ(decoded.head().has_roll_deg(), full.head().has_roll_deg());
  EXPECT_NEAR(decoded.head().roll_deg(), full.head().roll_deg(), kHalfDegreeQuantum);
  EXPECT_EQ(decoded.has_eyes_tracked(), full.has_eyes_tracked());
  EXPECT_EQ(decoded.eyes_tracked(), full.eyes_tracked());
  EXPECT_EQ(decoded.has_lids(), full.has_lids());
  EXPECT_NEAR(decoded.left_lid_closure(), full.left_lid_closure(), kHalfThousandth);
  EXPECT_NEAR(decoded.right_lid_closure(), full.right_lid_closure(), kHalfThousandth);
  EXPECT_EQ(decoded.looking_at(), full.looking_at());
  EXPECT_EQ(decoded.eye_contact(), full.eye_contact());
  ASSERT_EQ(decoded.looked_at_by_size(), full.looked_at_by_size());
  for (int i = 0; i < full.looked_at_by_size(); ++i) {
    EXPECT_EQ(decoded.looked_at_by(i), full.looked_at_by(i));
  }
  ASSERT_EQ(decoded.collisions_size(), full.collisions_size());
  for (int i = 0; i < full.collisions_size(); ++i) {
    EXPECT_EQ(decoded.collisions(i).object_id(), full.collisions(i).object_id());
    EXPECT_NEAR(decoded.collisions(i).ttc_s(), full.collisions(i).ttc_s(), kHalfThousandth);
  }
}

class CompactWatchTest : public ServiceTest {
 protected:
  std::uint64_t slow_skipped_ = 0;  // skipped ticks a slow reader was told of
  // Six characters in a ring (lifelike eyes, and "paper" ones without lids) who look at
  // each other and at the objects, one of them rolling into the ring.
  std::string ringWorld() {
    const std::string t = createWorld("w");
    // Rolling at character-0 (at z = 2, facing +Z): a collision course (R19).
    ObjectState ball = sphere("ball", {0, 0.3, 5});
    ball.velocity_m_s = {0, 0, -0.5};
    ball.interest = 0.9;
    ObjectState cup = sphere("cup", {0, 1.2, 0.5});
    cup.interest = 0.6;
    EXPECT_TRUE(pushObjects("w", t, {ball, cup, sphere("lamp", {0, 2.5, 0})}).ok());
    for (int i = 0; i < 6; ++i) {
      const double angle = 2.0 * 3.14159265358979 * i / 6.0;
      EXPECT_TRUE(addCharacter("w", t, "character-" + std::to_string(i), i % 3 == 2 ? "paper" : "",
                               Vec3{2.0 * std::sin(angle), 0.0, 2.0 * std::cos(angle)})
                      .ok());
    }
    return t;
  }

  std::unique_ptr<grpc::ClientReader<pb::WatchResponse>> watch(
      grpc::ClientContext* context, pb::FrameEncoding encoding,
      const std::vector<std::string>& characters = {}) {
    pb::WatchRequest request;
    request.set_world_id("w");
    request.set_encoding(encoding);
    for (const auto& c : characters) request.add_character_ids(c);
    return stub_->Watch(context, request);
  }
};

TEST_F(CompactWatchTest, DecodedCompactFramesAreTheFullFramesWithinTheQuantum) {
  const std::string t = ringWorld();
  // R36: a person in a headset beside the ring, their eyes tracked until tick 150.
  pb::AddCharacterRequest person;
  person.set_world_id("w");
  person.set_character_id("person");
  person.mutable_body()->mutable_position_m()->set_z(-3.0);
  person.mutable_tracking()->set_head(true);
  person.mutable_tracking()->set_eyes(true);
  pb::AddCharacterResponse added;
  ASSERT_TRUE(stub_->AddCharacter(with(t).get(), person, &added).ok());
  const auto pose = [&](int tick) {
    pb::PushSnapshotRequest snapshot;
    snapshot.set_world_id("w");
    auto* p = snapshot.add_tracked_poses();
    p->set_character_id("person");
    p->set_t_s(tick / 60.0);
    p->mutable_head_position_m()->set_y(1.6);
    p->mutable_head_position_m()->set_z(-3.0);
    const double yaw = 0.3 * std::sin(tick / 20.0), roll = 0.1 * std::cos(tick / 15.0);
    // yaw about +Y then roll about +Z, as one quaternion (x y z w).
    p->mutable_head_orientation()->set_x(std::sin(yaw / 2) * std::sin(roll / 2));
    p->mutable_head_orientation()->set_y(std::sin(yaw / 2) * std::cos(roll / 2));
    p->mutable_head_orientation()->set_z(std::cos(yaw / 2) * std::sin(roll / 2));
    p->mutable_head_orientation()->set_w(std::cos(yaw / 2) * std::cos(roll / 2));
    if (tick < 150) {
      p->mutable_left_eye_dir()->set_z(1.0);
      p->mutable_right_eye_dir()->set_z(1.0);
    }
    pb::PushSnapshotResponse pushed;
    ASSERT_TRUE(stub_->PushSnapshot(with(t).get(), snapshot, &pushed).ok());
  };
  pose(0);
  step("w", t, 1, false);
  auto full_context = with(t), compact_context = with(t), subset_context = with(t);
  full_context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  compact_context->set_deadline(full_context->deadline());
  subset_context->set_deadline(full_context->deadline());
  auto full = watch(full_context.get(), pb::FRAME_ENCODING_FULL);
  auto compact = watch(compact_context.get(), pb::FRAME_ENCODING_COMPACT);
  auto subset =
      watch(subset_context.get(), pb::FRAME_ENCODING_COMPACT, {"character-1", "character-2"});
  gazecast::client::CompactDecoder all_decoder, subset_decoder;
  std::size_t full_bytes = 0, compact_bytes = 0, frames_compared = 0, awareness_compared = 0;
  bool saw_looking_at = false, saw_collision = false, saw_roll = false;
  int saw_eyes[2] = {0, 0};
  constexpr int kTicks = 300;
  for (int tick = 1; tick <= kTicks; ++tick) {
    pb::WatchResponse a, b, c;
    ASSERT_TRUE(full->Read(&a));
    ASSERT_TRUE(compact->Read(&b));
    ASSERT_TRUE(subset->Read(&c));
    // One message a tick, each stream at the same tick (the next is stepped after reading).
    ASSERT_EQ(a.tick().tick(), b.tick().tick());
    ASSERT_EQ(a.tick().tick(), c.tick().tick());
    EXPECT_EQ(b.tick().frames_size(), 0);
    full_bytes += a.ByteSizeLong();
    compact_bytes += b.ByteSizeLong();
    EXPECT_EQ(b.tick().awareness_size(), 0);
    const auto [decoded, awareness] = all_decoder.apply(b);
    ASSERT_EQ(static_cast<int>(awareness.size()), a.tick().awareness_size());
    for (int i = 0; i < a.tick().awareness_size(); ++i) {
      const pb::AwarenessChange& want = a.tick().awareness(i);
      const pb::AwarenessChange& got = awareness[static_cast<std::size_t>(i)];
      EXPECT_EQ(got.tick(), want.tick());
      EXPECT_EQ(got.character_id(), want.character_id());
      EXPECT_EQ(got.object_id(), want.object_id());
      EXPECT_EQ(got.aware(), want.aware());
      ++awareness_compared;
    }
    ASSERT_EQ(static_cast<int>(decoded.size()), a.tick().frames_size());
    for (int i = 0; i < a.tick().frames_size(); ++i) {
      expectSameFrame(a.tick().frames(i), decoded[static_cast<std::size_t>(i)], a.tick().tick());
      saw_looking_at = saw_looking_at || !a.tick().frames(i).looking_at().empty();
      saw_collision = saw_collision || a.tick().frames(i).collisions_size() > 0;
      saw_roll = saw_roll || std::abs(a.tick().frames(i).head().roll_deg()) > 1.0;
      if (a.tick().frames(i).has_eyes_tracked()) ++saw_eyes[a.tick().frames(i).eyes_tracked()];
      ++frames_compared;
    }
    const auto decoded_subset = subset_decoder.apply(c).frames;
    ASSERT_EQ(decoded_subset.size(), 2u);
    expectSameFrame(a.tick().frames(1), decoded_subset[0], a.tick().tick());
    expectSameFrame(a.tick().frames(2), decoded_subset[1], a.tick().tick());
    if (HasFatalFailure()) return;
    pose(tick);
    step("w", t, 1, false);
  }
  EXPECT_EQ(frames_compared, 7u * kTicks);
  EXPECT_TRUE(saw_roll);              // R36's roll took part
  EXPECT_GT(saw_eyes[0], 0);          // R38: the model's eyes after the samples
  EXPECT_GT(saw_eyes[1], 0);          // and the samples' before
  EXPECT_GT(awareness_compared, 6u);  // each character's first sweep at least
  EXPECT_TRUE(saw_looking_at);        // R28's fields took part
  EXPECT_TRUE(saw_collision);         // and the collision list
  // The compact stream is a fraction of the full one.
  EXPECT_LT(compact_bytes * 4, full_bytes) << compact_bytes << " vs " << full_bytes;
}

// A world with many watchers serves them side by side on the server's step threads
// (ServerOptions.threads, 2 here): each still gets every tick once, in order, and decodes to
// the same frames as every other.
TEST_F(CompactWatchTest, ManyWatchersServedSideBySideEachGetEveryTickInOrder) {
  const std::string t = ringWorld();
  step("w", t, 1, false);
  constexpr int kFull = 20, kCompact = 20, kNearest = 8;  // over the 32 a slice needs
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::unique_ptr<grpc::ClientReader<pb::WatchResponse>>> readers;
  for (int w = 0; w < kFull + kCompact + kNearest; ++w) {
    contexts.push_back(with(t));
    contexts.back()->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    pb::WatchRequest request;
    request.set_world_id("w");
    request.set_encoding(w < kFull ? pb::FRAME_ENCODING_FULL : pb::FRAME_ENCODING_COMPACT);
    if (w >= kFull + kCompact) {
      // The 3 nearest of a point beside character-0 (at 0, 0, 2): 0, then 1 and 5.
      request.mutable_area()->mutable_point_m()->set_z(2.2);
      request.mutable_area()->set_radius_m(100);
      request.mutable_area()->set_max_characters(3);
    }
    readers.push_back(stub_->Watch(contexts.back().get(), request));
  }
  std::vector<gazecast::client::CompactDecoder> decoders(readers.size());
  constexpr int kTicks = 40;
  for (int tick = 1; tick <= kTicks; ++tick) {
    std::vector<pb::CharacterFrame> reference;
    std::int64_t at = -1;
    for (std::size_t w = 0; w < readers.size(); ++w) {
      SCOPED_TRACE("watcher " + std::to_string(w) + ", message " + std::to_string(tick));
      pb::WatchResponse message;
      ASSERT_TRUE(readers[w]->Read(&message));
      if (at < 0) at = message.tick().tick();
      ASSERT_EQ(message.tick().tick(), at);  // every watcher at the same tick
      EXPECT_EQ(message.skipped_ticks(), 0u);
      if (w < kFull) {
        if (reference.empty()) {
          reference.assign(message.tick().frames().begin(), message.tick().frames().end());
          ASSERT_EQ(reference.size(), 6u);
        }
        ASSERT_EQ(message.tick().frames_size(), 6);
        for (int i = 0; i < 6; ++i) {
          EXPECT_EQ(message.tick().frames(i).SerializeAsString(),
                    reference[static_cast<std::size_t>(i)].SerializeAsString());
        }
        continue;
      }
      const auto decoded = decoders[w].apply(message).frames;
      if (w < kFull + kCompact) {
        ASSERT_EQ(decoded.size(), 6u);
        for (std::size_t i = 0; i < 6; ++i) expectSameFrame(reference[i], decoded[i], at);
      } else {
        ASSERT_EQ(decoded.size(), 3u);
        expectSameFrame(reference[0], decoded[0], at);
        expectSameFrame(reference[1], decoded[1], at);
        expectSameFrame(reference[5], decoded[2], at);
      }
    }
    if (HasFatalFailure()) return;
    step("w", t, 1, false);
  }
  for (auto& context : contexts) context->TryCancel();
}

// Ids are named once per stream; a removed character is listed in `gone`, and the decoder
// forgets it.
TEST_F(CompactWatchTest, IdsAreNamedOnceAndARemovedCharacterIsGone) {
  const std::string t = ringWorld();
  step("w", t, 1, false);
  auto context = with(t);
  auto reader = watch(context.get(), pb::FRAME_ENCODING_COMPACT);
  gazecast::client::CompactDecoder decoder;
  std::map<std::uint32_t, std::string> named;
  pb::WatchResponse message;
  for (int tick = 1; tick <= 60; ++tick) {
    ASSERT_TRUE(reader->Read(&message));
    for (const auto& [key, id] : message.compact().ids()) {
      EXPECT_FALSE(named.contains(key)) << "key " << key << " named twice";
      named[key] = id;
    }
    EXPECT_EQ(decoder.apply(message).frames.size(), 6u);
    step("w", t, 1, false);
  }
  ASSERT_TRUE(reader->Read(&message));  // the tick stepped last
  decoder.apply(message);
  std::uint32_t removed_key = 0;
  for (const auto& [key, id] : named) {
    if (id == "character-4") removed_key = key;
  }
  pb::RemoveCharacterRequest remove;
  remove.set_world_id("w");
  remove.set_character_id("character-4");
  pb::RemoveCharacterResponse removed;
  ASSERT_TRUE(stub_->RemoveCharacter(with(t).get(), remove, &removed).ok());
  step("w", t, 1, false);
  ASSERT_TRUE(reader->Read(&message));
  ASSERT_EQ(message.compact().gone_size(), 1);
  EXPECT_EQ(message.compact().gone(0), removed_key);
  EXPECT_EQ(decoder.apply(message).frames.size(), 5u);
  context->TryCancel();
}

// Watch messages as the bytes on the wire (a reader of ByteBuffers on the same method).
std::unique_ptr<grpc::ClientReader<grpc::ByteBuffer>> rawWatch(grpc::Channel* channel,
                                                               grpc::ClientContext* context,
                                                               const pb::WatchRequest& request) {
  static const grpc::internal::RpcMethod kWatch("/gazecast.v1.Gazecast/Watch",
                                                grpc::internal::RpcMethod::SERVER_STREAMING);
  return std::unique_ptr<grpc::ClientReader<grpc::ByteBuffer>>(
      grpc::internal::ClientReaderFactory<grpc::ByteBuffer>::Create(channel, kWatch, context,
                                                                    request));
}

std::string bytesOf(const grpc::ByteBuffer& buffer) {
  grpc::Slice slice;
  EXPECT_TRUE(buffer.DumpToSingleSlice(&slice).ok());
  return {reinterpret_cast<const char*>(slice.begin()), slice.size()};
}

pb::WatchResponse parsed(const std::string& bytes) {
  pb::WatchResponse message;
  EXPECT_TRUE(message.ParseFromString(bytes));
  return message;
}

pb::WatchRequest watchOf(pb::FrameEncoding encoding, const std::vector<std::string>& characters,
                         const std::string& requester = "", bool omit_awareness = false) {
  pb::WatchRequest request;
  request.set_omit_awareness(omit_awareness);
  request.set_world_id("w");
  request.set_encoding(encoding);
  for (const auto& c : characters) request.add_character_ids(c);
  if (!requester.empty()) request.add_requesters(requester);
  return request;
}

// Watchers of one view (the same set, encoding, rate and requesters) are written the same
// bytes, one buffer shared; watchers of other views are not; and every compact one decodes
// to the full frames, from the ids its own first message and the view's named.
TEST_F(CompactWatchTest, WatchersOfOneViewReceiveTheSameBytesAndOthersDoNot) {
  const std::string t = ringWorld();
  step("w", t, 1, false);
  const auto all = pb::FRAME_ENCODING_COMPACT, full = pb::FRAME_ENCODING_FULL;
  // 0-2: one view; 3: a subset; 4: requester "nav"; 5-6: full frames, one view.
  const std::vector<pb::WatchRequest> requests = {
      watchOf(all, {}),        watchOf(all, {}),  watchOf(all, {}), watchOf(all, {"character-1"}),
      watchOf(all, {}, "nav"), watchOf(full, {}), watchOf(full, {})};
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::unique_ptr<grpc::ClientReader<grpc::ByteBuffer>>> readers;
  for (const auto& request : requests) {
    contexts.push_back(with(t));
    contexts.back()->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    readers.push_back(rawWatch(channel_.get(), contexts.back().get(), request));
  }
  std::vector<gazecast::client::CompactDecoder> decoders(readers.size());
  constexpr int kTicks = 60, kEventTick = 30;
  int same_view_ticks = 0, event_ticks = 0;
  for (int tick = 1; tick <= kTicks; ++tick) {
    std::vector<std::string> bytes(readers.size());
    for (std::size_t w = 0; w < readers.size(); ++w) {
      grpc::ByteBuffer buffer;
      ASSERT_TRUE(readers[w]->Read(&buffer)) << "watcher " << w << ", message " << tick;
      bytes[w] = bytesOf(buffer);
    }
    const pb::WatchResponse reference = parsed(bytes[5]);
    for (std::size_t w = 0; w < 5; ++w) {
      const pb::WatchResponse message = parsed(bytes[w]);
      ASSERT_EQ(message.tick().tick(), reference.tick().tick());
      const auto decoded = decoders[w].apply(message).frames;
      if (w == 3) {
        ASSERT_EQ(decoded.size(), 1u);
        expectSameFrame(reference.tick().frames(1), decoded[0], message.tick().tick());
        continue;
      }
      ASSERT_EQ(decoded.size(), 6u);
      for (std::size_t i = 0; i < 6; ++i) {
        expectSameFrame(reference.tick().frames(static_cast<int>(i)), decoded[i],
                        message.tick().tick());
      }
    }
    if (HasFatalFailure()) return;
    // The first message of each is its own (initial_state, its watch id); within a few
    // ticks each has joined its view, and from then on the view's bytes are its.
    if (tick > 5) {
      EXPECT_EQ(bytes[0], bytes[1]) << "tick " << tick;
      EXPECT_EQ(bytes[0], bytes[2]) << "tick " << tick;
      EXPECT_EQ(bytes[5], bytes[6]) << "tick " << tick;
      EXPECT_NE(bytes[0], bytes[3]) << "tick " << tick;  // another set
      EXPECT_NE(bytes[0], bytes[5]) << "tick " << tick;  // another encoding
      // Another requester: its bytes differ once there is an event for it.
      if (parsed(bytes[4]).tick().events_size() > 0) {
        EXPECT_NE(bytes[0], bytes[4]);
        ++event_ticks;
      }
      same_view_ticks += bytes[0] == bytes[1] && bytes[0] == bytes[2];
    }
    if (tick >= kEventTick && tick < kEventTick + 6) {  // one of them is accepted
      immediate("w", t, "character-" + std::to_string(tick - kEventTick),
                "look-" + std::to_string(tick), locationTarget(0, 1.5, 0), "nav");
    }
    step("w", t, 1, false);
  }
  EXPECT_EQ(same_view_ticks, kTicks - 5);
  EXPECT_GT(event_ticks, 0);  // the Immediate's ACCEPTED-then-STARTED reached "nav" only
}

// A watcher whose client stops reading falls behind its view: it leaves it, skips frames
// on its own (latest-wins) with a copy of the view's composer, so what it decodes is still
// the full frames; once it reads again it catches up and joins the view again, while the
// view's other watchers never wait for it.
TEST_F(CompactWatchTest, ASlowReaderLeavesItsViewAndJoinsAgainWhenItCatchesUp) {
  const std::string t = ringWorld();
  for (int i = 6; i < 40; ++i) {  // larger messages: the slow reader's window fills sooner
    ASSERT_TRUE(
        addCharacter("w", t, "character-" + std::to_string(i), "", Vec3{0.5 * i, 0.0, -4.0}).ok());
  }
  step("w", t, 1, false);
  // The slow reader's own connection takes 4 KB ahead of its reads, no more.
  grpc::ChannelArguments small_window;
  small_window.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 4096);
  small_window.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  auto slow_channel = grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(server_->port()),
                                                grpc::InsecureChannelCredentials(), small_window);
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  for (int i = 0; i < 3; ++i) {
    contexts.push_back(with(t));
    contexts.back()->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  }
  // Frames and events only: the awareness changes of 120 ticks would exceed the backlog
  // the fixture allows (200), which ends a watcher that far behind.
  const pb::WatchRequest request = watchOf(pb::FRAME_ENCODING_COMPACT, {}, "", true);
  auto fast = rawWatch(channel_.get(), contexts[0].get(), request);
  auto slow = rawWatch(slow_channel.get(), contexts[1].get(), request);
  auto reference =
      rawWatch(channel_.get(), contexts[2].get(), watchOf(pb::FRAME_ENCODING_FULL, {}));
  gazecast::client::CompactDecoder fast_decoder, slow_decoder;
  std::map<std::int64_t, pb::WatchResponse> full_by_tick;
  const auto readPair = [&](std::int64_t* at, std::string* fast_bytes) {
    grpc::ByteBuffer a, b;
    ASSERT_TRUE(fast->Read(&a));
    ASSERT_TRUE(reference->Read(&b));
    *fast_bytes = bytesOf(a);
    const pb::WatchResponse f = parsed(bytesOf(b));
    const auto decoded = fast_decoder.apply(parsed(*fast_bytes)).frames;
    ASSERT_EQ(decoded.size(), 40u);
    for (int i = 0; i < 40; ++i)
      expectSameFrame(f.tick().frames(i), decoded[static_cast<std::size_t>(i)], f.tick().tick());
    *at = f.tick().tick();
    full_by_tick[*at] = f;
  };
  const auto readSlow = [&](std::string* bytes) -> std::int64_t {
    grpc::ByteBuffer buffer;
    if (!slow->Read(&buffer)) {
      ADD_FAILURE() << "the slow watcher ended: " << slow->Finish().error_message();
      return -1;
    }
    *bytes = bytesOf(buffer);
    const pb::WatchResponse message = parsed(*bytes);
    const auto decoded = slow_decoder.apply(message).frames;
    const auto it = full_by_tick.find(message.tick().tick());
    EXPECT_NE(it, full_by_tick.end()) << "tick " << message.tick().tick();
    if (it == full_by_tick.end()) return -1;
    EXPECT_EQ(decoded.size(), 40u);
    for (std::size_t i = 0; i < std::min<std::size_t>(decoded.size(), 40); ++i) {
      expectSameFrame(it->second.tick().frames(static_cast<int>(i)), decoded[i],
                      message.tick().tick());
    }
    slow_skipped_ += message.skipped_ticks();
    return message.tick().tick();
  };
  std::int64_t at = 0;
  std::string fast_bytes, slow_bytes;
  // 120 ticks with the slow client reading nothing: the fast one gets every tick.
  for (int tick = 0; tick < 120; ++tick) {
    readPair(&at, &fast_bytes);
    if (HasFatalFailure()) return;
    step("w", t, 1, false);
  }
  readPair(&at, &fast_bytes);
  // The slow one reads again: it skipped ticks, and what it decodes is the full frames.
  std::int64_t slow_at = 0;
  while (slow_at < at) {
    slow_at = readSlow(&slow_bytes);
    if (HasFailure()) return;
  }
  EXPECT_GT(slow_skipped_, 0u);
  // Then side by side again: within a few ticks the same bytes as the fast one's.
  int same = 0;
  for (int tick = 0; tick < 30; ++tick) {
    step("w", t, 1, false);
    readPair(&at, &fast_bytes);
    ASSERT_EQ(readSlow(&slow_bytes), at);
    if (tick >= 5) same += slow_bytes == fast_bytes;
  }
  EXPECT_EQ(same, 25);
}

TEST_F(CompactWatchTest, AnUnknownEncodingIsInvalidArgument) {
  const std::string t = createWorld("w");
  pb::WatchRequest request;
  request.set_world_id("w");
  request.set_encoding(static_cast<pb::FrameEncoding>(7));
  auto context = with(t);
  auto reader = stub_->Watch(context.get(), request);
  pb::WatchResponse message;
  EXPECT_FALSE(reader->Read(&message));
  const grpc::Status status = reader->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("encoding 7"), std::string::npos) << status.error_message();
}

}  // namespace
}  // namespace gazecast
