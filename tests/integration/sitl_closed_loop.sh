#!/usr/bin/env bash
# Closed loop (`slipnav sitl`): the flight software's planner, path follower and CAN drive commands
# drive the simulated rover on the sandy-slope terrain. A terrain classifier is trained from a
# 16 s traverse first (the planner classifies what it sees with it). Then, stereo at 1 Hz:
#  - geometric planner, goal over the sand ridge: drives up it and gets stuck (as measured: the
#    simulator's rule), STOP never needed; DRIVE_CMD frames of the flight software in can.log;
#  - slip-aware planner with the simulator's own curves (oracle), goal beside the sand: reached;
#  - the same short drive twice: byte-identical outputs;
#  - the oracle drive again with the rover's own VO poses (--pose-source vo, told only its start):
#    reached too, without heap or deadline overruns, and without stopping for stale poses between
#    VO frames (the propagated pose);
#  - bad input: a goal outside the map, --save-models without --learn, --pose-source wheel are
#    refused (exit 2, nothing written); a goal on the ridge top that no traversable path
#    reaches is not reached and the run ends (planner STOP event or the simulator's stuck rule).
#   sitl_closed_loop.sh SLIPNAV OUT_DIR
set -euo pipefail
slipnav=$1 out=$2
rm -rf "$out"
mkdir -p "$out/models"
key() { sed -nE "s/.*\"$2\": *\"?([^,\"]*)\"?,?$/\1/p" "$1/summary.json" | head -1; }
fail() { echo "FAIL: $*"; exit 1; }

"$slipnav" simulate --scenario sandy-slope --seed 5 --duration-s 16 --out "$out/train" >"$out/train.log" 2>&1 ||
  { cat "$out/train.log"; fail "simulate"; }
"$slipnav" train-sim-terrain --streams "$out/train" --out "$out/models/terrain.model" >>"$out/train.log" 2>&1 ||
  { cat "$out/train.log"; fail "train-sim-terrain"; }
rm -rf "$out/train"

sitl() { local dir=$1; shift; "$slipnav" sitl --scenario sandy-slope --seed 3 --models "$out/models" --camera-hz 1 \
  --no-images --out "$out/$dir" "$@" >"$out/$dir.log" 2>&1 || { cat "$out/$dir.log"; fail "sitl $dir"; }; }

sitl geometric --planner geometric --goal 3,0 --duration-s 150
[[ $(key "$out/geometric" stuck) == true ]] || fail "geometric planner over the sand ridge: not stuck ($(key "$out/geometric" end_reason))"
[[ $(key "$out/geometric" reached_goal) == false ]] || fail "geometric planner reached a goal behind the ridge"
grep -q ' 100#' "$out/geometric/can.log" || fail "no DRIVE_CMD (0x100) from the flight software in can.log"
[[ -s "$out/geometric/path.png" ]] || fail "no path.png"

sitl oracle --planner oracle --goal=-6,7.5 --duration-s 150
[[ $(key "$out/oracle" reached_goal) == true ]] || fail "slip-aware (oracle) planner did not reach the goal ($(key "$out/oracle" end_reason))"
[[ $(key "$out/oracle" stuck) == false ]] || fail "slip-aware (oracle) planner stuck"
sitl oracle_vo --planner oracle --goal=-6,7.5 --duration-s 150 --pose-source vo
[[ $(key "$out/oracle_vo" pose_source) == vo ]] || fail "oracle_vo: pose source $(key "$out/oracle_vo" pose_source)"
[[ $(key "$out/oracle_vo" reached_goal) == true ]] ||
  fail "slip-aware (oracle) planner on VO poses did not reach the goal ($(key "$out/oracle_vo" end_reason))"
# Between VO poses (1 Hz here) the follower reads the pose propagated by the wheels and the IMU:
# measured 2 follower stops (the first plan, the goal) and 56.9 s; 140 stops and 139 s before it.
stops=$(grep -c 'path_follower.stop' "$out/oracle_vo/events.log" || true)
[[ $stops -le 5 ]] || fail "oracle_vo: $stops path_follower.stop events (stale poses between VO frames?)"
t=$(key "$out/oracle_vo" time_s)
[[ ${t%.*} -lt 90 ]] || fail "oracle_vo: goal reached only after $t s"
for d in geometric oracle oracle_vo; do
  [[ $(key "$out/$d" heap_allocations_after_init) == 0 ]] || fail "$d: heap allocations after init"
  [[ $(key "$out/$d" deadline_overruns) == 0 ]] || fail "$d: deadline overruns"
  [[ $(key "$out/$d" replans) -gt 10 ]] || fail "$d: too few replans"
done

# Determinism: the same short drive twice.
sitl rerun1 --planner slip --duration-s 12
sitl rerun2 --planner slip --duration-s 12
(cd "$out/rerun1" && find . -type f -print0 | sort -z | xargs -0 sha256sum) >"$out/m1.txt"
(cd "$out/rerun2" && find . -type f -print0 | sort -z | xargs -0 sha256sum) >"$out/m2.txt"
[[ $(wc -l <"$out/m1.txt") -ge 8 ]] || fail "the short drive wrote almost nothing"
diff "$out/m1.txt" "$out/m2.txt" || fail "two identical sitl runs differ (files above)"

# Bad input: refused, nothing written.
refused() { local dir=$1; shift; set +e; "$slipnav" sitl --scenario sandy-slope --models "$out/models" --out "$out/$dir" "$@" \
  >"$out/$dir.log" 2>&1; local rc=$?; set -e; [[ $rc == 2 ]] || { cat "$out/$dir.log"; fail "$dir: exit $rc, not 2"; };
  [[ ! -e "$out/$dir" ]] || fail "$dir: wrote $out/$dir"; }
refused goal_outside --goal 100,0
refused save_no_learn --save-models "$out/m"
refused wheel_pose --pose-source wheel
refused bad_goal --goal 3

# An unreachable goal (the ridge top: every way up is lethal slip). The far side is never seen, so
# no proof of "no path" exists.
sitl unreachable --planner oracle --goal 0,0 --duration-s 150
[[ $(key "$out/unreachable" reached_goal) == false ]] || fail "reached an unreachable goal"
# Measured: the rover dithers before the ridge (moves back and forth), which the onboard
# progress monitor (20 s displacement window) does not catch; the simulator's no-progress rule
# (30 s) ends the run then. Either way it must end, not reached, well before the time limit.
end=$(key "$out/unreachable" end_reason)
grep -qE 'planner.no_progress|planner.no_path' "$out/unreachable/events.log" || [[ $end == stuck:* ]] ||
  fail "unreachable goal: neither a planner STOP event nor the stuck rule ($end)"
t=$(key "$out/unreachable" time_s)
[[ ${t%.*} -lt 140 ]] || fail "unreachable goal: drove until the time limit ($t s)"
echo "sitl closed loop: geometric $(key "$out/geometric" end_reason) after $(key "$out/geometric" time_s) s;" \
  "oracle reached in $(key "$out/oracle" time_s) s; unreachable: $(key "$out/unreachable" end_reason); re-run identical"
