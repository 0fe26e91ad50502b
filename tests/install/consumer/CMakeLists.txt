# A program outside gazecast's build that uses the installed C++ client library, as an engine
# plugin would: only find_package(gazecast). Built by tests/install/cpp_install.sh.
cmake_minimum_required(VERSION 3.25)
project(gazecast_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(gazecast CONFIG REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE gazecast::client)
