# gazecast::client, the C++ client library: the channel and token helper, the compact-frame
# decoder and the frame player (R35), with the generated gazecast.v1 messages and stubs
# inside it. `cmake --install` installs it as the CMake package `gazecast`
# (find_package(gazecast CONFIG REQUIRED), target gazecast::client) and the pkg-config
# module gazecast-client, for engine plugins and other programs outside this build.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

add_library(gazecast_client STATIC src/frame_player.cpp $<TARGET_OBJECTS:gazecast_proto_objects>)
add_library(gazecast::client ALIAS gazecast_client)
add_dependencies(gazecast_client gazecast_proto_objects)
set_target_properties(gazecast_client PROPERTIES
  OUTPUT_NAME gazecast-client EXPORT_NAME client POSITION_INDEPENDENT_CODE ON)
target_include_directories(gazecast_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(gazecast_client SYSTEM PUBLIC $<BUILD_INTERFACE:${GAZECAST_PROTO_GEN_DIR}>)
target_link_libraries(gazecast_client
  PUBLIC protobuf::libprotobuf gRPC::grpc++
  PRIVATE $<BUILD_INTERFACE:gazecast_options>)

set(_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/gazecast)
install(TARGETS gazecast_client EXPORT gazecast-targets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/gazecast DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${GAZECAST_PROTO_GEN_DIR}/gazecast/v1/types.pb.h
              ${GAZECAST_PROTO_GEN_DIR}/gazecast/v1/service.pb.h
              ${GAZECAST_PROTO_GEN_DIR}/gazecast/v1/service.grpc.pb.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gazecast/v1)
# The contract itself, for engines that generate their own code from it.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/proto/gazecast DESTINATION ${CMAKE_INSTALL_DATADIR}/gazecast/proto
        FILES_MATCHING PATTERN "*.proto")
install(EXPORT gazecast-targets NAMESPACE gazecast:: DESTINATION ${_cmake_dir})
configure_package_config_file(gazecast-config.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/gazecast-config.cmake INSTALL_DESTINATION ${_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gazecast-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gazecast-config.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/gazecast-config-version.cmake
        DESTINATION ${_cmake_dir})
# Relocatable: the prefix is found from the .pc file's own place (cmake --install --prefix).
file(RELATIVE_PATH GAZECAST_PC_TO_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
configure_file(gazecast-client.pc.in ${CMAKE_CURRENT_BINARY_DIR}/gazecast-client.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gazecast-client.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
