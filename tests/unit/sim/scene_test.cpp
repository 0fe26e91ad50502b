// The scene file parser of the offline simulator: values, defaults, ordering, and errors
// that name the place of the problem.

#include "scene.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <variant>

namespace gazecast {
namespace {

Scene parseOk(std::string_view text) {
  std::variant<Scene, std::string> parsed = parseScene(text, "x.json");
  if (const auto* error = std::get_if<std::string>(&parsed)) {
    ADD_FAILURE() << "unexpected error: " << *error;
    return {};
  }
  return std::get<Scene>(std::move(parsed));
}

std::string parseError(std::string_view text) {
  std::variant<Scene, std::string> parsed = parseScene(text, "x.json");
  if (std::holds_alternative<Scene>(parsed)) {
    ADD_FAILURE() << "parsed although it should not: " << text;
    return {};
  }
  return std::get<std::string>(parsed);
}

bool startsWith(const std::string& s, std::string_view prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

#define EXPECT_ERROR_STARTS(text, prefix)                           \
  do {                                                              \
    const std::string error_ = parseError(text);                    \
    EXPECT_TRUE(startsWith(error_, prefix)) << "error: " << error_; \
  } while (false)

// The example of the format's description, verbatim.
constexpr std::string_view kExample = R"({ "seed": 7, "tick_hz": 60, "duration_s": 30,
  "objects": [ { "id": "col-1", "position": [2, 0, 5], "velocity": [0, 0, 0],
                 "shape": { "box": { "half_extents": [0.3, 1.5, 0.3] } },
                 "occluder": true, "interest": 0.8, "tags": { "shiny": 0.7 } } ],
  "characters": [ { "id": "walker", "preset": "looks-around",
                    "profile": { "p_look_around": 0.9 },
                    "position": [0, 0, 0], "heading_deg": 0, "velocity": [0, 0, 1.2],
                    "eye_height_m": 1.65, "ipd_m": 0.064, "aware_of": ["col-1"] } ],
  "script": [
    { "at_s": 1.0, "character": "walker", "immediate": { "id": "i1", "requester": "nav",
        "target": { "object": "col-1" }, "glance": "GLANCE", "keep_head_still": false } },
    { "at_s": 2.0, "character": "walker", "monitor": { "id": "m1", "requester": "nav",
        "target": { "location": [0, 1.6, 10] }, "interval_s": 2, "max_times": 3,
        "min_distance_m": 0.3 } },
    { "at_s": 9.0, "character": "walker", "purge": { "request": "m1" } },
    { "at_s": 3.0, "set_object": { "id": "ball", "position": [5, 1, 5], "velocity": [-3, 0, 0],
        "shape": { "sphere": { "radius": 0.1 } }, "interest": 0.5 } },
    { "at_s": 4.0, "remove_object": "ball" },
    { "at_s": 5.0, "set_body": { "character": "walker", "position": [0, 0, 6],
        "heading_deg": 30, "velocity": [0, 0, 0] } } ] })";

TEST(ParseSceneTest, ShouldReadEveryFieldOfTheExample) {
  const Scene scene = parseOk(kExample);
  EXPECT_EQ(scene.source, "x.json");
  EXPECT_EQ(scene.world.seed, 7u);
  EXPECT_EQ(scene.world.tick_hz, 60.0);
  EXPECT_EQ(scene.duration_s, 30.0);

  ASSERT_EQ(scene.objects.size(), 1u);
  const ObjectState& column = scene.objects[0];
  EXPECT_EQ(column.id, "col-1");
  EXPECT_EQ(column.position_m, Vec3(2, 0, 5));
  ASSERT_TRUE(std::holds_alternative<Box>(column.shape));
  EXPECT_EQ(std::get<Box>(column.shape).half_extents_m, Vec3(0.3, 1.5, 0.3));
  EXPECT_TRUE(column.occluder);
  EXPECT_EQ(column.interest, 0.8);
  ASSERT_EQ(column.tags.size(), 1u);
  EXPECT_EQ(column.tags[0].first, "shiny");
  EXPECT_EQ(column.tags[0].second, 0.7);

  ASSERT_EQ(scene.characters.size(), 1u);
  const CharacterDef& walker = scene.characters[0];
  EXPECT_EQ(walker.id, "walker");
  // The profile's keys apply over the preset; the preset's other values stay.
  const Profile preset = *presetProfile("looks-around");
  EXPECT_EQ(walker.profile.p_look_around, 0.9);
  EXPECT_EQ(walker.profile.preferred_pitch_deg, preset.preferred_pitch_deg);
  EXPECT_EQ(walker.profile.p_glance_far, preset.p_glance_far);
  EXPECT_EQ(walker.profile.perception_hz, 20);  // R41's default
  EXPECT_EQ(walker.body.velocity_m_s, Vec3(0, 0, 1.2));
  EXPECT_EQ(walker.body.eye_height_m, 1.65);
  EXPECT_EQ(walker.body.ipd_m, 0.064);
  EXPECT_EQ(walker.aware_of, std::vector<std::string>{"col-1"});
  EXPECT_FALSE(walker.controllers.has_value());  // the default set

  ASSERT_EQ(scene.script.size(), 6u);
  const auto& immediate = std::get<cmd::Immediate>(scene.script[0].command);
  EXPECT_EQ(immediate.character, "walker");
  EXPECT_EQ(immediate.request.id, "i1");
  EXPECT_EQ(immediate.request.requester, "nav");
  EXPECT_EQ(immediate.request.target, Target::object("col-1"));
  EXPECT_EQ(immediate.request.glance, Glance::kGlance);
  EXPECT_FALSE(immediate.request.keep_head_still);

  const auto& monitor = std::get<cmd::Monitor>(scene.script[1].command);
  EXPECT_EQ(monitor.request.target, Target::location(Vec3(0, 1.6, 10)));
  EXPECT_EQ(monitor.request.interval_s, 2.0);
  EXPECT_EQ(monitor.request.max_times, 3);
  EXPECT_EQ(monitor.request.min_distance_m, 0.3);
  EXPECT_EQ(monitor.request.glance, Glance::kDontCare);

  const auto& set_object = std::get<cmd::Snapshot>(scene.script[2].command);
  ASSERT_EQ(set_object.objects.size(), 1u);
  EXPECT_FALSE(set_object.full);
  EXPECT_EQ(set_object.objects[0].id, "ball");
  EXPECT_EQ(set_object.objects[0].velocity_m_s, Vec3(-3, 0, 0));
  EXPECT_EQ(std::get<Sphere>(set_object.objects[0].shape).radius_m, 0.1);

  EXPECT_EQ(std::get<cmd::Snapshot>(scene.script[3].command).removed_ids,
            std::vector<std::string>{"ball"});

  const auto& set_body = std::get<cmd::Snapshot>(scene.script[4].command).bodies.at(0);
  EXPECT_EQ(set_body.character, "walker");
  EXPECT_EQ(set_body.position_m, Vec3(0, 0, 6));
  EXPECT_EQ(set_body.heading_deg, 30.0);
  EXPECT_EQ(set_body.velocity_m_s, Vec3(0.0));
  EXPECT_FALSE(set_body.eye_height_m.has_value());

  // The purge is third in the file but last in time.
  const auto& purge = std::get<cmd::Purge>(scene.script[5].command);
  EXPECT_EQ(scene.script[5].file_index, 2u);
  EXPECT_EQ(purge.filter.by, PurgeFilter::By::kRequest);
  EXPECT_EQ(purge.filter.name, "m1");
  EXPECT_EQ(purge.filter.purger, "");
}

TEST(ParseSceneTest, ShouldFillDefaultsForAbsentKeys) {
  const Scene scene = parseOk(R"({
    "objects": [ { "id": "o", "position": [1, 2, 3] } ],
    "characters": [ { "id": "c", "position": [0, 0, 0] } ],
    "script": [ { "at_s": 0, "character": "c",
                  "monitor": { "id": "m", "requester": "r", "target": { "local": [0, 0, 1] } } } ]
  })");
  EXPECT_EQ(scene.world.seed, 1u);
  EXPECT_EQ(scene.world.tick_hz, 60.0);
  EXPECT_EQ(scene.duration_s, 30.0);
  ASSERT_EQ(scene.objects.size(), 1u);
  EXPECT_EQ(scene.objects[0].velocity_m_s, Vec3(0.0));
  EXPECT_FALSE(scene.objects[0].occluder);
  EXPECT_EQ(scene.objects[0].interest, 0.0);
  EXPECT_EQ(std::get<Sphere>(scene.objects[0].shape).radius_m, 0.1);
  ASSERT_EQ(scene.characters.size(), 1u);
  EXPECT_EQ(scene.characters[0].body.heading_deg, 0.0);
  EXPECT_EQ(scene.characters[0].body.eye_height_m, 1.65);
  EXPECT_EQ(scene.characters[0].body.ipd_m, 0.064);
  EXPECT_EQ(scene.characters[0].profile.p_look_around, presetProfile("default")->p_look_around);
  ASSERT_EQ(scene.script.size(), 1u);
  const Request& r = std::get<cmd::Monitor>(scene.script[0].command).request;
  EXPECT_EQ(r.glance, Glance::kDontCare);
  EXPECT_EQ(r.interval_s, 2.0);
  EXPECT_EQ(r.min_distance_m, 0.3);
  EXPECT_FALSE(r.max_times.has_value());
  EXPECT_FALSE(r.keep_head_still);
  EXPECT_EQ(r.target, Target::local(Vec3(0, 0, 1)));
}

