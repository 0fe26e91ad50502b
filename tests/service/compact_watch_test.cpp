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
