#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The acceptance loop of issue #10 item 1: every stress scenario, both close-range laws,
# seeds FIRST..LAST; prints docked/total per case and law, and the other outcomes (with
# contacts). Usage:
#   launch_scripts/stress_trials.sh [--build DIR] [--seeds N] [--odometry ukf|truth] [SCENARIO.yaml...]
# Defaults: build-core, seeds 1..50, ukf odometry, sim/scenarios/stress/*.yaml.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build-core"
seeds=50
odometry=ukf
scenarios=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --odometry) odometry="$2"; shift 2 ;;
    *) scenarios+=("$1"); shift ;;
  esac
done
[[ ${#scenarios[@]} -gt 0 ]] || scenarios=("$here"/sim/scenarios/stress/*.yaml)
trial="$build/sim/mobidock_trial"
[[ -x "$trial" ]] || { echo "no $trial: build the mobidock_trial target first" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for sc in "${scenarios[@]}"; do
  for law in pid mpc; do
    docked=0; other=""; contacts=0
    for ((seed = 1; seed <= seeds; ++seed)); do
      rc=0
      "$trial" --scenario "$sc" --seed "$seed" --guidance "$law" --odometry "$odometry" --no-plot --out "$out/run" >/dev/null 2>&1 || rc=$?
      outcome=$(sed -n 's/^  "outcome": "\(.*\)",$/\1/p' "$out/run/summary.json" 2>/dev/null || true)
      steps=$(sed -n 's/^  "contact_steps": \([0-9]*\),$/\1/p' "$out/run/summary.json" 2>/dev/null || true)
      [[ "${steps:-0}" -gt 0 ]] && contacts=$((contacts + 1))
      if [[ $rc -eq 0 ]]; then
        docked=$((docked + 1))
      else
        other+=" seed$seed=${outcome:-rc$rc}"
      fi
    done
    printf '%-28s %-4s %-5s docked %2d/%d  with contact %2d%s\n' "$(basename "$sc" .yaml)" "$law" "$odometry" \
      "$docked" "$seeds" "$contacts" "${other:+ ; not docked:$other}"
  done
done