TEST(ParseSceneTest, ShouldOrderStepsByTimeAndKeepFileOrderForTies) {
  const Scene scene = parseOk(R"({
    "characters": [ { "id": "c", "position": [0, 0, 0] } ],
    "script": [
      { "at_s": 2, "remove_object": "a" },
      { "at_s": 1, "remove_object": "b" },
      { "at_s": 2, "remove_object": "c" },
      { "at_s": 0.5, "remove_object": "d" },
      { "at_s": 1, "remove_object": "e" } ] })");
  std::string order;
  for (const ScriptStep& step : scene.script) {
    order += std::get<cmd::Snapshot>(step.command).removed_ids.at(0);
  }
  EXPECT_EQ(order, "dbeac");
  EXPECT_EQ(scene.script[0].file_index, 3u);
  EXPECT_EQ(stepPlace(scene, scene.script[0]), "x.json: /script/3");
}

TEST(ParseSceneTest, ShouldLeaveUnknownRequestObjectsToTheWorld) {
  // UNKNOWN_OBJECT is the world's answer at run time (R9), not a malformed scene.
  const Scene scene = parseOk(R"({
    "characters": [ { "id": "c", "position": [0, 0, 0] } ],
    "script": [ { "at_s": 1, "character": "c", "immediate": { "id": "i", "requester": "r",
                  "target": { "object": "ghost" } } } ] })");
  EXPECT_EQ(std::get<cmd::Immediate>(scene.script[0].command).request.target.object_id, "ghost");
}

