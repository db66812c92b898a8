#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The main job: installs what is missing, builds the ROS-free simulator, runs one headless
# docking trial and writes summary.json, timeseries.csv, distance.png and tracks.png.
#   launch_scripts/run_trial.sh [--scenario FILE] [--guidance pid|mpc] [--seed N] [--out DIR]
# Defaults: sim/scenarios/constant_velocity.yaml, the scenario's law, seed 1,
# results/<scenario>/ under the current directory. Exit code 0 only if the DS docked.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PYENV_VERSION=system
jobs="${MOBIDOCK_JOBS:-2}"

for a in "$@"; do
  case "$a" in
    --ros|--rviz)
      echo "run_trial.sh: $a is not available yet: the ROS layer (roscpp nodes, rviz) has not landed;" \
           "run without it for the headless trial" >&2
      exit 2 ;;
  esac
done

"$root/launch_scripts/install_deps.sh" --core >&2

build="$root/build/trial"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DMOBIDOCK_WITH_ROS=OFF \
    -DMOBIDOCK_BUILD_TESTS=OFF -DMOBIDOCK_BUILD_BENCH=OFF >&2
fi
cmake --build "$build" --target mobidock_trial -j"$jobs" >&2

exec "$build/sim/mobidock_trial" "$@"
