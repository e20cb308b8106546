#!/usr/bin/env bash
# Regenerates docs/resources.md: static memory per component and in total, binary sizes per
# architecture, and callgrind instruction counts per scheduler cycle for each component.
#   toolchain/resource-figures.sh [HOST_BUILD_DIR] [OUT_MD]     (make resources)
# HOST_BUILD_DIR defaults to build/host; binary sizes are read from every build/cross-* that holds a
# bin/slipnav. What is measured is listed in toolchain/resources.conf (data-driven).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/host}
out_md=${2:-$root/docs/resources.md}
conf=$root/toolchain/resources.conf
slipnav=$build/bin/slipnav
[[ -x $slipnav ]] || { echo "resource-figures: no $slipnav (make build first)" >&2; exit 1; }
command -v valgrind >/dev/null || { echo "resource-figures: valgrind missing" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/rover.yaml" <<YAML
realtime:
  fifo_priority: 0
  lock_memory: false
record:
  out_dir: $work/rec
YAML
"$slipnav" run --config "$work/rover.yaml" --stamp >/dev/null

# Parses one program's summary.json (static memory per component) and callgrind output (inclusive
# instructions of every Class::on_step and of Scheduler::run_next_tick) into the two tables.
cat >"$work/parse.py" <<PY
import sys
sys.path.insert(0, "$root/toolchain")
PY
cat >>"$work/parse.py" <<'PY'
import json, re, sys
from callgrind_costs import inclusive_costs, on_step_costs
label, span, summary_path, cg_path, memory_md, cycles_md = sys.argv[1:]
s = json.load(open(summary_path))
with open(memory_md, "a") as f:
    f.write(f"\n### Program `{label}` ({s['cycles']} cycles, {s['program']})\n\n")
    f.write("| component | object bytes | arena bytes | total bytes |\n|---|---:|---:|---:|\n")
    for c in s["components"]:
        f.write(f"| {c['name']} | {c['object_bytes']} | {c['arena_bytes']} | {c['object_bytes'] + c['arena_bytes']} |\n")
    f.write(f"| **components** | | | **{s['components_static_bytes']}** |\n")
    f.write(f"| **topology total** (components + the topology's tables) | | | **{s['static_memory_bytes']}** |\n")
    if "terrain_classifier_bytes" in s:
        f.write(f"| terrain classifier (model + tables, its own init arena) | | | {s['terrain_classifier_bytes']} |\n")
        f.write(f"| **total** | | | **{s['static_memory_bytes'] + s['terrain_classifier_bytes']}** |\n")
calls, cost = inclusive_costs(cg_path)
rows = [(name, n, ir) for name, (n, ir) in on_step_costs(calls, cost).items()]
tick = [(calls[f], cost[f]) for f in calls if re.match(r"slipnav::Scheduler::run_next_tick\(\)", f)]
with open(cycles_md, "a") as f:
    f.write(f"\n### Program `{label}` ({span}, {s['cycles']} ticks)\n\n")
    f.write("| component (class) | steps | instructions per step | total instructions |\n|---|---:|---:|---:|\n")
    for name, n, ir in sorted(rows):
        f.write(f"| {name} | {n} | {ir // n} | {ir} |\n")
    if tick:
        n, ir = tick[0]
        f.write(f"| **scheduler tick** (all members + scheduler) | {n} | {ir // n} | {ir} |\n")
# The deterministic timing model (a member's simulated cost = units used x ns per unit) against the
# instructions measured per unit, at 1 instruction per ns (components/flight/FlightSystem.hpp).
classes = {"perception": "PerceptionStage", "map": "ElevationMap", "patch_index": "MapCellIndex",
           "slip_prediction": "SlipPredictionStage"}
byclass = {name: (n, ir) for name, n, ir in rows}
cal = []
for m in s.get("schedule", []):
    cls = classes.get(m["name"])
    if cls in byclass and m["ns_per_unit"] > 0 and m["total_units"] > 0:
        n, ir = byclass[cls]
        cal.append((m["name"], m["work_units"], m["ns_per_unit"], m["total_units"], ir / m["total_units"],
                    m["budget_ns"], m["max_units"]))
if cal:
    with open(cycles_md, "a") as f:
        f.write(f"\n#### Cost model check (`{label}`)\n\n")
        f.write("A member's simulated cost on the replay clock is the work units it used times its ns per unit; "
                "the measured figure is callgrind's instructions of all its runs over the units it used "
                "(at 1 instruction per ns, the model's ~1 GIPS core). Ratio > 1: the model is optimistic.\n\n")
        f.write("| member | work units per run | model ns per unit | units used | measured instructions per unit | ratio | "
                "worst run at the measured rate (ms) | time budget (ms) |\n|---|---:|---:|---:|---:|---:|---:|---:|\n")
        for name, wu, npu, tot, ipu, budget, mx in cal:
            f.write(f"| {name} | {wu} | {npu} | {tot} | {ipu:.0f} | {ipu / npu:.2f} | {mx * ipu / 1e6:.2f} | {budget / 1e6:.1f} |\n")
PY

memory_md=$work/memory.md
cycles_md=$work/cycles.md
: >"$memory_md"
: >"$cycles_md"
notes=()

# --- programs: memory from summary.json, instructions per on_step from callgrind -----------------
while read -r kind label a b; do
  [[ -z ${kind:-} || $kind == \#* ]] && continue
  case "$kind" in
    program)
      if ! "$slipnav" run --config "$work/rover.yaml" --program "$a" --check >/dev/null 2>&1 ||
         ! "$slipnav" run --config "$work/rover.yaml" --program "$a" --sim-clock --duration-s 0.01 \
           --run-name "probe-$label" >/dev/null 2>&1; then
        notes+=("program \`$a\` ($label): not available in this build, skipped")
        continue
      fi
      "$slipnav" run --config "$work/rover.yaml" --program "$a" --sim-clock --duration-s 2 \
        --run-name "mem-$label" >/dev/null 2>&1
      valgrind --tool=callgrind --compress-strings=no --compress-pos=no \
        --callgrind-out-file="$work/cg-$label.out" "$slipnav" run --config "$work/rover.yaml" \
        --program "$a" --sim-clock --duration-s 2 --run-name "cg-$label" >/dev/null 2>"$work/vg-$label.log"
      python3 "$work/parse.py" "$label" "2 s simulated" "$work/rec/mem-$label/summary.json" "$work/cg-$label.out" \
        "$memory_md" "$cycles_md"
      ;;
    replay)
      # The flight topology with camera images: `slipnav replay` of a simulated traverse of $a
      # seconds (terrain model trained on it, slip learned online), summary and callgrind.
      sim=$work/sim-$label
      if ! "$slipnav" simulate --scenario mars-yard --seed 5 --duration-s "$a" --out "$sim" >"$work/sim.log" 2>&1 ||
         ! mkdir -p "$work/models-$label" ||
         ! "$slipnav" train-sim-terrain --streams "$sim" --out "$work/models-$label/terrain.model" >>"$work/sim.log" 2>&1; then
        notes+=("replay \`$label\`: simulating or training failed: $(tail -1 "$work/sim.log")")
        continue
      fi
      "$slipnav" replay "$sim" --out "$work/rec/mem-$label" --models "$work/models-$label" --no-figures \
        --no-progress >/dev/null 2>&1
      valgrind --tool=callgrind --compress-strings=no --compress-pos=no \
        --callgrind-out-file="$work/cg-$label.out" "$slipnav" replay "$sim" --out "$work/rec/cg-$label" \
        --models "$work/models-$label" --no-figures --no-progress >/dev/null 2>"$work/vg-$label.log"
      python3 "$work/parse.py" "$label" "replay of a $a s simulated traverse" "$work/rec/mem-$label/summary.json" \
        "$work/cg-$label.out" "$memory_md" "$cycles_md"
      ;;
    probe)
      probe=$build/bin/$a
      if [[ ! -x $probe ]]; then
        notes+=("probe \`$a $b\` ($label): no such binary, skipped")
        continue
      fi
      rm -f "$work"/pr.*
      valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file="$work/pr.%p" "$probe" "$b" \
        >/dev/null 2>"$work/vg-probe.log"
      ir=""
      for f in "$work"/pr.*; do
        if grep -q "^desc: Trigger: Client Request: one-cycle" "$f"; then ir=$(awk '/^totals:/ {print $2}' "$f"); fi
      done
      if [[ -z $ir ]]; then
        notes+=("probe \`$a $b\` ($label): no one-cycle dump found")
        continue
      fi
      printf '| %s | `%s %s` | %s |\n' "$label" "$a" "$b" "$ir" >>"$work/probes.md"
      ;;
    *) echo "resource-figures: unknown kind '$kind' in $conf" >&2; exit 1 ;;
  esac