TEST(ParseSceneTest, ShouldReadEveryPurgeFilter) {
  const Scene scene = parseOk(R"({
    "characters": [ { "id": "c", "position": [0, 0, 0] } ],
    "script": [
      { "at_s": 1, "character": "c", "purge": { "requester": "nav", "by": "boss" } },
      { "at_s": 2, "character": "c", "purge": { "target": { "object": "ball" } } } ] })");
  const PurgeFilter& by_requester = std::get<cmd::Purge>(scene.script[0].command).filter;
  EXPECT_EQ(by_requester.by, PurgeFilter::By::kRequester);
  EXPECT_EQ(by_requester.name, "nav");
  EXPECT_EQ(by_requester.purger, "boss");
  const PurgeFilter& by_target = std::get<cmd::Purge>(scene.script[1].command).filter;
  EXPECT_EQ(by_target.by, PurgeFilter::By::kTarget);
  EXPECT_EQ(by_target.target, Target::object("ball"));
}

TEST(ParseSceneTest, ShouldApplyOnlyTheGivenBodyFields) {
  const Scene scene = parseOk(R"({
    "characters": [ { "id": "c", "position": [0, 0, 0] } ],
    "script": [ { "at_s": 1, "set_body": { "character": "c", "heading_deg": 90 } } ] })");
  const auto& set_body = std::get<cmd::Snapshot>(scene.script[0].command).bodies.at(0);
  BodyPose current;
  current.position_m = Vec3(1, 0, 2);
  current.velocity_m_s = Vec3(0, 0, 1);
  current.eye_height_m = 1.5;
  current.ipd_m = 0.06;
  const BodyPose next = set_body.applyTo(current);
  EXPECT_EQ(next.heading_deg, 90.0);
  EXPECT_EQ(next.position_m, current.position_m);
  EXPECT_EQ(next.velocity_m_s, current.velocity_m_s);
  EXPECT_EQ(next.eye_height_m, 1.5);
  EXPECT_EQ(next.ipd_m, 0.06);
}

