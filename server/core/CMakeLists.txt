# The attention core: GLM and the standard library only (checked by core_purity_check).
add_library(gazecast_core
  src/types.cpp
  src/profile.cpp
  src/geometry.cpp
  src/gaze_motor.cpp
  src/eyelids.cpp
  src/fixation.cpp
  src/attention_manager.cpp
  src/attention_requests.cpp
  src/conversation.cpp
  src/action.cpp
  src/controllers.cpp
  src/peripheral_controllers.cpp
  src/perception.cpp
  src/spatial_index.cpp
  src/world.cpp
  src/world_commands.cpp
  src/state_io.cpp)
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
