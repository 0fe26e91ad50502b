# libFuzzer targets (-DGAZECAST_FUZZ=ON, Clang): the scene parser, every request type's
# path into a live world, and command streams against R15 and determinism. Each runs in
# ctest for GAZECAST_FUZZ_SECONDS over its seed corpus in corpus/NAME and the inputs that
# once failed in regressions/NAME (both read only: new inputs go to a scratch directory);
# scripts/fuzz.sh runs them for longer.
set(GAZECAST_FUZZ_SECONDS 60 CACHE STRING "How long ctest runs each fuzz target")

# gazecast_fuzz_target(NAME LIBRARIES... [FLAGS libFuzzer flags...])
function(gazecast_fuzz_target name)
  cmake_parse_arguments(PARSE_ARGV 1 fuzz "" "" "FLAGS")
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ../support ${PROJECT_SOURCE_DIR}/server/core/src)
  target_link_libraries(${name} PRIVATE ${fuzz_UNPARSED_ARGUMENTS} gazecast_options)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:${name}>
                   ${GAZECAST_FUZZ_SECONDS} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name} -- ${fuzz_FLAGS})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz
                       TIMEOUT ${GAZECAST_FUZZ_SECONDS}0)  # ten times its budget
endfunction()

gazecast_fuzz_target(scene_fuzzer gazecast_scene)
# Streams of up to 256 bytes (the setup takes some 50, each command 5-12): long enough for
# every interleaving of two or three requests and actions, short enough for hundreds of
# runs a second.
gazecast_fuzz_target(sequence_fuzzer gazecast::core FLAGS -max_len=256)
if(GAZECAST_BUILD_SERVICE)
  gazecast_fuzz_target(request_fuzzer gazecast_service)
endif()

# The seed corpora's writer (run by hand when the formats change; see seed_writer.cpp).
if(GAZECAST_BUILD_SERVICE)
  add_executable(seed_writer seed_writer.cpp)
  target_include_directories(seed_writer PRIVATE ../support ${PROJECT_SOURCE_DIR}/server/core/src)
  target_link_libraries(seed_writer PRIVATE gazecast_service gazecast_scene_calls gazecast_options)
endif()