TEST(ParseSceneTest, ShouldKeepControllerLists) {
  const Scene scene = parseOk(R"({
    "characters": [
      { "id": "c", "position": [0, 0, 0], "controllers": [
          { "interest": {} }, { "moving": { "moving_speed_threshold_m_s": 0.5 } },
          { "tag": { "name": "ball" } }, { "tag": { "name": "shiny", "imminent_ttc_s": 2 } } ] },
      { "id": "d", "position": [1, 0, 0], "controllers": [] } ],
    "script": [ { "at_s": 1, "set_controllers": { "character": "d",
                  "controllers": [ { "path": { "path_length_m": 4 } } ] } } ] })");
  ASSERT_EQ(scene.characters.size(), 2u);
  ASSERT_TRUE(scene.characters[0].controllers.has_value());
  const std::vector<ControllerSpec>& list = *scene.characters[0].controllers;
  ASSERT_EQ(list.size(), 4u);
  EXPECT_EQ(list[0], (ControllerSpec{ControllerKind::kInterest, "", {}}));
  EXPECT_EQ(list[1],
            (ControllerSpec{ControllerKind::kMoving, "", {{"moving_speed_threshold_m_s", 0.5}}}));
  EXPECT_EQ(list[2], (ControllerSpec{ControllerKind::kTag, "ball", {}}));
  EXPECT_EQ(list[3], (ControllerSpec{ControllerKind::kTag, "shiny", {{"imminent_ttc_s", 2.0}}}));
  // An empty list is kept as given: it means "no controllers", not "the default set".
  ASSERT_TRUE(scene.characters[1].controllers.has_value());
  EXPECT_TRUE(scene.characters[1].controllers->empty());
  const auto& step = std::get<cmd::SetControllers>(scene.script[0].command);
  EXPECT_EQ(step.character, "d");
  ASSERT_EQ(step.controllers.size(), 1u);
  EXPECT_EQ(step.controllers[0],
            (ControllerSpec{ControllerKind::kPath, "", {{"path_length_m", 4.0}}}));
}

TEST(ParseSceneTest, ShouldReportBadJsonWithLineAndColumn) {
  // The third line's value is missing: the parser stops at the comma, column 14.
  EXPECT_ERROR_STARTS("{\n  \"seed\": 7,\n  \"tick_hz\": ,\n}", "x.json:3:14: invalid JSON: ");
  EXPECT_ERROR_STARTS("", "x.json:1:1: invalid JSON: ");
  EXPECT_ERROR_STARTS("{\"seed\": 1} }", "x.json:1:13: invalid JSON: ");
  EXPECT_ERROR_STARTS("{\"duration_s\": 1e999}", "x.json:1:");
}

TEST(ParseSceneTest, ShouldDefaultTheRequesterToScene) {
  const Scene scene = parseOk(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 0, "character": "c", "immediate": {"id": "i",
                   "target": {"object": "o"}}} ]})");
  EXPECT_EQ(std::get<cmd::Immediate>(scene.script[0].command).request.requester, "scene");
}

TEST(ParseSceneTest, ShouldRefuseDuplicateKeys) {
  EXPECT_EQ(parseError(R"({"objects": [ {"id": "a", "position": [0, 0, 0], "id": "b"} ]})"),
            "x.json: /objects/0/id: duplicate key");
}

TEST(ParseSceneTest, ShouldNameTheUnknownKey) {
  EXPECT_ERROR_STARTS(R"({"objects": [ {"id": "a", "position": [0, 0, 0], "colour": 1} ]})",
                      "x.json: /objects/0/colour: unknown key (allowed: id, position,");
  EXPECT_ERROR_STARTS(R"({"seeds": 3})", "x.json: /seeds: unknown key");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 0, "character": "c", "immediate": {"id": "i", "requester": "r",
                   "target": {"object": "o"}, "max_time": 2}} ]})",
                      "x.json: /script/0/immediate/max_time: unknown key");
  // The character of set_body goes inside it.
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 0, "character": "c", "set_body": {"character": "c"}} ]})",
                      "x.json: /script/0/character: unknown key for a set_body step");
}

TEST(ParseSceneTest, ShouldNameWrongTypes) {
  EXPECT_EQ(parseError(R"({"tick_hz": "60"})"),
            "x.json: /tick_hz: expected a number, got string \"60\"");
  EXPECT_EQ(parseError(R"({"objects": {}})"), "x.json: /objects: expected an array, got an object");
  EXPECT_EQ(parseError(R"([1, 2])"), "x.json: /: expected an object, got an array");
  EXPECT_ERROR_STARTS(R"({"objects": [ {"id": "a", "position": [0, 0]} ]})",
                      "x.json: /objects/0/position: expected an array of 3 numbers");
  EXPECT_ERROR_STARTS(R"({"objects": [ {"id": "a", "position": [0, 0, 0], "occluder": 1} ]})",
                      "x.json: /objects/0/occluder: expected true or false");
  EXPECT_ERROR_STARTS(R"({"seed": 1.5})", "x.json: /seed: expected a non-negative integer");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 0, "character": "c", "monitor": {"id": "m", "requester": "r",
                   "target": {"object": "o"}, "max_times": 1.5}} ]})",
                      "x.json: /script/0/monitor/max_times: expected an integer");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 0, "character": "c", "immediate": {"id": "i", "requester": "r",
                   "target": {"object": "o"}, "glance": "LOOK"}} ]})",
                      "x.json: /script/0/immediate/glance: expected \"GLANCE\", \"GAZE\" or");
}

