# The attention core: GLM and the standard library only (checked by core_purity_check).
# src/ has a folder per job: world (the facade and commands), attention (requests, channels,
# arbitration), perception, motor (gaze, fixation, lids), social, actions, state (save,
# restore, hash) and common (geometry, randomness, profiles, names, recycled buffers).
add_library(gazecast_core
  src/actions/action.cpp
  src/attention/attention_manager.cpp
  src/attention/attention_requests.cpp
  src/attention/controllers.cpp
  src/attention/tick.cpp
  src/attention/tracked.cpp
  src/attention/undirected.cpp
  src/common/geometry.cpp
  src/common/profile.cpp
  src/common/types.cpp
  src/motor/eyelids.cpp
  src/motor/fixation.cpp
  src/motor/gaze_motor.cpp
  src/perception/awareness.cpp
  src/perception/perception.cpp
  src/perception/peripheral_controllers.cpp
  src/perception/spatial_index.cpp
  src/perception/threat_lane.cpp
  src/social/conversation.cpp
  src/social/mutual_gaze.cpp
  src/state/state_io.cpp
  src/tracking/fixation_filter.cpp
  src/world/command_checks.cpp
  src/world/world.cpp
  src/world/world_commands.cpp
  src/world/world_view.cpp)
add_library(gazecast::core ALIAS gazecast_core)
target_include_directories(gazecast_core PUBLIC include PRIVATE src)
target_link_libraries(gazecast_core PUBLIC glm::glm PRIVATE gazecast_options)

# The core must stay pure: fail the build if a source under server/core includes anything
# but GLM, the standard library and its own headers, or links anything but GLM.
get_target_property(_core_links gazecast_core LINK_LIBRARIES)
foreach(_lib IN LISTS _core_links)
  if(NOT _lib MATCHES "^(glm::glm|gazecast_options)$")
    message(FATAL_ERROR "server/core may link GLM only, found: ${_lib}")
  endif()
endforeach()
add_custom_target(core_purity_check ALL
  COMMAND ${CMAKE_COMMAND} -DCORE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -P ${CMAKE_SOURCE_DIR}/scripts/check_core_purity.cmake
  COMMENT "Checking that server/core includes only GLM and the standard library")
add_dependencies(gazecast_core core_purity_check)
