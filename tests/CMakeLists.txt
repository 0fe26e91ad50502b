find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Unit tier: tests/unit mirrors server/core (internal headers are visible to it).
add_executable(gazecast_unit_tests
  unit/attention_manager_test.cpp
  unit/controllers_test.cpp
  unit/gaze_motor_test.cpp
  unit/perception_test.cpp
  unit/profile_test.cpp
  unit/scene_test.cpp
  unit/spatial_index_test.cpp)
target_include_directories(gazecast_unit_tests PRIVATE support ${PROJECT_SOURCE_DIR}/server/core/src)
target_compile_definitions(gazecast_unit_tests PRIVATE GAZECAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(gazecast_unit_tests
  PRIVATE gazecast::core gazecast_scene GTest::gtest_main gazecast_options)
gtest_discover_tests(gazecast_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Scenario tier: whole runs, statistics, the paper's figures and determinism.
add_executable(gazecast_scenario_tests
  scenario/columns_test.cpp
  scenario/perception_test.cpp
  scenario/statistics_test.cpp)
target_include_directories(gazecast_scenario_tests PRIVATE support ${PROJECT_SOURCE_DIR}/server/core/src)
target_compile_definitions(gazecast_scenario_tests PRIVATE GAZECAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(gazecast_scenario_tests
  PRIVATE gazecast::core gazecast_scene GTest::gtest_main gazecast_options)
gtest_discover_tests(gazecast_scenario_tests PROPERTIES LABELS scenario DISCOVERY_TIMEOUT 60)

# Service tier: a real server in-process on port 0 and real stubs.
if(GAZECAST_BUILD_SERVICE)
  # Client stubs for protos of Debian's grpc-proto package (outside the source tree, so
  # protoc is run directly to keep their grpc/... include layout).
  set(_grpc_proto_gen ${CMAKE_CURRENT_BINARY_DIR}/grpc_proto_gen)
  file(MAKE_DIRECTORY ${_grpc_proto_gen})
  function(gazecast_grpc_proto_stubs target proto)  # proto: path under /usr/share/grpc-proto
    string(REGEX REPLACE "\\.proto$" "" _stem ${proto})
    set(_out ${_grpc_proto_gen}/${_stem})
    add_custom_command(
      OUTPUT ${_out}.pb.cc ${_out}.pb.h ${_out}.grpc.pb.cc ${_out}.grpc.pb.h
      COMMAND protobuf::protoc -I /usr/share/grpc-proto --cpp_out=${_grpc_proto_gen}
              --grpc_out=${_grpc_proto_gen} --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
              ${proto}
      DEPENDS /usr/share/grpc-proto/${proto}
      COMMENT "Generating stubs for ${proto}")
    add_library(${target} ${_out}.pb.cc ${_out}.grpc.pb.cc)
    target_link_libraries(${target} PUBLIC protobuf::libprotobuf gRPC::grpc++)
    target_include_directories(${target} SYSTEM PUBLIC ${_grpc_proto_gen})
  endfunction()
  gazecast_grpc_proto_stubs(gazecast_health_proto grpc/health/v1/health.proto)
  # Reflection stubs go only into the process test: a binary that also links
  # libgrpc++_reflection (as the service does) aborts at start-up (toolchain.md).
  gazecast_grpc_proto_stubs(gazecast_reflection_proto grpc/reflection/v1alpha/reflection.proto)

  add_executable(gazecast_service_tests service/service_test.cpp)
  target_compile_definitions(gazecast_service_tests PRIVATE GAZECAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(gazecast_service_tests
    PRIVATE gazecast_service gazecast_scene gazecast_health_proto GTest::gtest_main gazecast_options)
  gtest_discover_tests(gazecast_service_tests PROPERTIES LABELS service DISCOVERY_TIMEOUT 60)

  # The server as a process: flags, profile files, SIGTERM.
  add_executable(gazecast_process_tests service/process_test.cpp)
  target_compile_definitions(gazecast_process_tests
    PRIVATE GAZECAST_SERVER_BINARY="$<TARGET_FILE:gazecast-server>")
  target_link_libraries(gazecast_process_tests
    PRIVATE gazecast_proto gazecast_reflection_proto GTest::gtest_main gazecast_options)
  add_dependencies(gazecast_process_tests gazecast-server)
  gtest_discover_tests(gazecast_process_tests PROPERTIES LABELS service DISCOVERY_TIMEOUT 60)
endif()