TEST(ParseSceneTest, ShouldNameMissingKeys) {
  EXPECT_EQ(parseError(R"({"objects": [ {"id": "a"} ]})"),
            "x.json: /objects/0: missing key \"position\"");
  EXPECT_EQ(parseError(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"character": "c", "remove_object": "o"} ]})"),
            "x.json: /script/0: missing key \"at_s\"");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 1} ]})",
                      "x.json: /script/0: needs one of immediate, monitor, purge");
}

TEST(ParseSceneTest, ShouldRefuseUnknownPresets) {
  EXPECT_ERROR_STARTS(
      R"({"characters": [ {"id": "c", "preset": "sleepy", "position": [0, 0, 0]} ]})",
      "x.json: /characters/0/preset: unknown preset \"sleepy\" (known: ");
}

TEST(ParseSceneTest, ShouldRefuseNonPositiveDurationAndTickRate) {
  EXPECT_EQ(parseError(R"({"duration_s": -1})"), "x.json: /duration_s: must be > 0");
  EXPECT_EQ(parseError(R"({"duration_s": 0})"), "x.json: /duration_s: must be > 0");
  EXPECT_EQ(parseError(R"({"tick_hz": 0})"), "x.json: /tick_hz: must be > 0");
  EXPECT_ERROR_STARTS(R"({"tick_hz": 5000})", "x.json: /tick_hz: must be in [");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": -0.5, "remove_object": "o"} ]})",
                      "x.json: /script/0/at_s: must be >= 0");
}

TEST(ParseSceneTest, ShouldReportProfileErrorsAtTheParameter) {
  EXPECT_EQ(parseError(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                                            "profile": {"p_look_arond": 0.9}} ]})"),
            "x.json: /characters/0/profile/p_look_arond: unknown parameter");
  // setParameter's own message, at the parameter's place.
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                                          "profile": {"p_look_around": 1.5}} ]})",
                      "x.json: /characters/0/profile/p_look_around: ");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                                          "profile": {"p_look_around": "high"}} ]})",
                      "x.json: /characters/0/profile/p_look_around: expected a number");
  // R41: the perception rate is a profile key like the others.
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                                          "profile": {"perception_hz": 1001}} ]})",
                      "x.json: /characters/0/profile/perception_hz: ");
  // Relations between parameters hold for the whole set, whatever the order of the keys:
  // the maximum below the default minimum is fine together with a lower minimum...
  const Scene scene = parseOk(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
      "profile": {"random_pitch_min_deg": -50, "random_pitch_max_deg": -40}} ]})");
  ASSERT_EQ(scene.characters.size(), 1u);
  EXPECT_EQ(scene.characters[0].profile.random_pitch_min_deg, -50.0);
  EXPECT_EQ(scene.characters[0].profile.random_pitch_max_deg, -40.0);
  // ...and a set that breaks them is refused at one of its parameters.
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
      "profile": {"random_pitch_min_deg": 10, "random_pitch_max_deg": -10}} ]})",
                      "x.json: /characters/0/profile/random_pitch_m");
}

TEST(ParseSceneTest, ShouldRefuseOutOfRangeNumbers) {
  EXPECT_ERROR_STARTS(R"({"objects": [ {"id": "a", "position": [0, 0, 0], "interest": 1.2} ]})",
                      "x.json: /objects/0/interest: must be in [");
  EXPECT_ERROR_STARTS(R"({"objects": [ {"id": "a", "position": [0, 0, 0],
                                        "tags": {"shiny": -0.1}} ]})",
                      "x.json: /objects/0/tags/shiny: must be in [");
  EXPECT_ERROR_STARTS(R"({"objects": [ {"id": "a", "position": [0, 0, 0],
                                        "shape": {"sphere": {"radius": 0}}} ]})",
                      "x.json: /objects/0/shape/sphere/radius: must be > 0");
  EXPECT_ERROR_STARTS(R"({"objects": [ {"id": "a", "position": [0, 0, 0],
                            "shape": {"box": {"half_extents": [1, -1, 1]}}} ]})",
                      "x.json: /objects/0/shape/box/half_extents/1: must be > 0");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0], "ipd_m": 0.5} ]})",
                      "x.json: /characters/0/ipd_m: must be in [");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 0, "character": "c", "monitor": {"id": "m", "requester": "r",
                   "target": {"object": "o"}, "max_times": 0}} ]})",
                      "x.json: /script/0/monitor/max_times: must be >= 1");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 0, "character": "c", "monitor": {"id": "m", "requester": "r",
                   "target": {"object": "o"}, "interval_s": -1}} ]})",
                      "x.json: /script/0/monitor/interval_s: must be >= 0");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 0, "character": "c", "immediate": {"id": "i", "requester": "r",
                   "target": {"local": [0, 0, 0]}}} ]})",
                      "x.json: /script/0/immediate/target/local: a local target needs a");
}

