find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# One GoogleTest binary per tier, labelled by tier; the core's internal headers are
# visible to the tests (they mirror server/core).
function(gazecast_test_tier name label)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE support ${PROJECT_SOURCE_DIR}/server/core/src)
  target_compile_definitions(${name} PRIVATE GAZECAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             $<$<BOOL:${GAZECAST_SANITIZE}>:GAZECAST_SANITIZED>)
  target_link_libraries(${name} PRIVATE gazecast::core gazecast_scene gazecast_fidelity GTest::gtest_main
                        gazecast_options)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

# The fidelity measures (R20-R25 against human data): a library the tests use, and the
# report (gazecast-fidelity, scripts/fidelity.sh) that prints them beside their references.
add_library(gazecast_fidelity STATIC fidelity/measures.cpp fidelity/report.cpp)
target_include_directories(gazecast_fidelity PUBLIC fidelity
  PRIVATE support ${PROJECT_SOURCE_DIR}/server/core/src)
target_compile_definitions(gazecast_fidelity PRIVATE GAZECAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(gazecast_fidelity PUBLIC gazecast::core gazecast_scene PRIVATE gazecast_options)
add_executable(gazecast-fidelity fidelity/main.cpp)
target_link_libraries(gazecast-fidelity PRIVATE gazecast_fidelity gazecast_options)
add_test(NAME fidelity.report COMMAND gazecast-fidelity)
set_tests_properties(fidelity.report PROPERTIES LABELS scenario TIMEOUT 900)

# Unit tier, mirroring server/: unit/core/ the core's units (each test cites its rule),
# unit/sim/ the scene format and the script player.
gazecast_test_tier(gazecast_unit_tests unit
  unit/core/attention_manager_test.cpp
  unit/core/controllers_test.cpp
  unit/core/gaze_motor_test.cpp
  unit/core/lifelike_motor_test.cpp
  unit/core/perception_test.cpp
  unit/core/profile_test.cpp
  unit/core/recycle_test.cpp
  unit/core/serial_map_test.cpp
  unit/core/spatial_index_test.cpp
  unit/core/world_test.cpp
  unit/sim/scene_test.cpp
  unit/sim/plot_test.cpp
  unit/sim/script_player_test.cpp)

# Scenario tier: whole runs, statistics, the paper's figures and determinism.
gazecast_test_tier(gazecast_scenario_tests scenario
  scenario/columns_test.cpp
  scenario/conversation_test.cpp
  scenario/action_test.cpp
  scenario/lifelike_test.cpp
  scenario/people_test.cpp
  scenario/perception_test.cpp
  scenario/perception_rate_test.cpp
  scenario/threat_lane_test.cpp
  scenario/tracked_test.cpp
  scenario/save_restore_test.cpp
  scenario/social_test.cpp
  scenario/soak_test.cpp
  scenario/statistics_test.cpp
  scenario/terminal_events_test.cpp
  scenario/parallel_step_test.cpp)
target_link_libraries(gazecast_scenario_tests PRIVATE gazecast_parallel)
# Its own binary: it replaces the global operator new, to count a tick's allocations.
gazecast_test_tier(gazecast_alloc_tests scenario scenario/steady_tick_alloc_test.cpp)
target_link_libraries(gazecast_alloc_tests PRIVATE gazecast_parallel)

if(GAZECAST_BUILD_SERVICE)
  # Service tier: the adapter's units (convert, tick_wire) and a real server in-process on
  # port 0 with real stubs, a file per subject.
  gazecast_test_tier(gazecast_service_tests service
    service/checkpoint_test.cpp
    service/compact_watch_test.cpp
    service/contract_test.cpp
    service/convert_test.cpp
    service/ground_grid_test.cpp
    service/memory_test.cpp
    service/operations_test.cpp
    service/replay_test.cpp
    service/requests_test.cpp
    service/shutdown_test.cpp
    service/tick_fanout_test.cpp
    service/tick_wire_test.cpp
    service/tls_test.cpp
    service/frame_selector_test.cpp
    service/watch_test.cpp
    service/worlds_test.cpp
    service/tracking_test.cpp)
  target_link_libraries(gazecast_service_tests
    PRIVATE gazecast_service gazecast_scene_calls gazecast_health_proto)
  # GCC 12 at -O3 reports a false -Wrestrict inside std::string (GCC bug 105329), as load_bench.
  target_compile_options(gazecast_service_tests PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
  # The C++ client library (its compact-frame decoder, tested against the server's encoder).
  target_link_libraries(gazecast_service_tests PRIVATE gazecast::client)

  # The C++ client library's own units: the frame player (R35) on the shared test vectors.
  add_executable(gazecast_client_tests client/frame_player_test.cpp)
  target_compile_definitions(gazecast_client_tests PRIVATE GAZECAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(gazecast_client_tests
    PRIVATE gazecast::client nlohmann_json::nlohmann_json GTest::gtest_main gazecast_options)
  gtest_discover_tests(gazecast_client_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

  # The server as a process: flags, profile files, SIGTERM, reflection.
  gazecast_test_tier(gazecast_process_tests service service/process_test.cpp)
  target_compile_definitions(gazecast_process_tests
    PRIVATE GAZECAST_SERVER_BINARY="$<TARGET_FILE:gazecast-server>")
  target_link_libraries(gazecast_process_tests
    PRIVATE gazecast_service_checkpoint gazecast_proto gazecast_reflection_proto
            gazecast_reflection_v1_proto)
  add_dependencies(gazecast_process_tests gazecast-server)

  # Clients tier: each client example run against a real gazecast-server process.
  add_test(NAME clients.cpp
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/cpp_clients.sh
      $<TARGET_FILE:gazecast-server> $<TARGET_FILE_DIR:navigate>)
  set_tests_properties(clients.cpp PROPERTIES LABELS clients TIMEOUT 120)
  # The gazecast Python package pip-installed into a fresh venv, its unit tests, and the
  # Python examples run with it.
  # The C++ client library installed (cmake --install) and used by a separate project.
  set(_consumer_flags $<$<BOOL:${GAZECAST_SANITIZE}>:-fsanitize=address,undefined>)
  add_test(NAME clients.cpp_install
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/cpp_install.sh ${PROJECT_BINARY_DIR}
      $<TARGET_FILE:gazecast-server> ${CMAKE_CXX_COMPILER} "${_consumer_flags}")
  set_tests_properties(clients.cpp_install PROPERTIES LABELS clients TIMEOUT 300)
  add_test(NAME clients.python
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/python_clients.sh
      $<TARGET_FILE:gazecast-server> $<TARGET_FILE:gazecast-sim>
      $<TARGET_FILE:gazecast-scene-calls>)
  set_tests_properties(clients.python PROPERTIES LABELS clients TIMEOUT 180)
  add_test(NAME clients.browser
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/browser_clients.sh
      $<TARGET_FILE:gazecast-server> ${PROJECT_BINARY_DIR}/screenshots)
  set_tests_properties(clients.browser PROPERTIES LABELS clients TIMEOUT 240)
  # The containerized rig's topology on loopback: nginx routing to three replicas.
  add_test(NAME clients.router
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/router.sh $<TARGET_FILE:gazecast-server>)
  set_tests_properties(clients.router PROPERTIES LABELS clients TIMEOUT 120)
  add_test(NAME clients.docker_recipe
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/docker_recipe.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(clients.docker_recipe PROPERTIES LABELS clients TIMEOUT 60)

  # Containers tier: the images built and the rig (docker/compose.yaml) and the Kubernetes
  # manifests (deploy/kubernetes) run in containers. Skipped (77) without a container
  # engine; alone, since building the images takes both cores for minutes.
  add_test(NAME containers.rig
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/containers/rig.sh ${PROJECT_BINARY_DIR}/screenshots)
  add_test(NAME containers.kube
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/containers/kube.sh)
  set_tests_properties(containers.rig containers.kube PROPERTIES
    LABELS containers TIMEOUT 2400 RUN_SERIAL ON SKIP_RETURN_CODE 77)
  set_tests_properties(containers.kube PROPERTIES DEPENDS containers.rig)
endif()

if(GAZECAST_FUZZ)
  add_subdirectory(fuzz)
endif()
