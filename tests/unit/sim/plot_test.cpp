// gazecast-sim --plot: the SVG trace plot of a run (server/sim/plot.hpp).

#include "plot.hpp"
#include "runner.hpp"
#include "scene.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>

namespace gazecast {
namespace {

std::string plotOf(const std::string& file, bool paper) {
  auto loaded = loadSceneFile(std::string(GAZECAST_SOURCE_DIR) + "/scenes/" + file);
  EXPECT_TRUE(std::holds_alternative<Scene>(loaded));
  RunOptions options;
  options.paper = paper;
  options.duration_s = 12.0;
  TracePlot plot;
  EXPECT_FALSE(
      runScene(std::get<Scene>(loaded), options, [&](const StepResult& r) { plot.add(r); }));
  std::ostringstream out;
  plot.write(out);
  return out.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// One standalone document; per character a title, seven traces (four of yaw, three of
// pitch) and a band per look; every point inside the drawing; blinks ticked in red only
// when the character blinks (not with the paper's eyes).
TEST(TracePlotTest, DrawsEveryCharactersTracesLooksAndBlinks) {
  const std::string svg = plotOf("columns.json", false);
  ASSERT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  EXPECT_NE(svg.find(">walker</text>"), std::string::npos);
  EXPECT_EQ(count(svg, "<polyline"), 7u);
  EXPECT_GT(count(svg, "fill=\"#d2deec\""), 2u);  // undirected gazes
  EXPECT_GE(count(svg, "stroke=\"#d22\""), 1u);   // blinks: never 10 s without one

  std::smatch size;
  ASSERT_TRUE(std::regex_search(svg, size, std::regex("viewBox=\"0 0 ([0-9.]+) ([0-9.]+)\"")));
  const double width = std::stod(size[1]), height = std::stod(size[2]);
  const std::regex point("([-0-9.]+),([-0-9.]+) ");
  std::size_t points = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), point); it != std::sregex_iterator();
       ++it, ++points) {
    const double x = std::stod((*it)[1]), y = std::stod((*it)[2]);
    ASSERT_TRUE(x >= 0 && x <= width && y >= 0 && y <= height) << (*it)[0];
  }
  EXPECT_GT(points, 7u * 600u);  // 12 s at 60 Hz, every trace

  const std::string paper = plotOf("columns.json", true);
  EXPECT_EQ(count(paper, "stroke=\"#d22\""), 0u);
  EXPECT_EQ(count(paper, "<polyline"), 7u);
}

// A scene of several characters gets a pair of panels for each.
TEST(TracePlotTest, GivesEachCharacterItsPanels) {
  auto loaded = loadSceneFile(std::string(GAZECAST_SOURCE_DIR) + "/scenes/controllers.json");
  ASSERT_TRUE(std::holds_alternative<Scene>(loaded));
  const std::size_t characters = std::get<Scene>(loaded).characters.size();
  EXPECT_EQ(count(plotOf("controllers.json", false), "<polyline"), 7u * characters);
}

}  // namespace
}  // namespace gazecast