TEST(ParseSceneTest, ShouldRefuseDanglingAndDuplicateIds) {
  EXPECT_EQ(parseError(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 1, "character": "nobody", "purge": {"request": "m"}} ]})"),
            "x.json: /script/0/character: unknown character \"nobody\"");
  EXPECT_EQ(parseError(R"({"characters": [ {"id": "c", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 1, "set_body": {"character": "d", "heading_deg": 3}} ]})"),
            "x.json: /script/0/set_body/character: unknown character \"d\"");
  EXPECT_EQ(parseError(R"({"objects": [ {"id": "a", "position": [0, 0, 0]},
                                      {"id": "a", "position": [1, 0, 0]} ]})"),
            "x.json: /objects/1/id: duplicate object id \"a\"");
  EXPECT_EQ(parseError(R"({"characters": [ {"id": "c", "position": [0, 0, 0]},
                                         {"id": "c", "position": [1, 0, 0]} ]})"),
            "x.json: /characters/1/id: duplicate character id \"c\"");
  EXPECT_EQ(parseError(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                                          "aware_of": ["ghost"]} ]})"),
            "x.json: /characters/0/aware_of/0: unknown object \"ghost\"");
}

TEST(ParseSceneTest, ShouldRefuseMalformedControllers) {
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                                          "controllers": [ {"sonar": {}} ]} ]})",
                      "x.json: /characters/0/controllers/0/sonar: unknown key");
  EXPECT_EQ(parseError(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                                          "controllers": [ {"tag": {}} ]} ]})"),
            "x.json: /characters/0/controllers/0/tag: missing key \"name\"");
  EXPECT_EQ(parseError(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                                          "controllers": [ {"path": {"width": 2}} ]} ]})"),
            "x.json: /characters/0/controllers/0/path/width: unknown parameter");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                            "controllers": [ {"moving": {}, "path": {}} ]} ]})",
                      "x.json: /characters/0/controllers/0: expected an object with one key");
  EXPECT_EQ(parseError(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                            "controllers": [ {"moving": {}}, {"moving": {}} ]} ]})"),
            "x.json: /characters/0/controllers/1: duplicate controller \"moving\"");
}

TEST(ParseSceneTest, ShouldEscapeKeysInPointers) {
  EXPECT_ERROR_STARTS(R"({"objects": [ {"id": "a", "position": [0, 0, 0], "a/b~c": 1} ]})",
                      "x.json: /objects/0/a~1b~0c: unknown key");
}

#ifdef GAZECAST_SOURCE_DIR
TEST(LoadSceneFileTest, ShouldParseEveryShippedScene) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(GAZECAST_SOURCE_DIR "/scenes")) {
    if (entry.path().extension() != ".json") continue;
    ++count;
    std::variant<Scene, SceneFileError> loaded = loadSceneFile(entry.path().string());
    if (const auto* error = std::get_if<SceneFileError>(&loaded)) ADD_FAILURE() << error->message;
  }
  EXPECT_GT(count, 0);
}
#endif

TEST(LoadSceneFileTest, ShouldTellAnUnreadableFileFromABadScene) {
  std::variant<Scene, SceneFileError> loaded = loadSceneFile("/nonexistent/scene.json");
  ASSERT_TRUE(std::holds_alternative<SceneFileError>(loaded));
  EXPECT_EQ(std::get<SceneFileError>(loaded).kind, SceneFileError::Kind::kIo);
  EXPECT_TRUE(startsWith(std::get<SceneFileError>(loaded).message, "/nonexistent/scene.json: "));
}

}  // namespace
}  // namespace gazecast

namespace gazecast {
namespace {

// R27, R30, R32: a character's interest and tags, its profile's traits (before the
// parameters beside them) and look rules.
TEST(ParseSceneTest, ShouldReadSocialCharacterKeys) {
  const Scene scene = parseOk(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
      "interest": 0.9, "tags": {"guide": 1},
      "profile": {"p_look_around": 0.3, "traits": {"curiosity": 1, "shyness": 0.5},
                  "look_rules": [{"match": {"tag": "ball"}, "p_glance": 1, "length_scale": 2},
                                 {"match": {"character": true}},
                                 {"match": {"id": "bob"}, "p_glance": 0}]}} ]})");
  ASSERT_EQ(scene.characters.size(), 1u);
  const CharacterDef& c = scene.characters[0];
  EXPECT_EQ(c.interest, 0.9);
  EXPECT_EQ(c.tags, (std::vector<std::pair<std::string, double>>{{"guide", 1.0}}));
  EXPECT_EQ(c.profile.p_look_around, 0.3);              // given beside the traits: it wins
  EXPECT_DOUBLE_EQ(c.profile.p_random_location, 0.05);  // curiosity 1
  EXPECT_EQ(c.profile.traits.shyness, 0.5);
  ASSERT_EQ(c.profile.look_rules.size(), 3u);
  EXPECT_EQ(c.profile.look_rules[0], (LookRule{LookRule::Match::kTag, "ball", 1.0, 2.0}));
  EXPECT_EQ(c.profile.look_rules[1],
            (LookRule{LookRule::Match::kCharacter, "", std::nullopt, 1.0}));
  EXPECT_EQ(c.profile.look_rules[2], (LookRule{LookRule::Match::kId, "bob", 0.0, 1.0}));
}

