# The wire contract, generated into its own target (compiled without the project's
# warning flags). Outputs land in gen/gazecast/v1/, included as "gazecast/v1/....pb.h".

set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${_gen_dir})
add_library(gazecast_proto gazecast/v1/types.proto gazecast/v1/service.proto)
target_link_libraries(gazecast_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(gazecast_proto SYSTEM PUBLIC ${_gen_dir})
protobuf_generate(TARGET gazecast_proto LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${_gen_dir})
protobuf_generate(TARGET gazecast_proto LANGUAGE grpc
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${_gen_dir}
                  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>")
