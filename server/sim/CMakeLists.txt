include(GNUInstallDirs)
# The offline simulator: scene files in, JSON lines or a summary out.

# Scene parsing, the runner, JSON-lines output, the run summary and the trace plot: shared by gazecast-sim
# and the scenario tests.
add_library(gazecast_scene
  scene.cpp
  scene_actions.cpp
  scene_characters.cpp
  scene_json.cpp
  runner.cpp
  script_player.cpp
  output.cpp
  plot.cpp
  summary.cpp)
target_include_directories(gazecast_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gazecast_scene
  PUBLIC gazecast::core nlohmann_json::nlohmann_json
  PRIVATE gazecast_options)

add_executable(gazecast-sim main.cpp)
target_link_libraries(gazecast-sim PRIVATE gazecast_scene gazecast_parallel CLI11::CLI11 gazecast_options)
install(TARGETS gazecast-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
