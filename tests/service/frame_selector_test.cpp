// Areas of interest and byte budgets (WatchRequest.area, max_bytes_per_s; UpdateWatch):
// which characters a Watch message carries, and how many bytes.

#include <gazecast/client/compact_decoder.hpp>
#include "service_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using grpc::StatusCode;
using testing::ServiceTest;

class WatchAreaTest : public ServiceTest {
 protected:
  // `count` characters on a line, c0 at the origin and c<i> at x = i metres, facing +Z.
  std::string lineWorld(int count) {
    const std::string t = createWorld("w");
    for (int i = 0; i < count; ++i) {
      EXPECT_TRUE(addCharacter("w", t, "c" + std::to_string(i), "", Vec3{1.0 * i, 0, 0}).ok());
    }
    step("w", t, 1, false);
    return t;
  }

  static pb::AreaOfInterest around(double x, double radius, std::uint32_t max = 0,
                                   double full_rate_radius = 0.0) {
    pb::AreaOfInterest area;
    area.mutable_point_m()->set_x(x);
    area.set_radius_m(radius);
    area.set_max_characters(max);
    area.set_full_rate_radius_m(full_rate_radius);
    return area;
  }

  struct Watching {
    std::unique_ptr<grpc::ClientContext> context;
    std::unique_ptr<grpc::ClientReader<pb::WatchResponse>> reader;
    gazecast::client::CompactDecoder decoder;
    std::string watch_id;
    /// The next message's characters, decoded (compact) or as sent (full).
    std::vector<std::string> next(pb::WatchResponse* out = nullptr) {
      pb::WatchResponse message;
      EXPECT_TRUE(reader->Read(&message));
      if (watch_id.empty()) watch_id = message.watch_id();
      std::vector<std::string> ids;
      for (const auto& f : message.tick().frames()) ids.push_back(f.character_id());
      for (const auto& f : decoder.apply(message).frames) ids.push_back(f.character_id());
      if (out != nullptr) *out = message;
      return ids;
    }
  };

  Watching watch(const std::string& token, pb::WatchRequest request) {
    Watching w;
    request.set_world_id("w");
    w.context = with(token);
    w.context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    w.reader = stub_->Watch(w.context.get(), request);
    return w;
  }

  grpc::Status updateWatch(const std::string& token, const std::string& watch_id,
                           const pb::AreaOfInterest* area, std::optional<double> budget = {}) {
    pb::UpdateWatchRequest request;
    request.set_world_id("w");
    request.set_watch_id(watch_id);
    if (area != nullptr) *request.mutable_area() = *area;
    if (budget) request.set_max_bytes_per_s(*budget);
    pb::UpdateWatchResponse response;
    return stub_->UpdateWatch(with(token).get(), request, &response);
  }
};

using Ids = std::vector<std::string>;

// The nearest N within the radius, in character order; moved by UpdateWatch on the same
// stream, the characters left behind listed in `gone`.
TEST_F(WatchAreaTest, AnAreaSendsTheNearestCharactersAndMovesWithoutReconnecting) {
  const std::string t = lineWorld(10);
  pb::WatchRequest request;
  request.set_encoding(pb::FRAME_ENCODING_COMPACT);
  *request.mutable_area() = around(0.2, 5.5, 3);
  Watching w = watch(t, request);
  pb::WatchResponse first;
  EXPECT_EQ(w.next(&first), (Ids{"c0", "c1", "c2"}));
  EXPECT_TRUE(first.initial_state());
  ASSERT_EQ(w.watch_id.size(), 32u);
  step("w", t, 1, false);
  EXPECT_EQ(w.next(), (Ids{"c0", "c1", "c2"}));

  const pb::AreaOfInterest far_end = around(8.9, 1.5);
  ASSERT_TRUE(updateWatch(t, w.watch_id, &far_end).ok());
  step("w", t, 1, false);
  pb::WatchResponse moved;
  EXPECT_EQ(w.next(&moved), (Ids{"c8", "c9"}));  // c7 is 1.9 m away
  EXPECT_EQ(moved.compact().gone_size(), 3);
  // No area: every character again, on the same stream.
  ASSERT_TRUE(updateWatch(t, w.watch_id, nullptr).ok());
  step("w", t, 1, false);
  EXPECT_EQ(w.next().size(), 10u);
  w.context->TryCancel();
}

// Full frames too; an area around a character follows it.
TEST_F(WatchAreaTest, AnAreaAroundACharacterWithFullFrames) {
  const std::string t = lineWorld(10);
  pb::WatchRequest request;
  request.mutable_area()->set_character_id("c5");
  request.mutable_area()->set_radius_m(1.5);
  Watching w = watch(t, request);
  EXPECT_EQ(w.next(), (Ids{"c4", "c5", "c6"}));
  step("w", t, 1, false);
  EXPECT_EQ(w.next(), (Ids{"c4", "c5", "c6"}));
  w.context->TryCancel();
}

