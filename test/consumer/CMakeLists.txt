# SPDX-License-Identifier: Apache-2.0
# A downstream project: links every exported target from an install prefix and reads the
# simulator's URDFs and scenarios from the installed data directory (${mobidock_DATA_DIR}).
cmake_minimum_required(VERSION 3.16)
project(mobidock_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(mobidock 0.1 REQUIRED)
if(NOT DEFINED mobidock_DATA_DIR)
  message(FATAL_ERROR "the mobidock config does not set mobidock_DATA_DIR")
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mobidock::core mobidock::io mobidock::sim)
target_compile_definitions(consumer PRIVATE CONSUMER_DATA_DIR="${mobidock_DATA_DIR}")
