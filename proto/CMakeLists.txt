# The wire contract, generated into its own target; included as "gazecast/v1/....pb.h".
gazecast_proto_library(gazecast_proto ${CMAKE_CURRENT_SOURCE_DIR}
  gazecast/v1/types.proto gazecast/v1/service.proto)
