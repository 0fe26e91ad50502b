# The gRPC adapter, a file per job: auth (tokens, routing key), convert (proto <-> core),
# world_host (a core world on its strand), tick_wire and tick_fanout (ticks to watchers),
# world_registry, the two streaming reactors, the thin handlers (service, and by job
# service_worlds, service_requests, service_watch), the server.
# Checkpoint files on their own: the process tests read them without linking gRPC's
# reflection library a second time.
add_library(gazecast_service_checkpoint checkpoint.cpp)
target_include_directories(gazecast_service_checkpoint PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gazecast_service_checkpoint
  PUBLIC gazecast::core Boost::system PRIVATE gazecast_options)

add_library(gazecast_service
  auth.cpp
  compact_frames.cpp
  convert.cpp
  convert_commands.cpp
  ground_grid.cpp
  log.cpp
  metrics.cpp
  open_calls.cpp
  raw_calls.cpp
  reflection_v1.cpp
  server.cpp
  service.cpp
  service_requests.cpp
  service_watch.cpp
  service_worlds.cpp
  snapshot_stream.cpp
  tick_fanout.cpp
  tick_wire.cpp
  frame_selector.cpp
  watch_composer.cpp
  watch_stream.cpp
  world_host.cpp
  world_registry.cpp)
target_include_directories(gazecast_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gazecast_service
  PUBLIC gazecast::core gazecast_parallel gazecast_service_checkpoint gazecast_proto
         gazecast_reflection_v1_proto
         gRPC::grpc++ Boost::system
         spdlog::spdlog absl::flat_hash_map absl::synchronization
  PRIVATE gRPC::grpc++_reflection gazecast_options)
