find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# One GoogleTest binary per tier, labelled by tier; the core's internal headers are
# visible to the tests (they mirror server/core).
function(gazecast_test_tier name label)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE support ${PROJECT_SOURCE_DIR}/server/core/src)
  target_compile_definitions(${name} PRIVATE GAZECAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE gazecast::core gazecast_scene GTest::gtest_main gazecast_options)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

# Unit tier: rules, motor, perception geometry, profiles, controllers, scene parser.
gazecast_test_tier(gazecast_unit_tests unit
  unit/attention_manager_test.cpp
  unit/controllers_test.cpp
  unit/gaze_motor_test.cpp
  unit/perception_test.cpp
  unit/profile_test.cpp
  unit/scene_test.cpp
  unit/spatial_index_test.cpp)

# Scenario tier: whole runs, statistics, the paper's figures and determinism.
gazecast_test_tier(gazecast_scenario_tests scenario
  scenario/columns_test.cpp
  scenario/perception_test.cpp
  scenario/statistics_test.cpp)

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

  gazecast_test_tier(gazecast_service_tests service service/service_test.cpp)
  target_link_libraries(gazecast_service_tests PRIVATE gazecast_service gazecast_health_proto)

  # The server as a process: flags, profile files, SIGTERM, reflection.
  gazecast_test_tier(gazecast_process_tests service service/process_test.cpp)
  target_compile_definitions(gazecast_process_tests
    PRIVATE GAZECAST_SERVER_BINARY="$<TARGET_FILE:gazecast-server>")
  target_link_libraries(gazecast_process_tests PRIVATE gazecast_proto gazecast_reflection_proto)
  add_dependencies(gazecast_process_tests gazecast-server)

  # Clients tier: each client example run against a real gazecast-server process.
  add_test(NAME clients.cpp
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/cpp_clients.sh
      $<TARGET_FILE:gazecast-server> $<TARGET_FILE_DIR:navigate>)
  set_tests_properties(clients.cpp PROPERTIES LABELS clients TIMEOUT 120)
  add_test(NAME clients.python
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/python_clients.sh
      $<TARGET_FILE:gazecast-server> $<TARGET_FILE:gazecast-sim>
      ${PROJECT_BINARY_DIR}/client_examples/python/gen)
  set_tests_properties(clients.python PROPERTIES LABELS clients TIMEOUT 180)
  add_test(NAME clients.browser
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/browser_clients.sh
      $<TARGET_FILE:gazecast-server> $<TARGET_FILE_DIR:columns_walk>
      ${PROJECT_BINARY_DIR}/screenshots)
  set_tests_properties(clients.browser PROPERTIES LABELS clients TIMEOUT 240)
  # The containerized rig's topology on loopback: nginx routing to three replicas.
  add_test(NAME clients.router
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/router.sh
      $<TARGET_FILE:gazecast-server> ${PROJECT_BINARY_DIR}/client_examples/python/gen)
  set_tests_properties(clients.router PROPERTIES LABELS clients TIMEOUT 120)
endif()
