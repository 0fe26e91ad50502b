// R17 Peripheral controllers: controller lists, their validation, and changing them at run time.

#include "gazecast/controllers.hpp"
#include "commands.hpp"
#include "gazecast/world.hpp"

#include <gtest/gtest.h>

namespace gazecast {
namespace {

using namespace gazecast::testing;  // NOLINT: the test helpers

TEST(ControllersTest, DefaultsAreTheWalkingTask) {
  const auto defaults = defaultControllers();
  ASSERT_EQ(defaults.size(), 3u);
  EXPECT_EQ(defaults[0].name(), "interest");
  EXPECT_EQ(defaults[1].name(), "moving");
  EXPECT_EQ(defaults[2].name(), "path");
  EXPECT_EQ((ControllerSpec{ControllerKind::kTag, "ball", {}}).name(), "tag:ball");
  EXPECT_EQ(controllerKindNamed("tag"), ControllerKind::kTag);
  EXPECT_FALSE(controllerKindNamed("smell"));
}

TEST(ControllersTest, ValidationNamesTheControllerAndTheProblem) {
  EXPECT_FALSE(validateControllers(defaultControllers()));
  auto e = validateControllers({{ControllerKind::kTag, "", {}}});
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("tag name"), std::string::npos);
  e = validateControllers({{ControllerKind::kMoving, {}, {}}, {ControllerKind::kMoving, {}, {}}});
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("'moving' is listed twice"), std::string::npos);
  e = validateControllers({{ControllerKind::kPath, {}, {{"path_lenght_m", 3}}}});
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("path_lenght_m"), std::string::npos);
  e = validateControllers({{ControllerKind::kTag, "ball", {{"imminent_ttc_s", -1}}}});
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("'tag:ball'"), std::string::npos);
  EXPECT_FALSE(
      validateControllers({{ControllerKind::kTag, "ball", {}}, {ControllerKind::kTag, "cup", {}}}));
}

// R17 Peripheral controllers: controllers can be replaced at any time; bad lists change nothing.
TEST(ControllersTest, ChangedAtRunTime) {
  World world;
  CharacterDef def;
  def.id = "c";
  def.controllers = std::vector<ControllerSpec>{};  // perceives nothing
  ASSERT_TRUE(addCharacter(world, def).ok());
  ObjectState ball;
  ball.id = "ball";
  ball.position_m = {0, 1.5, 6};
  ball.tags = {{"ball", 1.0}};
  ASSERT_TRUE(putObject(world, ball).ok());
  for (int i = 0; i < 20; ++i) world.step();
  EXPECT_TRUE(world.awareness("c").empty());
  const auto apply = [&](const Command& c) { return world.apply(c).status.code(); };
  EXPECT_EQ(apply(cmd::SetControllers{"c", {{ControllerKind::kTag, "", {}}}}),
            StatusCode::kInvalid);
  EXPECT_EQ(apply(cmd::SetControllers{"nobody", defaultControllers()}), StatusCode::kNotFound);
  const std::vector<ControllerSpec> with_tag{{ControllerKind::kTag, "ball", {}}};
  ASSERT_EQ(apply(cmd::SetControllers{"c", with_tag}), StatusCode::kOk);
  auto twice = with_tag;
  twice.push_back({ControllerKind::kTag, "ball", {}});
  EXPECT_EQ(apply(cmd::SetControllers{"c", twice}), StatusCode::kInvalid);
  for (int i = 0; i < 20; ++i) world.step();
  EXPECT_EQ(world.awareness("c"), std::vector<std::string>{"ball"});
  EXPECT_EQ(apply(cmd::SetControllers{"c", defaultControllers()}), StatusCode::kOk);
}

}  // namespace
}  // namespace gazecast
