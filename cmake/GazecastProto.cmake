# gazecast_proto_library(TARGET IMPORT_DIR PROTO...): an object library of the C++ messages
# and gRPC stubs generated from PROTO files under IMPORT_DIR (which must be the calling
# directory, so that outputs keep their package layout: gen/PACKAGE/NAME.pb.h), position
# independent so that the client library that ships them can go into a shared plugin.
# Generated code gets none of the project's warning flags.
function(gazecast_proto_library target import_dir)
  set(_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
  file(MAKE_DIRECTORY ${_gen})
  add_library(${target} OBJECT ${ARGN})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(${target} PUBLIC protobuf::libprotobuf gRPC::grpc++)
  target_include_directories(${target} SYSTEM PUBLIC $<BUILD_INTERFACE:${_gen}>)
  protobuf_generate(TARGET ${target} LANGUAGE cpp IMPORT_DIRS ${import_dir} PROTOC_OUT_DIR ${_gen})
  protobuf_generate(TARGET ${target} LANGUAGE grpc IMPORT_DIRS ${import_dir} PROTOC_OUT_DIR ${_gen}
                    GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                    PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>")
endfunction()
