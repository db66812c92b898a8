#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs what is missing, builds the mobidock package with colcon (the ROS layer too when
# catkin is installed, which install_deps.sh does), and runs every test with ctest, which
# prints "N% tests passed, N tests failed out of N". Exits non-zero on any failure.
#   launch_scripts/run_tests.sh            (MOBIDOCK_JOBS=N to change the parallelism, default 2)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PYENV_VERSION=system   # Debian's python3 sees the ROS Python modules; pyenv's does not
jobs="${MOBIDOCK_JOBS:-2}"

launch_scripts/install_deps.sh

ws="$root/build/ws"
MAKEFLAGS="-j$jobs" colcon --log-base "$ws/log" build \
  --base-paths "$root" --build-base "$ws/build" --install-base "$ws/install" \
  --event-handlers console_direct+ \
  --cmake-args -DCMAKE_BUILD_TYPE=Release \
    -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3

# colcon test exits 0 even when tests fail and hides their output: run ctest directly.
ctest --test-dir "$ws/build/mobidock" --output-on-failure -j"$jobs"
