#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The generated-scenario campaign (docs/campaign.md): builds mobidock_campaign, runs N
# generated cases (valid and invalid scenarios) in shards over the machine's cores, under
# nice, and adds the shards up into one summary.json.
#   launch_scripts/run_campaign.sh [--cases N] [--base-seed S] [--valid-fraction F]
#                                  [--odometry ukf|truth] [--shard N] [--out DIR]
# Defaults: 10000 cases, base seed 1, valid fraction 0.3, the scenarios' odometry (ukf),
# 250 cases a shard, results/campaign/. Parallel workers: MOBIDOCK_JOBS (default: nproc),
# with GNU parallel when it is installed, else xargs -P. The build directory is
# MOBIDOCK_BUILD_DIR (default build/campaign). Writes DIR/summary.json (counts), DIR/cases.csv
# (one line per case) and DIR/violations/case_<i>.yaml (every case that broke a property,
# as a scenario file mobidock_trial can run). Exit code: 0 no property violated, 3 some case
# violated one, 1 a shard failed, 2 bad usage.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PYENV_VERSION=system

cases=10000 seed=1 fraction=0.3 odometry="" shard=250 out="results/campaign"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --cases) cases="$2"; shift 2 ;;
    --base-seed) seed="$2"; shift 2 ;;
    --valid-fraction) fraction="$2"; shift 2 ;;
    --odometry) odometry="$2"; shift 2 ;;
    --shard) shard="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '3,15p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "run_campaign.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for v in "$cases" "$shard"; do
  if ! [[ "$v" =~ ^[0-9]+$ ]] || [[ "$v" -eq 0 ]]; then
    echo "run_campaign.sh: --cases and --shard must be positive integers, got '$v'" >&2
    exit 2
  fi
done
jobs="${MOBIDOCK_JOBS:-$(nproc)}"

"$root/launch_scripts/install_deps.sh" --core >&2
build="${MOBIDOCK_BUILD_DIR:-$root/build/campaign}"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DMOBIDOCK_WITH_ROS=OFF \
    -DMOBIDOCK_BUILD_TESTS=OFF -DMOBIDOCK_BUILD_BENCH=OFF >&2
fi
nice cmake --build "$build" --target mobidock_campaign -j"$jobs" >&2
bin="$build/sim/mobidock_campaign"

rm -rf "$out/shards" "$out/violations"
mkdir -p "$out/shards" "$out/violations"
list="$out/shards/list.txt"
for ((first = 0; first < cases; first += shard)); do
  n=$((cases - first < shard ? cases - first : shard))
  echo "$first $n"
done > "$list"
common=(--base-seed "$seed" --valid-fraction "$fraction")
if [[ -n "$odometry" ]]; then common+=(--odometry "$odometry"); fi

start=$EPOCHREALTIME
# A shard that found violations exits 3; that is a result, not a failure: the merge counts it.
# A shard that failed leaves no cases.csv, and the merge then fails naming it.
export CAMPAIGN_BIN="$bin" CAMPAIGN_OUT="$out" CAMPAIGN_ARGS="${common[*]}"
worker='nice -n 10 "$CAMPAIGN_BIN" $CAMPAIGN_ARGS --first "$0" --count "$1" --out "$CAMPAIGN_OUT/shards/$0" > /dev/null'
shards=$(wc -l < "$list")
if command -v parallel > /dev/null; then
  echo "run_campaign.sh: $cases cases in $shards shards, GNU parallel -j $jobs" >&2
  parallel -j "$jobs" --colsep ' ' sh -c "$worker" {1} {2} :::: "$list" || true
else
  echo "run_campaign.sh: $cases cases in $shards shards, xargs -P $jobs" >&2
  xargs -P "$jobs" -n 2 sh -c "$worker" < "$list" || true
fi
wall=$(awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }')

csvs=()
while read -r first n; do csvs+=("$out/shards/$first/cases.csv"); done < "$list"
set +e
"$bin" --merge "$out" "${csvs[@]}" > /dev/null
rc=$?
set -e
if [[ $rc -ne 0 && $rc -ne 3 ]]; then exit 1; fi
{ head -n 1 "${csvs[0]}"; for f in "${csvs[@]}"; do tail -n +2 "$f"; done; } > "$out/cases.csv"
find "$out/shards" -name 'case_*.yaml' -exec cp {} "$out/violations/" \;
echo "run_campaign.sh: $cases cases in ${wall} s wall with $jobs workers -> $out/{summary.json,cases.csv,violations/}" >&2
python3 - "$out/summary.json" "$wall" <<'EOF' >&2 || true
import json, sys
d = json.load(open(sys.argv[1]))
print("  valid %d: %s" % (d["valid_cases"], d["valid_outcomes"]))
print("  invalid %d: %s" % (d["invalid_cases"], d["invalid_outcomes"]))
print("  property violations: %d; largest step %.0f us (case %d); most replays in one step %d (case %d)" % (
    d["property_violations"], d["max_step_wall_us"], d["max_step_wall_case"], d["max_step_replays"], d["max_step_replays_case"]))
EOF
exit $rc