done <"$conf"

# --- binary sizes per architecture ------------------------------------------------------------
sizes_md=$work/sizes.md
printf '| program | architecture | build | text | data | bss | file (stripped) |\n|---|---|---|---:|---:|---:|---:|\n' >"$sizes_md"
for dir in "$build" "$root"/build/cross-*; do
 for prog in slipnav-flight slipnav; do
  bin=$dir/bin/$prog
  [[ -f $bin ]] || continue
  arch=$(file -b "$bin" | sed -n 's/^ELF [0-9]*-bit [LM]SB [a-z ]*, \([^,]*\),.*/\1/p')
  triplet=""
  case "$(basename "$dir")" in
    cross-aarch64) triplet=aarch64-linux-gnu- ;;
    cross-armhf) triplet=arm-linux-gnueabihf- ;;
    cross-s390x) triplet=s390x-linux-gnu- ;;
  esac
  read -r text data bss _ < <("${triplet}size" "$bin" | tail -n 1)
  "${triplet}strip" -o "$work/stripped" "$bin"
  printf '| `%s` | %s | %s | %s | %s | %s | %s |\n' "$prog" "$arch" "$(basename "$dir")" "$text" "$data" "$bss" \
    "$(stat -c %s "$work/stripped")" >>"$sizes_md"
 done
