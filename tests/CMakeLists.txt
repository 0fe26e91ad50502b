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
  # grpc.health.v1 client stubs, from Debian's grpc-proto package (outside the source tree,
  # so protoc is run directly to keep the grpc/health/v1/ include layout).
  set(_health_dir ${CMAKE_CURRENT_BINARY_DIR}/health_gen)
  set(_health_out ${_health_dir}/grpc/health/v1)
  file(MAKE_DIRECTORY ${_health_dir})
  add_custom_command(
    OUTPUT ${_health_out}/health.pb.cc ${_health_out}/health.pb.h
           ${_health_out}/health.grpc.pb.cc ${_health_out}/health.grpc.pb.h
    COMMAND protobuf::protoc -I /usr/share/grpc-proto --cpp_out=${_health_dir}
            --grpc_out=${_health_dir} --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
            grpc/health/v1/health.proto
    DEPENDS /usr/share/grpc-proto/grpc/health/v1/health.proto
    COMMENT "Generating grpc.health.v1 stubs")
  add_library(gazecast_health_proto ${_health_out}/health.pb.cc ${_health_out}/health.grpc.pb.cc)
  target_link_libraries(gazecast_health_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
  target_include_directories(gazecast_health_proto SYSTEM PUBLIC ${_health_dir})

  add_executable(gazecast_service_tests service/service_test.cpp)
  target_compile_definitions(gazecast_service_tests PRIVATE GAZECAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(gazecast_service_tests
    PRIVATE gazecast_service gazecast_scene gazecast_health_proto GTest::gtest_main gazecast_options)
  gtest_discover_tests(gazecast_service_tests PROPERTIES LABELS service DISCOVERY_TIMEOUT 60)

  # The server as a process: flags, profile files, SIGTERM.
  add_executable(gazecast_process_tests service/process_test.cpp)
  target_compile_definitions(gazecast_process_tests
    PRIVATE GAZECAST_SERVER_BINARY="$<TARGET_FILE:gazecast-server>")
  target_link_libraries(gazecast_process_tests PRIVATE gazecast_proto GTest::gtest_main gazecast_options)
  add_dependencies(gazecast_process_tests gazecast-server)
  gtest_discover_tests(gazecast_process_tests PROPERTIES LABELS service DISCOVERY_TIMEOUT 60)
endif()
