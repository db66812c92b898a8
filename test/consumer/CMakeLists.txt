# SPDX-License-Identifier: Apache-2.0
# A downstream project: onboard software that links only the ROS-free core.
cmake_minimum_required(VERSION 3.16)
project(mobidock_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(mobidock 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mobidock::core)
