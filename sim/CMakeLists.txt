# SPDX-License-Identifier: Apache-2.0
# mobidock::sim: the Bullet-based hydrodynamic simulator (core + Bullet + urdfdom).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)  # double precision
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)

add_library(mobidock_sim STATIC
  src/urdf_loader.cpp
  src/body.cpp
  src/contact.cpp
  src/sensors.cpp
  src/scenario.cpp
  src/trial.cpp
  src/trial_output.cpp
)
add_library(mobidock::sim ALIAS mobidock_sim)
set_target_properties(mobidock_sim PROPERTIES EXPORT_NAME sim)
target_include_directories(mobidock_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mobidock_sim PUBLIC mobidock_core mobidock_io
  PRIVATE PkgConfig::BULLET urdfdom::urdfdom_model tinyxml2::tinyxml2)
target_compile_options(mobidock_sim PRIVATE ${MOBIDOCK_WARNINGS} ${MOBIDOCK_FAST_MATH_SAFE})
target_compile_definitions(mobidock_sim PRIVATE MOBIDOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(mobidock_trial apps/trial_main.cpp)
target_link_libraries(mobidock_trial PRIVATE mobidock_sim)
target_compile_options(mobidock_trial PRIVATE ${MOBIDOCK_WARNINGS} ${MOBIDOCK_FAST_MATH_SAFE})
target_compile_definitions(mobidock_trial PRIVATE MOBIDOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS mobidock_trial RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/mobidock/sim)
install(PROGRAMS tools/plot_trial.py DESTINATION ${CMAKE_INSTALL_DATADIR}/mobidock/sim/tools)

# The generated-scenario campaign (docs/campaign.md): generators and runner in the library,
# the scale-out executable beside mobidock_trial.
target_sources(mobidock_sim PRIVATE src/scenario_generator.cpp src/campaign.cpp)
add_executable(mobidock_campaign apps/campaign_main.cpp)
target_link_libraries(mobidock_campaign PRIVATE mobidock_sim)
target_compile_options(mobidock_campaign PRIVATE ${MOBIDOCK_WARNINGS} ${MOBIDOCK_FAST_MATH_SAFE})
install(TARGETS mobidock_campaign RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
