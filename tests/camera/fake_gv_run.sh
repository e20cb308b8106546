#!/usr/bin/env bash
# `slipnav run` with camera.source aravis against two arv-fake-gv-camera-0.8 (label camera).
# Host side: a short simulated stream gives the calibration (320x240) and a terrain model. Then,
# in a private network namespace (unshare -rn: loopback with 127.0.0.1 and 127.0.0.2; each fake
# camera needs its own address, as both listen on the GVCP port 3956; the flight program's
# SocketCAN interface is absent there: bus down), the phases of fake_gv_phases.sh run, and
# fake_gv_check.py asserts on their summaries, recordings and events (and prints the figures).
# No Aravis or no user namespaces: this test fails (it never skips).
#   fake_gv_run.sh SLIPNAV OUT_DIR
set -euo pipefail
slipnav=$1 out=$2
here=$(cd "$(dirname "$0")" && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
for tool in arv-fake-gv-camera-0.8 arv-tool-0.8 unshare ip; do
  command -v "$tool" >/dev/null || fail "$tool not found (toolchain/install-deps.sh installs aravis-tools, aravis-tools-cli, iproute2)"
done
unshare -rn true 2>/dev/null || fail "cannot create a user + network namespace (unshare -rn): kernel.unprivileged_userns_clone?"
rm -rf "$out"
mkdir -p "$out/models"
out=$(cd "$out" && pwd)
step() { echo "+ $*"; "$@" >"$out/last.log" 2>&1 || { cat "$out/last.log"; exit 1; }; tail -1 "$out/last.log"; }
step "$slipnav" simulate --scenario mars-yard --seed 21 --out "$out/stream" --duration-s 2
step "$slipnav" train-sim-terrain --streams "$out/stream" --out "$out/models/terrain.model"
unshare -rn bash "$here/fake_gv_phases.sh" "$slipnav" "$out"
/usr/bin/python3 "$here/fake_gv_check.py" "$out"
# The recording of the first phase replays on the ground without a fault.
"$slipnav" replay "$out/rec/r0" --out "$out/replay-r0" --models "$out/models" --freeze --no-figures --no-progress \
  >"$out/replay.log" 2>&1 || { cat "$out/replay.log"; fail "the aravis recording does not replay"; }
if grep -q "slipnav: replay:" "$out/replay.log"; then cat "$out/replay.log"; fail "the aravis recording replays with faults"; fi
tail -2 "$out/replay.log"
echo "aravis fake GigE Vision stereo: ok"
