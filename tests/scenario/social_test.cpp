// Social gaze (docs/model.md R26-R32) over whole scenes.

#include "commands.hpp"
#include "motor/gaze_motor.hpp"
#include "runner.hpp"
#include "scene.hpp"
#include "shipped_scenes.hpp"
#include "world_fixture.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

namespace gazecast {
namespace {

Scene loadScene(const std::string& name) { return testing::loadShippedScene(name); }

std::map<std::string, std::vector<Event>> eventsByRequest(const Scene& scene) {
  std::map<std::string, std::vector<Event>> by_request;
  RunOptions options;
  options.warn = [](const std::string& w) { ADD_FAILURE() << w; };
  EXPECT_FALSE(runScene(scene, options, [&](const StepResult& r) {
    for (const Event& e : r.events) by_request[e.request].push_back(e);
  }));
  return by_request;
}

// R31 Request priorities, the alarm scene: the tour's look at the painting (priority 1) is taken by
// the alarm (priority 10), ending ENDED(PREEMPTED) as its one terminal event; a second tour request
// and a second alarm of the same priority get LOCK_BUSY naming the holder of the moment.
TEST(PriorityTest, TheAlarmTakesTheLockFromTheTour) {
  auto events = eventsByRequest(loadScene("priority.json"));
  const auto kinds = [&](const std::string& id) {
    std::vector<EventKind> out;
    for (const Event& e : events[id]) out.push_back(e.kind);
    return out;
  };
  EXPECT_EQ(kinds("admire"),
            (std::vector{EventKind::kAccepted, EventKind::kStarted, EventKind::kEnded}));
  EXPECT_EQ(events["admire"].back().reason, Reason::kPreempted);
  EXPECT_EQ(kinds("window-peek"), std::vector{EventKind::kLockBusy});
  EXPECT_EQ(events["window-peek"][0].holder, "admire");
  EXPECT_EQ(kinds("alarm-ring"), (std::vector{EventKind::kAccepted, EventKind::kStarted,
                                              EventKind::kArrived, EventKind::kEnded}));
  EXPECT_EQ(events["alarm-ring"].back().reason, Reason::kNone);
  EXPECT_EQ(kinds("alarm-again"), std::vector{EventKind::kLockBusy});
  EXPECT_EQ(events["alarm-again"][0].holder, "alarm-ring");
  EXPECT_EQ(events["back-to-it"].back().kind, EventKind::kEnded);
}

CharacterDef characterAt(const std::string& id, Vec3 position, double heading_deg,
                         Vec3 velocity = Vec3(0.0)) {
  CharacterDef def;
  def.id = id;
  def.body.position_m = position;
  def.body.heading_deg = heading_deg;
  def.body.velocity_m_s = velocity;
  return def;
}

Request lookAt(const std::string& id, Target target, Glance glance = Glance::kGaze) {
  Request r;
  r.id = id;
  r.requester = "test";
  r.target = std::move(target);
  r.glance = glance;
  return r;
}

// R26 Characters as targets: a character target tracks the other's live eyes: once ARRIVED, every
// frame's fixation lies within 0.1 m of the walking character's eye midpoint.
TEST(CharacterTargetTest, TracksAWalkingCharactersEyes) {
  using namespace gazecast::testing;
  World world(WorldDef{7, 60.0});
  ASSERT_TRUE(addCharacter(world, characterAt("ann", {0, 0, 0}, 0)).ok());
  ASSERT_TRUE(addCharacter(world, characterAt("bob", {-3, 0, 5}, 90, {0.9, 0, 0})).ok());
  world.step();
  const CommandResult accepted =
      submitImmediate(world, "ann", lookAt("see-bob", Target::character("bob")));
  ASSERT_EQ(std::get<SubmitOutcome>(accepted.value).kind, EventKind::kAccepted);
  bool arrived = false, ended = false;
  int checked = 0;
  for (int i = 0; i < 600 && !ended; ++i) {
    const StepResult& r = world.step();
    for (const Event& e : r.events) {
      arrived = arrived || (e.request == "see-bob" && e.kind == EventKind::kArrived);
      ended = ended || (e.request == "see-bob" && e.kind == EventKind::kEnded);
    }
    if (!arrived || ended) continue;
    BodyPose bob = *world.findBody("bob");
    bob.position_m -= bob.velocity_m_s / 60.0;  // back to the frame's tick
    const Frame& ann = r.frames[0];
    EXPECT_EQ(ann.focus_kind, TargetKind::kCharacter);
    EXPECT_EQ(ann.focus_character, "bob");
    EXPECT_EQ(ann.looking_at, "bob");
    EXPECT_LE(glm::length(ann.fixation - GazeMotor::eyeCentre(bob)), 0.1) << "tick " << r.tick;
    EXPECT_EQ(r.frames[1].looked_at_by, std::vector<std::string>{"ann"});
    ++checked;
  }
  EXPECT_TRUE(ended);
  EXPECT_GT(checked, 30);
}

// R26 Characters as targets: a character never targets itself, and objects and characters share one
// namespace.
TEST(CharacterTargetTest, SelfTargetsAndIdClashesAreRefused) {
  using namespace gazecast::testing;
  World world(WorldDef{7, 60.0});
  ASSERT_TRUE(addCharacter(world, characterAt("ann", {0, 0, 0}, 0)).ok());
  const CommandResult self = submitImmediate(world, "ann", lookAt("me", Target::character("ann")));
  EXPECT_EQ(self.status.message(),
            "character 'ann': request 'me': a character cannot look at itself");
  ObjectState lamp;
  lamp.id = "ann";
  lamp.position_m = {0, 1, 3};
  EXPECT_EQ(putObject(world, lamp).code(), StatusCode::kAlreadyExists);
  lamp.id = "lamp";
  ASSERT_TRUE(putObject(world, lamp).ok());
  EXPECT_EQ(addCharacter(world, characterAt("lamp", {1, 0, 0}, 0)).code(),
            StatusCode::kAlreadyExists);
  // An unknown character is refused like an unknown object (R9 Request rejection).
  const CommandResult ghost =
      submitImmediate(world, "ann", lookAt("ghost", Target::character("nobody")));
  EXPECT_EQ(std::get<SubmitOutcome>(ghost.value).reason, Reason::kUnknownObject);
}

// R28 Mutual gaze, the corridor scene: two walkers exchange a glance. While both fixate each
// other's eyes both frames name the other in eye_contact; each episode of contact gets exactly one
// start and one end, the end when the first looks away. The scripted exchange is the first;
// later ones come from R27 (each walker's moving controller sees the other approach).
TEST(MutualGazeTest, TheCorridorWalkersExchangeAGlance) {
  const Scene scene = loadScene("corridor.json");
  std::vector<ContactChange> contacts;
  std::int64_t ann_glance_ended = -1;
  int both = 0;
  RunOptions options;
  EXPECT_FALSE(runScene(scene, options, [&](const StepResult& r) {
    contacts.insert(contacts.end(), r.contacts.begin(), r.contacts.end());
    for (const Event& e : r.events) {
      if (e.request == "ann-sees-bob" && e.kind == EventKind::kEnded) ann_glance_ended = r.tick;
    }
    const Frame& ann = r.frames[0];
    const Frame& bob = r.frames[1];
    EXPECT_EQ(ann.eye_contact.empty(), bob.eye_contact.empty()) << "tick " << r.tick;
    if (!ann.eye_contact.empty()) {
      EXPECT_EQ(ann.eye_contact, "bob");
      EXPECT_EQ(bob.eye_contact, "ann");
      EXPECT_EQ(ann.looking_at, "bob");
      EXPECT_EQ(bob.looking_at, "ann");
      ++both;
    }
  }));
  ASSERT_GE(contacts.size(), 2u);
  ASSERT_EQ(contacts.size() % 2, 0u);
  std::int64_t held = 0;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    EXPECT_EQ(contacts[i].started, i % 2 == 0) << "contact line " << i;
    EXPECT_EQ(contacts[i].a, "ann");
    EXPECT_EQ(contacts[i].b, "bob");
    if (i % 2 == 1) held += contacts[i].tick - contacts[i - 1].tick;
  }
  EXPECT_EQ(contacts[1].tick, ann_glance_ended);  // the scripted glance: ann looks away first
  EXPECT_EQ(both, held);
}

// ann and bob face each other 2.5 m apart, each asked to gaze at the other's eyes.
World facingPair() {
  using namespace gazecast::testing;
  World world(WorldDef{3, 60.0});
  EXPECT_TRUE(addCharacter(world, characterAt("ann", {0, 0, 0}, 0)).ok());
  EXPECT_TRUE(addCharacter(world, characterAt("bob", {0.4, 0, 2.5}, 180)).ok());
  world.step();
  submitImmediate(world, "ann", lookAt("a", Target::character("bob")));
  submitImmediate(world, "bob", lookAt("b", Target::character("ann")));
  return world;
}

// R15 with R26: when the character looked at leaves, a look at it ends and a monitor on it
// goes (reason CHARACTER_REMOVED), each request's one terminal event; eye contact with it
// ends.
TEST(CharacterTargetTest, LooksAtACharacterThatLeavesEnd) {
  World world = facingPair();
  Request watch = lookAt("m", Target::character("bob", CharacterPart::kHead));
  watch.interval_s = 5;
  testing::submitMonitor(world, "ann", watch);
  std::vector<Event> events;
  std::vector<ContactChange> contacts;
  const auto keep = [&](const StepResult& r) {
    events.insert(events.end(), r.events.begin(), r.events.end());
    contacts.insert(contacts.end(), r.contacts.begin(), r.contacts.end());
  };
  for (int i = 0; i < 30; ++i) keep(world.step());
  ASSERT_TRUE(world.apply(cmd::RemoveCharacter{"bob"}).status.ok());
  for (int i = 0; i < 5; ++i) keep(world.step());
  const auto last = [&](const std::string& id) {
    Event found;
    int terminals = 0;
    for (const Event& e : events) {
      if (e.request != id) continue;
      found = e;
      terminals += e.kind == EventKind::kEnded || e.kind == EventKind::kMonitorRemoved ||
                   e.kind == EventKind::kCancelled;
    }
    return std::pair{found, terminals};
  };
  EXPECT_EQ(last("a").first.kind, EventKind::kEnded);
  EXPECT_EQ(last("a").first.reason, Reason::kCharacterRemoved);
  EXPECT_EQ(last("a").second, 1);
  EXPECT_EQ(last("m").first.kind, EventKind::kMonitorRemoved);
  EXPECT_EQ(last("m").first.reason, Reason::kCharacterRemoved);
  EXPECT_EQ(last("b").first.kind, EventKind::kCancelled);
  ASSERT_EQ(contacts.size(), 2u);
  EXPECT_FALSE(contacts[1].started);
  EXPECT_TRUE(world.step().frames[0].looking_at.empty());
}

// R28 Mutual gaze: contact still held when the world ends ends with it.
TEST(MutualGazeTest, ContactEndsWithTheWorld) {
  World world = facingPair();
  int started = 0;
  for (int i = 0; i < 30; ++i) {
    for (const ContactChange& c : world.step().contacts) started += c.started;
  }
  ASSERT_EQ(started, 1);
  const StepResult end = world.end(Reason::kShutdown);
  ASSERT_EQ(end.contacts.size(), 1u);
  EXPECT_FALSE(end.contacts[0].started);
}

}  // namespace
}  // namespace gazecast
