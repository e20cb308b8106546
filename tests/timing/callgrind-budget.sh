#!/usr/bin/env bash
# Deterministic timing test: counts the instructions of one bracketed cycle with callgrind and
# checks them against a budget [min, max]. The count must also be identical on a second run.
#   callgrind-budget.sh PROBE MODE MIN MAX
set -euo pipefail
probe=$1 mode=$2 min=$3 max=$4
if ! command -v valgrind >/dev/null; then echo "valgrind not installed" >&2; exit 1; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The probe's own exit status is checked (valgrind passes it through): a probe that failed its setup
# or its work must not pass on whatever it counted before it gave up. No one-cycle dump: a failure.
count() {
  local total="" f
  if ! valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file="$work/cg.%p" "$probe" "$mode" \
      >"$work/probe.log" 2>"$work/vg.log"; then
    cat "$work/probe.log" >&2
    tail -5 "$work/vg.log" >&2
    echo "FAIL: the probe '$probe $mode' exited with an error" >&2
    return 1
  fi
  # The totals of the dump made by CALLGRIND_DUMP_STATS_AT (the bracket only).
  for f in "$work"/cg.*; do
    if grep -q "^desc: Trigger: Client Request: one-cycle" "$f"; then
      total=$(awk '/^totals:/ {print $2}' "$f")
    fi
    rm -f "$f"
  done
  if [[ -z $total ]]; then
    echo "FAIL: no one-cycle dump from '$probe $mode'" >&2
    return 1
  fi
  echo "$total"
}
a=$(count) || exit 1
b=$(count) || exit 1
echo "instructions for one $mode cycle: $a (repeat: $b), budget [$min, $max]"
[[ "$a" == "$b" ]] || { echo "FAIL: instruction count not repeatable" >&2; exit 1; }
(( a >= min )) || { echo "FAIL: $a below $min: the cycle did not do its work" >&2; exit 1; }
(( a <= max )) || { echo "FAIL: $a over the budget $max" >&2; exit 1; }
