#!/usr/bin/env bash
# Deterministic timing test: counts the instructions of one bracketed cycle with callgrind and
# checks them against a budget [min, max]. The count must also be identical on a second run.
#   callgrind-budget.sh PROBE MODE MIN MAX
set -euo pipefail
probe=$1 mode=$2 min=$3 max=$4
if ! command -v valgrind >/dev/null; then echo "valgrind not installed" >&2; exit 1; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
count() {
  valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file="$work/cg.%p" "$probe" "$mode" >/dev/null 2>"$work/vg.log"
  # Sum the "summary:" lines of the dumps made by CALLGRIND_DUMP_STATS_AT (the bracket only).
  local total=0 f
  for f in "$work"/cg.*; do
    if grep -q "^desc: Trigger: Client Request: one-cycle" "$f"; then
      total=$(awk '/^totals:/ {print $2}' "$f")
    fi
    rm -f "$f"
  done
  echo "$total"
}
a=$(count)
b=$(count)
echo "instructions for one $mode cycle: $a (repeat: $b), budget [$min, $max]"
[[ "$a" == "$b" ]] || { echo "FAIL: instruction count not repeatable" >&2; exit 1; }
(( a >= min )) || { echo "FAIL: $a below $min: the cycle did not do its work" >&2; exit 1; }
(( a <= max )) || { echo "FAIL: $a over the budget $max" >&2; exit 1; }
