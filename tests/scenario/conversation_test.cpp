// R29 conversations: the members' gaze against the human dyad and group data, turn changes,
// and R15's one terminal event for every conversational request.

#include "commands.hpp"
#include "common/geometry.hpp"
#include "looks.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace gazecast {
namespace {

using namespace gazecast::testing;

const std::vector<std::string> kMembers = {"ann", "bo", "cy"};

// Three people 0.9 m from the centre of their circle, facing it.
World circleOfThree(std::uint64_t seed) {
  World world(WorldDef{seed, 60.0});
  for (std::size_t i = 0; i < kMembers.size(); ++i) {
    const double angle = geom::toRad(90.0 + 120.0 * static_cast<double>(i));
    const Vec3 at(0.9 * std::cos(angle), 0.0, 0.9 * std::sin(angle));
    CharacterDef def;
    def.id = kMembers[i];
    def.body.position_m = at;
    def.body.heading_deg = geom::toDeg(std::atan2(-at.x, -at.z));
    EXPECT_TRUE(addCharacter(world, def).ok());
  }
  return world;
}

Status start(World& world, const std::string& speaker, std::vector<std::string> members = kMembers,
             const std::string& id = "chat") {
  return world.apply(cmd::StartConversation{id, std::move(members), speaker}).status;
}

struct ConversationStats {
  std::int64_t listener_frames = 0, listener_at_speaker = 0;
  std::int64_t speaker_frames = 0, speaker_at_listener = 0, speaker_aversion_frames = 0;
  std::vector<double> mutual_episodes_s;
  std::vector<double> turn_arrival_s;                // per listener and turn change
  std::map<std::string, std::vector<Event>> events;  // by "character/request"
};

// 60 s: ann speaks, then bo from 20 s, cy from 40 s; the conversation ends at 60 s.
void runConversation(std::uint64_t seed, ConversationStats& stats) {
  World world = circleOfThree(seed);
  ASSERT_TRUE(start(world, "ann").ok());
  std::string speaker = "ann";
  std::map<std::string, std::int64_t> waiting;  // listener -> tick of the turn change
  std::map<std::pair<std::string, std::string>, std::int64_t> contact_start;
  const auto record = [&](const StepResult& r) {
    for (const Event& e : r.events) stats.events[e.character + "/" + e.request].push_back(e);
    for (const ContactChange& c : r.contacts) {
      if (c.started) {
        contact_start[{c.a, c.b}] = c.tick;
      } else {
        stats.mutual_episodes_s.push_back(
            static_cast<double>(c.tick - contact_start.at({c.a, c.b})) / 60.0);
      }
    }
  };
  for (std::int64_t tick = 0; tick < 60 * 60; ++tick) {
    if (tick == 20 * 60 || tick == 40 * 60) {
      speaker = tick == 20 * 60 ? "bo" : "cy";
      ASSERT_TRUE(world.apply(cmd::SetSpeaker{"chat", speaker}).status.ok());
      for (const auto& m : kMembers) {
        if (m != speaker) waiting[m] = tick;
      }
    }
    const StepResult& r = world.step();
    record(r);
    for (const Frame& f : r.frames) {
      if (f.character == speaker) {
        ++stats.speaker_frames;
        stats.speaker_at_listener += !f.looking_at.empty();
        stats.speaker_aversion_frames +=
            f.has_focus && f.source == Source::kImmediate && f.focus_kind == TargetKind::kLocation;
      } else {
        ++stats.listener_frames;
        stats.listener_at_speaker += f.looking_at == speaker;
        const auto it = waiting.find(f.character);
        if (it != waiting.end() && f.looking_at == speaker && f.phase == Phase::kFixating) {
          stats.turn_arrival_s.push_back(static_cast<double>(r.tick - it->second) / 60.0);
          waiting.erase(it);
        }
      }
    }
  }
  EXPECT_TRUE(waiting.empty()) << "a listener never looked at the new speaker";
  ASSERT_TRUE(world.apply(cmd::EndConversation{"chat"}).status.ok());
  record(world.step());
  record(world.end(Reason::kShutdown));
}

// R29 acceptance, 10 seeds x 60 s, three members.
TEST(ConversationTest, GazeFollowsTheDyadAndGroupData) {
  ConversationStats stats;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) runConversation(seed, stats);
  const double listeners = fraction(static_cast<std::size_t>(stats.listener_at_speaker),
                                    static_cast<std::size_t>(stats.listener_frames));
  const double speakers = fraction(static_cast<std::size_t>(stats.speaker_at_listener),
                                   static_cast<std::size_t>(stats.speaker_frames));
  EXPECT_GE(listeners, 0.60);
  EXPECT_LE(listeners, 0.90);
  EXPECT_GE(speakers, 0.25);
  EXPECT_LE(speakers, 0.55);
  ASSERT_GT(stats.mutual_episodes_s.size(), 30u);
  std::vector<double> episodes = stats.mutual_episodes_s;
  std::nth_element(episodes.begin(), episodes.begin() + episodes.size() / 2, episodes.end());
  const double median = episodes[episodes.size() / 2];
  EXPECT_GE(median, 0.8);
  EXPECT_LE(median, 3.0);
  EXPECT_GT(stats.speaker_aversion_frames, 0);  // speakers avert
  // After SetSpeaker every listener's gaze reaches the new speaker within 1 s.
  ASSERT_EQ(stats.turn_arrival_s.size(), 10u * 2u * 2u);
  EXPECT_LE(*std::max_element(stats.turn_arrival_s.begin(), stats.turn_arrival_s.end()), 1.0);
  RecordProperty("listeners_at_speaker", std::to_string(listeners));
  RecordProperty("speaker_at_listeners", std::to_string(speakers));
  RecordProperty("mutual_gaze_median_s", std::to_string(median));
}

