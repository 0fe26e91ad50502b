# gazecast-server: flags, profile files, the start-up world, signals.

# The columns scene is embedded so the demo needs nothing else.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/columns.json)
file(READ ${PROJECT_SOURCE_DIR}/scenes/columns.json GAZECAST_DEFAULT_SCENE_JSON)
configure_file(default_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp @ONLY)

add_library(gazecast_app
  app.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp)
target_include_directories(gazecast_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gazecast_app
  PUBLIC gazecast_service gazecast_scene
  PRIVATE CLI11::CLI11 gazecast_options)

# A scene as the gRPC calls that replay it (the service tests, record_stepped.py).
add_library(gazecast_scene_calls scene_calls.cpp)
target_include_directories(gazecast_scene_calls PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gazecast_scene_calls
  PUBLIC gazecast_service gazecast_scene PRIVATE gazecast_options)
add_executable(gazecast-scene-calls scene_calls_main.cpp)
target_link_libraries(gazecast-scene-calls PRIVATE gazecast_scene_calls CLI11::CLI11 gazecast_options)

add_executable(gazecast-server main.cpp)
target_link_libraries(gazecast-server PRIVATE gazecast_app CLI11::CLI11 gazecast_options)

# The container health check: a grpc.health.v1 Check, exit 0 when SERVING.
add_executable(gazecast-health-probe health_probe.cpp)
target_link_libraries(gazecast-health-probe PRIVATE gazecast_health_proto CLI11::CLI11 gazecast_options)
include(GNUInstallDirs)
install(TARGETS gazecast-server gazecast-health-probe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