TEST(ParseSceneTest, ShouldRefuseBadTraitsAndLookRules) {
  const auto with = [](const std::string& profile) {
    return R"({"characters": [ {"id": "c", "position": [0, 0, 0], "profile": )" + profile + "} ]}";
  };
  EXPECT_ERROR_STARTS(with(R"({"traits": {"shyness": 1.5}})"),
                      "x.json: /characters/0/profile/traits/shyness: ");
  EXPECT_ERROR_STARTS(with(R"({"traits": {"boldness": 1}})"),
                      "x.json: /characters/0/profile/traits/boldness: unknown key");
  EXPECT_ERROR_STARTS(with(R"({"look_rules": [{"match": {"character": false}}]})"),
                      "x.json: /characters/0/profile/look_rules/0/match/character: must be true");
  EXPECT_ERROR_STARTS(with(R"({"look_rules": [{"match": {"tag": "a", "id": "b"}}]})"),
                      "x.json: /characters/0/profile/look_rules/0/match");
  EXPECT_ERROR_STARTS(with(R"({"look_rules": [{"match": {"id": "b"}, "length_scale": 0}]})"),
                      "x.json: /characters/0/profile/look_rules/0/length_scale: ");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0], "interest": 2} ]})",
                      "x.json: /characters/0/interest: ");
}

// R29: the conversation steps, checked against the scene's characters.
TEST(ParseSceneTest, ShouldReadConversationSteps) {
  const Scene scene = parseOk(R"({"characters": [ {"id": "a", "position": [0, 0, 0]},
                                                  {"id": "b", "position": [1, 0, 0]} ],
      "script": [ {"at_s": 0, "conversation": {"id": "c1", "members": ["a", "b"], "speaker": "a"}},
                  {"at_s": 1, "set_speaker": {"conversation": "c1", "speaker": ""}},
                  {"at_s": 2, "end_conversation": {"conversation": "c1"}} ]})");
  ASSERT_EQ(scene.script.size(), 3u);
  const auto& start = std::get<cmd::StartConversation>(scene.script[0].command);
  EXPECT_EQ(start.conversation, "c1");
  EXPECT_EQ(start.members, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(start.speaker, "a");
  EXPECT_EQ(std::get<cmd::SetSpeaker>(scene.script[1].command).speaker, "");
  EXPECT_EQ(std::get<cmd::EndConversation>(scene.script[2].command).conversation, "c1");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "a", "position": [0, 0, 0]} ],
      "script": [ {"at_s": 0, "conversation": {"id": "c1", "members": ["a", "zed"]}} ]})",
                      "x.json: /script/0/conversation/members/1: unknown character");
}