// R28 with an area: eye contact is sent when one of its two characters is in the area (at
// the last message), as awareness changes are; a full watcher gets every pair's.
TEST_F(WatchAreaTest, AnAreaGetsTheEyeContactOfItsCharactersOnly) {
  const std::string t = createWorld("w");
  // Two facing pairs 100 m apart, each told to look at the other.
  const auto add = [&](const std::string& id, double x, double z, double heading) {
    pb::AddCharacterRequest request;
    request.set_world_id("w");
    request.set_character_id(id);
    request.mutable_body()->mutable_position_m()->set_x(x);
    request.mutable_body()->mutable_position_m()->set_z(z);
    request.mutable_body()->set_heading_deg(heading);
    pb::AddCharacterResponse response;
    EXPECT_TRUE(stub_->AddCharacter(with(t).get(), request, &response).ok());
  };
  add("ann", 0, 0, 0);
  add("bob", 0.4, 2.5, 180);
  add("cy", 100, 0, 0);
  add("dee", 100.4, 2.5, 180);
  step("w", t, 1, false);
  pb::WatchRequest near_ann;
  *near_ann.mutable_area() = around(0, 10);
  near_ann.set_encoding(pb::FRAME_ENCODING_COMPACT);
  Watching area = watch(t, near_ann), everyone = watch(t, pb::WatchRequest());
  area.next();
  everyone.next();
  for (const auto& [who, whom] : std::vector<std::pair<std::string, std::string>>{
           {"ann", "bob"}, {"bob", "ann"}, {"cy", "dee"}, {"dee", "cy"}}) {
    pb::Target target;
    target.mutable_character()->set_character_id(whom);
    EXPECT_EQ(immediate("w", t, who, who + "-looks", target).outcome(), pb::OUTCOME_ACCEPTED);
  }
  std::set<std::string> seen_by_area, seen_by_everyone;
  for (int tick = 0; tick < 40; ++tick) {
    step("w", t, 1, false);
    pb::WatchResponse a, e;
    area.next(&a);
    everyone.next(&e);
    for (const auto& c : a.tick().contacts()) seen_by_area.insert(c.a() + "+" + c.b());
    for (const auto& c : e.tick().contacts()) seen_by_everyone.insert(c.a() + "+" + c.b());
  }
  EXPECT_EQ(seen_by_everyone, (std::set<std::string>{"ann+bob", "cy+dee"}));
  EXPECT_EQ(seen_by_area, (std::set<std::string>{"ann+bob"}));
  area.context->TryCancel();
  everyone.context->TryCancel();
}

// The rate falls with distance: a character d metres away, beyond full_rate_radius_m,
// comes every d / full_rate_radius_m ticks.
TEST_F(WatchAreaTest, TheRateFallsWithDistance) {
  const std::string t = lineWorld(10);
  pb::WatchRequest request;
  request.set_encoding(pb::FRAME_ENCODING_COMPACT);
  *request.mutable_area() = around(0.0, 100.0, 0, 2.0);
  Watching w = watch(t, request);
  std::map<std::string, int> received;
  constexpr int kTicks = 120;
  for (int i = 0; i < kTicks; ++i) {
    for (const auto& id : w.next()) received[id] += 1;
    step("w", t, 1, false);
  }
  for (int c = 0; c < 10; ++c) {
    const std::string id = "c" + std::to_string(c);
    // Every ceil(d / 2) ticks (the intervals fall on whole ticks), the first at once.
    const int every = std::max(1, (c + 1) / 2);
    EXPECT_EQ(received[id], (kTicks - 1) / every + 1) << id;
  }
  w.context->TryCancel();
}

