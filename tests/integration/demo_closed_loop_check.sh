#!/usr/bin/env bash
# The demo's closed loop (closed-loop-*/ of `slipnav demo --duration-s 16`, run by demo_rerun.sh):
#   demo_closed_loop_check.sh DEMO_OUT_DIR
set -euo pipefail
demo=$1
# The demo's closed loop (closed-loop-*/: `slipnav sitl` on sandy-slope seed 2 with the models the
# demo learned, here from 16 s traverses): as measured at this duration, the geometric planner
# drives up the sand and gets stuck (70.9 s), the oracle (the simulator's curves) reaches the goal
# (198.2 s); the slip-aware planner with models that drove only 16 s on the slope drives up the
# sand too, but its slip check trips (47 % over 0.6 m), it backs out, marks the place and reaches
# the goal (235.1 s; stuck after 83.6 s without the check: docs/planning.md "Slip check"). Every drive ends
# before its time limit, with a summary, a path.png, no heap after init and no deadline overrun.
key() { sed -nE "s/.*\"$2\": *\"?([^,\"]*)\"?,?$/\1/p" "$demo/closed-loop-$1/summary.json" | head -1; }
for p in geometric slip oracle; do
  [[ -s "$demo/closed-loop-$p/summary.json" && -s "$demo/closed-loop-$p/path.png" ]] ||
    { echo "FAIL: closed-loop-$p: no summary.json or path.png"; exit 1; }
  [[ $(key $p heap_allocations_after_init) == 0 && $(key $p deadline_overruns) == 0 ]] ||
    { echo "FAIL: closed-loop-$p: heap after init $(key $p heap_allocations_after_init), overruns $(key $p deadline_overruns)"; exit 1; }
  [[ $(key $p end_reason) != duration ]] || { echo "FAIL: closed-loop-$p drove until its time limit"; exit 1; }
  echo "closed loop, $p planner: $(key $p end_reason) after $(key $p time_s) s"
done
[[ $(key geometric stuck) == true && $(key geometric reached_goal) == false ]] ||
  { echo "FAIL: closed-loop geometric planner not stuck in the sand ($(key geometric end_reason))"; exit 1; }
[[ $(key oracle reached_goal) == true && $(key oracle stuck) == false ]] ||
  { echo "FAIL: closed-loop oracle did not reach the goal ($(key oracle end_reason))"; exit 1; }
[[ $(key slip reached_goal) == true && $(key slip slip_check_trips) -ge 1 && $(key slip slip_check_back_outs) -ge 1 ]] ||
  { echo "FAIL: closed-loop slip-aware planner with 16 s models: not reached after a slip-check back-out as measured ($(key slip end_reason), $(key slip slip_check_trips) trips)"; exit 1; }
