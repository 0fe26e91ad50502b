# Python stubs of gazecast.v1, generated at build time into gen/ (protoc's Python output
# and Debian's grpc_python_plugin), for the scripts here run with Debian's python3-grpcio.
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(_protos gazecast/v1/types.proto gazecast/v1/service.proto)
set(_outputs ${_gen}/gazecast/v1/types_pb2.py ${_gen}/gazecast/v1/service_pb2.py
             ${_gen}/gazecast/v1/service_pb2_grpc.py)
add_custom_command(
  OUTPUT ${_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND protobuf::protoc --proto_path=${PROJECT_SOURCE_DIR}/proto --python_out=${_gen}
          --grpc_out=${_gen} --plugin=protoc-gen-grpc=${GRPC_PYTHON_PLUGIN} ${_protos}
  DEPENDS ${PROJECT_SOURCE_DIR}/proto/gazecast/v1/types.proto
          ${PROJECT_SOURCE_DIR}/proto/gazecast/v1/service.proto
  COMMENT "Python stubs of gazecast.v1"
  VERBATIM)
add_custom_target(gazecast_python_stubs ALL DEPENDS ${_outputs})