// R33: action templates, the action steps and R34's react controller.
TEST(ParseSceneTest, ShouldReadActionsTheirStepsAndReactControllers) {
  const Scene scene = parseOk(R"({
      "actions": [ {"name": "drink", "targets": ["cup", "companion"], "duration_s": 5,
                    "periods": [ {"name": "lift", "at_s": 0, "requests": [
                                   {"immediate": {"target": "cup", "glance": "gaze", "length_s": 2}},
                                   {"monitor": {"target": "companion", "interval_s": 1, "max_times": 2}}]},
                                 {"name": "sip", "keep_head_still": true,
                                  "requests": [ {"purge": {}} ]} ]} ],
      "objects": [ {"id": "can", "position": [0, 1, 1]} ],
      "characters": [ {"id": "a", "position": [0, 0, 0],
                       "controllers": [ {"react": {"tag": "ball", "action": "drink", "within_m": 2,
                                                   "imminent_ttc_s": 1}} ]},
                      {"id": "b", "position": [1, 0, 0]} ],
      "script": [ {"at_s": 0, "character": "a", "start_action": {"action": "drink",
                    "requester": "avatar", "bindings": {"cup": "can", "companion": "b"}}},
                  {"at_s": 1, "character": "a", "advance_action": "drink"},
                  {"at_s": 2, "character": "a", "stop_action": {"action_id": "drink"}} ]})");
  ASSERT_EQ(scene.actions.size(), 1u);
  const ActionTemplate& drink = scene.actions[0];
  EXPECT_EQ(drink.targets, (std::vector<std::string>{"cup", "companion"}));
  EXPECT_EQ(drink.duration_s, 5.0);
  ASSERT_EQ(drink.periods.size(), 2u);
  EXPECT_EQ(drink.periods[0].requests[0].glance, Glance::kGaze);
  EXPECT_EQ(drink.periods[0].requests[0].length_s, 2.0);
  EXPECT_EQ(drink.periods[0].requests[1].kind, ActionRequest::Kind::kMonitor);
  EXPECT_EQ(drink.periods[0].requests[1].max_times, 2);
  EXPECT_FALSE(drink.periods[1].at_s);
  EXPECT_TRUE(drink.periods[1].keep_head_still);
  EXPECT_EQ(drink.periods[1].requests[0].kind, ActionRequest::Kind::kPurge);
  const ControllerSpec& react = scene.characters[0].controllers->at(0);
  EXPECT_EQ(react.kind, ControllerKind::kReact);
  EXPECT_EQ(react.name(), "react:ball");
  EXPECT_EQ(react.action, "drink");
  EXPECT_EQ(react.within_m, 2.0);
  EXPECT_EQ(react.overrides.size(), 1u);
  const auto& start = std::get<cmd::StartAction>(scene.script[0].command);
  EXPECT_EQ(start.character, "a");
  EXPECT_EQ(start.requester, "avatar");
  EXPECT_EQ(start.bindings,
            (std::vector<std::pair<std::string, Target>>{{"companion", Target::character("b")},
                                                         {"cup", Target::object("can")}}));
  EXPECT_EQ(std::get<cmd::AdvanceAction>(scene.script[1].command).action, "drink");
  EXPECT_EQ(std::get<cmd::StopAction>(scene.script[2].command).action, "drink");
  // The setup defines the actions before the characters that react with them.
  EXPECT_TRUE(std::holds_alternative<cmd::DefineAction>(setupCommands(scene).front().command));
}

TEST(ParseSceneTest, ShouldNameWhatIsWrongWithAnAction) {
  const auto with = [](std::string_view periods) {
    return R"({"actions": [ {"name": "a", "targets": ["cup"], "periods": )" + std::string(periods) +
           "} ]}";
  };
  EXPECT_ERROR_STARTS(
      with(R"([{"name": "p", "requests": [{"immediate": {"target": "mug"}}]}])"),
      "x.json: /actions/0/periods/0/requests/0/immediate/target: unknown target \"mug\"");
  EXPECT_ERROR_STARTS(with(R"([{"name": "p", "at_s": 2}, {"name": "q", "at_s": 1}])"),
                      "x.json: /actions/0/periods/1/at_s: before the period before it");
  EXPECT_ERROR_STARTS(with(R"([{"name": "p"}, {"name": "p"}])"),
                      "x.json: /actions/0/periods/1/name: period name used twice");
  EXPECT_ERROR_STARTS(with(R"([{"name": "p", "requests": [{"wave": {}}]}])"),
                      "x.json: /actions/0/periods/0/requests/0");
  EXPECT_ERROR_STARTS(with(R"([])"), "x.json: /actions/0: action 'a': needs 1 to 64 periods");
  EXPECT_ERROR_STARTS(R"({"characters": [ {"id": "c", "position": [0, 0, 0],
                          "controllers": [ {"react": {"tag": "ball"}} ]} ]})",
                      "x.json: /characters/0/controllers/0/react: missing key \"action\"");
}

TEST(ActionsDirTest, ShouldLoadEveryFileAndRefuseANameDefinedTwice) {
  const auto dir = std::filesystem::temp_directory_path() / "gazecast-actions-dir-test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto write = [&](const char* name, const char* text) { std::ofstream(dir / name) << text; };
  write("a.json", R"({"name": "wave", "periods": [{"name": "up", "at_s": 0}]})");
  write("b.json", R"([{"name": "nod", "periods": [{"name": "down"}]},
                     {"name": "shrug", "periods": [{"name": "up"}]}])");
  write("notes.txt", "not a template");
  auto loaded = loadActionsDir(dir.string());
  ASSERT_TRUE(std::holds_alternative<std::vector<ActionTemplate>>(loaded))
      << std::get<std::string>(loaded);
  const auto& list = std::get<std::vector<ActionTemplate>>(loaded);
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].name, "wave");
  EXPECT_EQ(list[2].name, "shrug");
  write("c.json", R"({"name": "nod", "periods": [{"name": "x"}]})");
  loaded = loadActionsDir(dir.string());
  ASSERT_TRUE(std::holds_alternative<std::string>(loaded));
  EXPECT_NE(std::get<std::string>(loaded).find("action \"nod\" is also defined in"),
            std::string::npos)
      << std::get<std::string>(loaded);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gazecast