// A byte budget: no 60 ticks (a second) of messages exceed it, the nearest characters come
// every tick, and the rate falling with distance leaves the farthest their turns.
TEST_F(WatchAreaTest, ABudgetIsNeverExceededAndTheNearestComeFirst) {
  const std::string t = createWorld("w");
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(
        addCharacter("w", t, "c" + std::to_string(i), "", Vec3{2.0 * (i % 20), 0, 2.0 * (i / 20)})
            .ok());
  }
  // Past the first 20 s, in which every character becomes aware of the others (R19, R27;
  // perceiving at 20 Hz, R41, 10 s no longer covers them): those awareness changes
  // alone would take the budget of several seconds.
  // A second a call: 1,200 ticks in one outlast its deadline under the sanitizers.
  for (int second = 0; second < 20; ++second) step("w", t, 60, false);
  constexpr double kBudget = 30000;  // 500 bytes a tick at 60 Hz
  pb::WatchRequest request;
  request.set_encoding(pb::FRAME_ENCODING_COMPACT);
  *request.mutable_area() = around(0.0, 1000.0, 0, 4.0);
  request.set_max_bytes_per_s(kBudget);
  Watching w = watch(t, request);
  std::vector<std::size_t> sizes;
  std::map<std::string, int> received;
  constexpr int kTicks = 240;
  for (int i = 0; i < kTicks; ++i) {
    pb::WatchResponse message;
    for (const auto& id : w.next(&message)) received[id] += 1;
    sizes.push_back(message.ByteSizeLong());
    if (HasFailure()) return;
    step("w", t, 1, false);
  }
  std::size_t worst = 0;
  for (std::size_t i = 0; i + 60 <= sizes.size(); ++i) {
    std::size_t second = 0;
    for (std::size_t k = i; k < i + 60; ++k) second += sizes[k];
    worst = std::max(worst, second);
  }
  EXPECT_LE(worst, kBudget);
  EXPECT_GT(worst, kBudget * 0.6);    // and the budget is used
  EXPECT_EQ(received["c0"], kTicks);  // the nearest, every tick
  EXPECT_EQ(received["c1"], kTicks);
  EXPECT_EQ(received["c20"], kTicks);
  EXPECT_GT(received["c199"], 0);  // the farthest still comes, now and then
  EXPECT_LT(received["c199"], kTicks / 2);
  w.context->TryCancel();
}

// Full frames under a budget: each message holds the nearest frames that fit, whole.
TEST_F(WatchAreaTest, ABudgetChoosesWholeFullFramesNearestFirst) {
  const std::string t = lineWorld(10);
  step("w", t, 300, false);  // past the first sweeps' awareness changes
  pb::WatchRequest request;
  *request.mutable_area() = around(0.0, 100.0);
  request.set_max_bytes_per_s(60 * 700.0);  // 700 bytes a tick: three or so full frames
  request.set_omit_awareness(true);
  Watching w = watch(t, request);
  for (int i = 0; i < 30; ++i) {
    pb::WatchResponse message;
    const Ids ids = w.next(&message);
    EXPECT_LE(message.ByteSizeLong(), 700u);
    ASSERT_GE(ids.size(), 2u);
    EXPECT_EQ(ids[0], "c0");  // nearest first, in character order
    EXPECT_EQ(ids[1], "c1");
    EXPECT_LT(ids.size(), 10u);
    EXPECT_EQ(message.tick().awareness_size(), 0);
    step("w", t, 1, false);
  }
  w.context->TryCancel();
}

TEST_F(WatchAreaTest, BadAreasBudgetsAndWatchIdsAreRefusedNamingThem) {
  const std::string t = lineWorld(2);
  const auto refused = [&](pb::WatchRequest request) {
    Watching w = watch(t, std::move(request));
    pb::WatchResponse message;
    EXPECT_FALSE(w.reader->Read(&message));
    return w.reader->Finish();
  };
  pb::WatchRequest no_centre;
  no_centre.mutable_area()->set_radius_m(3);
  grpc::Status s = refused(no_centre);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("area needs a centre"), std::string::npos) << s.error_message();
  pb::WatchRequest no_radius;
  *no_radius.mutable_area() = around(0, 0);
  s = refused(no_radius);
  EXPECT_NE(s.error_message().find("area.radius_m"), std::string::npos) << s.error_message();
  pb::WatchRequest not_finite;
  *not_finite.mutable_area() = around(std::nan(""), 3);
  s = refused(not_finite);
  EXPECT_NE(s.error_message().find("area.point_m"), std::string::npos) << s.error_message();
  pb::WatchRequest stranger;
  stranger.mutable_area()->set_character_id("nobody");
  stranger.mutable_area()->set_radius_m(3);
  s = refused(stranger);
  EXPECT_EQ(s.error_code(), StatusCode::NOT_FOUND);
  EXPECT_NE(s.error_message().find("area.character_id: character 'nobody'"), std::string::npos);
  pb::WatchRequest tiny_budget;
  tiny_budget.set_max_bytes_per_s(10);
  s = refused(tiny_budget);
  EXPECT_NE(s.error_message().find("max_bytes_per_s"), std::string::npos) << s.error_message();

  const pb::AreaOfInterest area = around(0, 3);
  s = updateWatch(t, "no-such-watch", &area);
  EXPECT_EQ(s.error_code(), StatusCode::NOT_FOUND);
  EXPECT_NE(s.error_message().find("watch_id: no watch 'no-such-watch'"), std::string::npos);
  // A bad update changes nothing: the watch goes on with every character.
  Watching w = watch(t, pb::WatchRequest());
  EXPECT_EQ(w.next().size(), 2u);
  pb::AreaOfInterest bad = around(0, -1);
  s = updateWatch(t, w.watch_id, &bad);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  s = updateWatch(t, w.watch_id, nullptr, 5.0);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  step("w", t, 1, false);
  EXPECT_EQ(w.next().size(), 2u);
  w.context->TryCancel();
}

}  // namespace
}  // namespace gazecast
