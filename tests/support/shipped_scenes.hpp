#pragma once
// A scene shipped in scenes/, loaded for a test (a failure to load fails the test).

#include "scene.hpp"

#include <gtest/gtest.h>

#include <string>
#include <variant>

namespace gazecast::testing {

inline Scene loadShippedScene(const std::string& file) {
  auto loaded = loadSceneFile(std::string(GAZECAST_SOURCE_DIR) + "/scenes/" + file);
  if (const auto* error = std::get_if<SceneFileError>(&loaded)) {
    ADD_FAILURE() << error->message;
    return Scene{};
  }
  return std::get<Scene>(std::move(loaded));
}

}  // namespace gazecast::testing
