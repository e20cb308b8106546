#!/usr/bin/env bash
# slipnav-flight is the rover's program only: its symbols hold no simulator, replay, training,
# planning, plotting or evaluation code (namespaces and classes of those sim_io/ libraries; PNG
# writing stays: the run records its images), and it
# checks the shipped rover.yaml with --check (exit 0) and refuses a broken one (exit 2).
#   check_flight_binary.sh SLIPNAV_FLIGHT ROVER_YAML OUT_DIR
set -euo pipefail
bin=$1 yaml=$2 out=$3
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
nm -C "$bin" > "$out/symbols.txt" || fail "nm failed on $bin"
[[ $(wc -l < "$out/symbols.txt") -gt 1000 ]] || fail "too few symbols in $bin: is it stripped?"
grep -q 'slipnav::FlightSystem::init' "$out/symbols.txt" || fail "no FlightSystem in $bin"
forbidden='slipnav::(sim|replay|report|planning|slip_tools|stereo_tools|terrain_tools)::|StreamPlayer|Simulator|TerrainTraining|run_demo|run_replay|run_simulate|cv::StereoSGBM'
if grep -E "$forbidden" "$out/symbols.txt" > "$out/forbidden.txt"; then
  head -20 "$out/forbidden.txt"
  fail "$(wc -l < "$out/forbidden.txt") ground-side symbols in $bin"
fi
"$bin" --config "$yaml" --check || fail "--check refused the shipped $yaml"
sed 's/^tick_hz:.*/tick_hz: -5/' "$yaml" > "$out/broken.yaml"
set +e
"$bin" --config "$out/broken.yaml" --check
rc=$?
set -e
[[ $rc -eq 2 ]] || fail "--check accepted a broken configuration (exit $rc)"
echo "slipnav-flight: $(wc -l < "$out/symbols.txt") symbols, none ground-side; --check ok on $yaml"