// R15 with R29: every conversational request has exactly one terminal event, the last;
// those alive when the conversation ends get ENDED CONVERSATION_ENDED.
TEST(ConversationTest, EveryRequestEndsOnce) {
  ConversationStats stats;
  runConversation(4, stats);
  std::size_t conversational = 0, ended_with_it = 0;
  for (const auto& [key, events] : stats.events) {
    if (events.front().requester != "conversation:chat") continue;
    ++conversational;
    const auto terminal = std::count_if(events.begin(), events.end(), [](const Event& e) {
      return e.kind == EventKind::kEnded || e.kind == EventKind::kRejected ||
             e.kind == EventKind::kCancelled || e.kind == EventKind::kLockBusy;
    });
    EXPECT_EQ(terminal, 1) << key;
    const EventKind last = events.back().kind;
    EXPECT_TRUE(last == EventKind::kEnded || last == EventKind::kRejected ||
                last == EventKind::kLockBusy)
        << key;
    ended_with_it += events.back().reason == Reason::kConversationEnded;
  }
  EXPECT_GT(conversational, 40u);
  EXPECT_EQ(ended_with_it, 3u);  // one look per member was under way at the end
}

// R29 Conversation gaze: a member that leaves the world leaves the conversation; with one member
// left it ends.
TEST(ConversationTest, MembersThatLeaveEndIt) {
  World world = circleOfThree(2);
  ASSERT_TRUE(start(world, "ann").ok());
  for (int i = 0; i < 120; ++i) world.step();
  ASSERT_TRUE(world.apply(cmd::RemoveCharacter{"ann"}).status.ok());  // the speaker
  for (int i = 0; i < 300; ++i) world.step();
  ASSERT_TRUE(world.apply(cmd::RemoveCharacter{"bo"}).status.ok());
  const StepResult& r = world.step();
  bool cy_ended = false;
  for (const Event& e : r.events) {
    cy_ended = cy_ended || (e.character == "cy" && e.requester == "conversation:chat" &&
                            e.reason == Reason::kConversationEnded);
  }
  EXPECT_TRUE(cy_ended);
  EXPECT_EQ(world.apply(cmd::SetSpeaker{"chat", "cy"}).status.code(), StatusCode::kNotFound);
}

// R29 Conversation gaze: what StartConversation, SetSpeaker and EndConversation refuse, changing
// nothing.
TEST(ConversationTest, BadConversationsAreRefused) {
  World world = circleOfThree(3);
  EXPECT_EQ(start(world, "", {"ann"}).code(), StatusCode::kInvalid);          // one member
  EXPECT_EQ(start(world, "", {"ann", "ann"}).code(), StatusCode::kInvalid);   // twice
  EXPECT_EQ(start(world, "", {"ann", "zed"}).code(), StatusCode::kNotFound);  // unknown
  EXPECT_EQ(start(world, "cy", {"ann", "bo"}).code(), StatusCode::kInvalid);  // not a member
  EXPECT_EQ(start(world, "", {"ann", "bo"}, "bad id!").code(), StatusCode::kInvalid);
  EXPECT_EQ(start(world, "", {"ann", "bo"}, std::string(116, 'c')).code(), StatusCode::kInvalid);
  ASSERT_TRUE(start(world, "", {"ann", "bo"}).ok());
  EXPECT_EQ(start(world, "", {"cy", "ann"}, "other").code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(start(world, "", {"cy", "bo"}).code(), StatusCode::kAlreadyExists);  // same id
  EXPECT_EQ(world.apply(cmd::SetSpeaker{"chat", "cy"}).status.code(), StatusCode::kInvalid);
  EXPECT_EQ(world.apply(cmd::SetSpeaker{"nope", "ann"}).status.code(), StatusCode::kNotFound);
  EXPECT_EQ(world.apply(cmd::EndConversation{"nope"}).status.code(), StatusCode::kNotFound);
  EXPECT_TRUE(world.apply(cmd::SetSpeaker{"chat", "bo"}).status.ok());
  EXPECT_TRUE(world.apply(cmd::EndConversation{"chat"}).status.ok());
  EXPECT_TRUE(start(world, "cy", {"cy", "ann"}, "other").ok());  // free again
}

// A saved world keeps its conversation: the restored one goes on exactly as the original.
TEST(ConversationTest, ASavedConversationGoesOnTheSame) {
  World world = circleOfThree(6);
  ASSERT_TRUE(start(world, "bo").ok());
  for (int i = 0; i < 200; ++i) world.step();
  auto restored = World::restore(world.save());
  ASSERT_TRUE(std::holds_alternative<World>(restored));
  World& copy = std::get<World>(restored);
  for (int i = 0; i < 600; ++i) {
    world.step();
    copy.step();
  }
  EXPECT_EQ(world.stateHash(), copy.stateHash());
}

}  // namespace
}  // namespace gazecast
