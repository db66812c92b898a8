# SPDX-License-Identifier: Apache-2.0
add_executable(mobidock_sim_tests
  physics_test.cpp
  allocation_test.cpp
  urdf_test.cpp
  scenario_test.cpp
  trial_test.cpp
  odometry_path_test.cpp
  trial_cli_test.cpp
)
target_link_libraries(mobidock_sim_tests PRIVATE mobidock::sim GTest::gtest_main)
target_compile_options(mobidock_sim_tests PRIVATE ${MOBIDOCK_WARNINGS} ${MOBIDOCK_FAST_MATH_SAFE})
target_compile_definitions(mobidock_sim_tests PRIVATE MOBIDOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MOBIDOCK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../data"
  MOBIDOCK_TRIAL_EXE="$<TARGET_FILE:mobidock_trial>"
  MOBIDOCK_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/mobidock")
add_dependencies(mobidock_sim_tests mobidock_trial)  # trial_cli_test.cpp runs it
gtest_discover_tests(mobidock_sim_tests DISCOVERY_TIMEOUT 60)

# The generated-scenario campaign's bounded run (docs/campaign.md): its own binary, so the
# rest of the simulator suite does not wait for it.
add_executable(mobidock_campaign_tests generated_campaign_test.cpp)
target_link_libraries(mobidock_campaign_tests PRIVATE mobidock::sim GTest::gtest_main)
target_compile_options(mobidock_campaign_tests PRIVATE ${MOBIDOCK_WARNINGS} ${MOBIDOCK_FAST_MATH_SAFE})
target_compile_definitions(mobidock_campaign_tests PRIVATE MOBIDOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(mobidock_campaign_tests DISCOVERY_TIMEOUT 60)
