# The gRPC adapter: proto <-> core conversion, world hosts, the service, the server.


add_library(gazecast_service
  convert.cpp
  log.cpp
  metrics.cpp
  world_host.cpp
  service.cpp
  server.cpp)
target_include_directories(gazecast_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gazecast_service
  PUBLIC gazecast::core gazecast_proto gRPC::grpc++ Boost::system spdlog::spdlog
  PRIVATE gRPC::grpc++_reflection gazecast_options)
