#!/usr/bin/env bash
# Integration test of `slipnav run`: (1) a bad config is refused before anything starts, naming the
# key; (2) the shipped default config passes --check, and the flight program refuses to initialise
# without its models, naming the key; (3) a (reference-program) run stopped by SIGTERM exits 0 with
# summary.json, telemetry.csv and events.log flushed and zero heap allocations after init.
#   check_run.sh SLIPNAV OUT_DIR DEFAULT_ROVER_YAML
set -euo pipefail
slipnav=$1 out=$2 default_yaml=$3
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }
# A config written here gets its checksum line (the verdict is each phase's: some are meant to fail).
stamp() { "$slipnav" run --config "$1" --stamp >/dev/null 2>&1 || true; grep -q '^# crc32: ' "$1" || fail "$1 not stamped"; }

# refused NAME PATTERN: `slipnav run` on OUT/NAME.yaml exits 2 before anything starts, saying PATTERN.
refused() {
  set +e
  "$slipnav" run --config "$out/$1.yaml" --out "$out/rec" 2>"$out/$1.err"
  local rc=$?
  set -e
  [[ $rc -eq 2 ]] || fail "$1: exit $rc, expected 2"
  grep -q "$2" "$out/$1.err" || fail "$1: the message does not say '$2': $(cat "$out/$1.err")"
  [[ ! -e $out/rec ]] || fail "$1: something started (record dir created)"
  echo "refusal: $(cat "$out/$1.err")"
}

# A file without its checksum line (or edited since) is refused.
printf 'tick_hz: 100\n' >"$out/unstamped.yaml"
refused unstamped "the last line is not '# crc32:"
# A bad value is refused naming the key.
printf 'tick_hz: 100\ncan:\n  interface: ""\n' >"$out/bad.yaml"
stamp "$out/bad.yaml"
refused bad "key 'can.interface'"

"$slipnav" run --config "$default_yaml" --check >/dev/null || fail "the shipped rover.yaml fails --check"

# The flight program (the default) refuses to initialise without its models, naming the key.
printf 'record:\n  out_dir: %s/rec\n  run_name: nomodels\nrealtime:\n  fifo_priority: 0\n  lock_memory: false\n' "$out" >"$out/nomodels.yaml"
stamp "$out/nomodels.yaml"
set +e
"$slipnav" run --config "$out/nomodels.yaml" 2>"$out/nomodels.err"
rc=$?
set -e
[[ $rc -eq 2 ]] || fail "flight program without models: exit $rc, expected 2 (refused configuration)"
grep -q "key 'models.terrain'" "$out/nomodels.err" || fail "no models: message does not name the key: $(cat "$out/nomodels.err")"
echo "flight refusal: $(cat "$out/nomodels.err")"

cat >"$out/good.yaml" <<YAML
realtime:
  fifo_priority: 0
  lock_memory: false
record:
  out_dir: $out/rec
  run_name: sigterm
  telemetry_period_s: 0.2
arena_bytes: 1048576
YAML
stamp "$out/good.yaml"
"$slipnav" run --config "$out/good.yaml" --program reference >"$out/run.log" 2>&1 &
pid=$!
# Readiness, not a fixed delay: on a loaded machine start-up alone can take over a second. Wait (up
# to 30 s) for the "running:" line, then let it run 1.5 s of wall time (>= 50 cycles at 100 Hz).
for ((i = 0; i < 300; ++i)); do
  grep -q 'slipnav run: running:' "$out/run.log" 2>/dev/null && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
grep -q 'slipnav run: running:' "$out/run.log" || { cat "$out/run.log"; kill -KILL "$pid" 2>/dev/null; fail "not running after 30 s"; }
sleep 1.5
kill -TERM "$pid"
set +e
wait "$pid"
rc=$?
set -e
cat "$out/run.log"
[[ $rc -eq 0 ]] || fail "run stopped by SIGTERM exited $rc"
summary=$out/rec/sigterm/summary.json
[[ -f $summary ]] || fail "no summary.json"
grep -q '"stop_reason": "SIGTERM"' "$summary" || fail "stop_reason: $(cat "$summary")"
grep -q '"heap_allocations_after_init": 0,' "$summary" || fail "heap after init: $(cat "$summary")"
grep -q '"heap_counting_active": true' "$summary" || fail "counting inactive: $(cat "$summary")"
cycles=$(sed -n 's/.*"cycles": \([0-9]*\).*/\1/p' "$summary")
((cycles >= 50)) || fail "only $cycles cycles in 1.5 s after start-up"
lines=$(wc -l <"$out/rec/sigterm/telemetry.csv")
((lines >= 4)) || fail "telemetry.csv has $lines lines"
[[ -f $out/rec/sigterm/events.log ]] || fail "no events.log"
echo "run: $cycles cycles, telemetry $lines lines, clean SIGTERM stop"
