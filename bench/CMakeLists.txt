find_package(benchmark CONFIG REQUIRED)

add_executable(gazecast_bench world_step_bench.cpp)
target_link_libraries(gazecast_bench PRIVATE gazecast::core benchmark::benchmark gazecast_options)

# The service load tool (needs the gRPC service).
if(GAZECAST_BUILD_SERVICE)
  set(_bench_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
  file(MAKE_DIRECTORY ${_bench_gen})
  add_library(gazecast_bench_proto gazecast_bench/raw.proto)
  target_link_libraries(gazecast_bench_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
  target_include_directories(gazecast_bench_proto SYSTEM PUBLIC ${_bench_gen})
  protobuf_generate(TARGET gazecast_bench_proto LANGUAGE cpp
                    IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${_bench_gen})
  protobuf_generate(TARGET gazecast_bench_proto LANGUAGE grpc
                    IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${_bench_gen}
                    GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                    PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>")
  add_executable(load_bench load_bench.cpp)
  target_link_libraries(load_bench PRIVATE gazecast_service gazecast_bench_proto CLI11::CLI11 gazecast_options)
  # GCC 12 at -O3 reports a false -Wrestrict inside std::string (GCC bug 105329).
  target_compile_options(load_bench PRIVATE -Wno-restrict)
endif()
