# The wire contract, generated into an object library (included as "gazecast/v1/....pb.h")
# that the C++ client library ships inside it (gazecast::client, client_examples/cpp/lib);
# the project's own targets link it through gazecast_proto, as a user's code would.
gazecast_proto_library(gazecast_proto_objects ${CMAKE_CURRENT_SOURCE_DIR}
  gazecast/v1/types.proto gazecast/v1/service.proto)
set(GAZECAST_PROTO_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen CACHE INTERNAL "generated gazecast.v1 code")
add_library(gazecast_proto INTERFACE)
target_link_libraries(gazecast_proto INTERFACE gazecast_client)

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
# Reflection stubs go only into clients (the process test): a binary that also links
# libgrpc++_reflection (as the service does) aborts at start-up (toolchain.md).
gazecast_grpc_proto_stubs(gazecast_reflection_proto grpc/reflection/v1alpha/reflection.proto)
# grpc.reflection.v1, which gRPC 1.51's library does not serve: the server implements it
# (reflection_v1.cpp); no symbol of it is in libgrpc++_reflection, so both can link.
gazecast_grpc_proto_stubs(gazecast_reflection_v1_proto grpc/reflection/v1/reflection.proto)