done

{
  echo "# Resource figures"
  echo
  echo "Generated by \`toolchain/resource-figures.sh\` (\`make resources\`) from the build in"
  echo "\`$(realpath --relative-to="$root" "$build")\` on $(date -u +%Y-%m-%d); what is measured is listed in"
  echo "\`toolchain/resources.conf\`. Do not edit by hand: rerun the script."
  echo
  echo "## Static memory (bytes)"
  echo
  echo "Everything a component owns: its object (inline fixed-capacity storage) plus what it took from the"
  echo "init arena in \`on_init()\`; nothing is allocated after init. From the summary.json of"
  echo "\`slipnav run --sim-clock\` (programs) or \`slipnav replay\` (the flight topology with images). The init arena itself is reserved at \`arena_bytes\` (rover.yaml); only what is"
  echo "taken counts here."
  cat "$memory_md"
  echo
  echo "## Instructions per scheduler cycle (host, callgrind)"
  echo
  echo "Instructions (Ir) counted by callgrind on the host build, per \`on_step()\` of each component"
  echo "(inclusive: everything it calls); deterministic for a given build. The flight topology's figures"
  echo "come from a replay: the 5 Hz and perception members run only on some ticks, so their per-step"
  echo "figure is per run of that member, and the tick row is the mean over all ticks."
  cat "$cycles_md"
  if [[ -f $work/probes.md ]]; then
    echo
    echo "### Timing probes (one bracketed cycle)"
    echo
    echo "| probe | binary and mode | instructions |"
    echo "|---|---|---:|"
    cat "$work/probes.md"
  fi
  echo
  echo "## Binary sizes per architecture (bytes)"
  echo
  echo "\`slipnav-flight\` is the rover's program (platform + components + the run-mode setup);"
  echo "\`slipnav\` adds the ground tools (simulator, replay, training, evaluation, figures)."
  echo "\`size\` of the unstripped program (text = code + read-only data) and the stripped file size."
  echo "Cross builds are \`make cross-aarch64\`, \`make cross-armhf\`, \`make cross-s390x-check\`"
  echo "(Release, against Debian bookworm; OpenCV is linked dynamically and not counted)."
  echo
  cat "$sizes_md"
  if ((${#notes[@]} > 0)); then
    echo
    echo "## Skipped"
    echo
    for n in "${notes[@]}"; do echo "- $n"; done
  fi
} >"$out_md"
echo "resource-figures: wrote $out_md"
