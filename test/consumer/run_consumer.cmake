# SPDX-License-Identifier: Apache-2.0
# cmake -P script: install the build tree into a scratch prefix, check that the installed CMake
# files name neither the source nor the build tree nor a library by absolute path, then build
# and run test/consumer against the prefix, and run the installed mobidock_trial on its
# installed data. MOBIDOCK_DATA_DIR is unset throughout, so nothing can point back at the
# source tree.
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
set(link_flags "")
if(SANITIZE)
  set(link_flags "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()
unset(ENV{MOBIDOCK_DATA_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "install into ${prefix} failed: ${rc}")
endif()

# The prefix lies inside the build tree here, so first take it out of the text: what is left
# must not mention either tree, and no dependency may be named by an absolute file path.
file(GLOB_RECURSE cmake_files "${prefix}/*.cmake")
# Under catkin (colcon), catkin_package() also installs its own share/mobidock/cmake/ config for
# catkin consumers; catkin writes the configured install space into it by design (colcon's
# install/, here inside the source tree only because the workspace is under build/). It holds
# no mobidock:: targets, so the check covers mobidock's own export.
list(FILTER cmake_files EXCLUDE REGEX "^${prefix}/share/mobidock/cmake/")
if(NOT cmake_files)
  message(FATAL_ERROR "no CMake files installed under ${prefix}")
endif()
foreach(f IN LISTS cmake_files)
  file(READ "${f}" text)
  string(REPLACE "${prefix}" "<prefix>" text "${text}")
  foreach(tree IN ITEMS "${SOURCE_DIR}" "${BUILD_DIR}")
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} names ${tree}, which a machine without that tree does not have")
    endif()
  endforeach()
  string(REGEX MATCH "[\";]/[^\";]*\\.(so|a)[\";.]" abs_lib "${text}")
  if(abs_lib)
    message(FATAL_ERROR "${f} names a library by absolute path (${abs_lib}); use an imported target")
  endif()
endforeach()
list(LENGTH cmake_files n_cmake)
message(STATUS "consumer: ${n_cmake} installed CMake files name neither tree nor an absolute library path")

execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}/test/consumer" -B "${WORK_DIR}/build" -G "${GENERATOR}"
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release ${link_flags} RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer against ${prefix} failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK_DIR}/build" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed: ${rc}")
endif()
file(MAKE_DIRECTORY "${WORK_DIR}/consumer_out")
execute_process(COMMAND "${WORK_DIR}/build/consumer" "${prefix}" "${WORK_DIR}/consumer_out" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "the consumer failed: ${rc}")
endif()

# The installed executable finds share/mobidock beside its bin/ and plots with the installed
# script: the default scenario, the URDFs, guidance.yaml and plot_trial.py all come from there.
execute_process(COMMAND "${prefix}/bin/mobidock_trial" --help OUTPUT_VARIABLE help RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "mobidock_trial --help failed: ${rc}")
endif()
string(REGEX MATCH "data directory: ([^\n]*) \\(" _ "${help}")
get_filename_component(data_dir "${CMAKE_MATCH_1}" REALPATH)
get_filename_component(real_prefix "${prefix}" REALPATH)
if(NOT data_dir STREQUAL "${real_prefix}/share/mobidock")
  message(FATAL_ERROR "the installed mobidock_trial resolves its data to '${data_dir}', not ${real_prefix}/share/mobidock")
endif()
set(trial_out "${WORK_DIR}/trial_out")
execute_process(COMMAND "${prefix}/bin/mobidock_trial" --out "${trial_out}" WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the installed mobidock_trial did not dock (exit ${rc})")
endif()
foreach(f summary.json timeseries.csv distance.png tracks.png)
  if(NOT EXISTS "${trial_out}/${f}")
    message(FATAL_ERROR "the installed mobidock_trial did not write ${trial_out}/${f}")
  endif()
endforeach()
message(STATUS "consumer: installed mobidock_trial docked with data from ${data_dir}")
