#!/usr/bin/env bash
# Inside user-mode-linux (run-in-uml.sh has created vcan0): start `slipnav run` on vcan0, wait until
# it runs, play the stream's can.log into vcan0 with canplayer at the recorded timing, let the run
# drain, stop it with SIGTERM. Exit status: the run's. CAN_LOG: the log played (default the stream's).
#   run_guest.sh SLIPNAV CONFIG STREAM_DIR OUT_DIR [CAN_LOG]
set -uo pipefail
slipnav=$1 config=$2 stream=$3 out=$4 can_log=${5:-$3/can.log}
"$slipnav" run --config "$config" >"$out/run.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  grep -q "slipnav run: running" "$out/run.log" 2>/dev/null && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
if ! grep -q "slipnav run: running" "$out/run.log"; then
  echo "FAIL: slipnav run did not start"; cat "$out/run.log"; kill -KILL "$pid" 2>/dev/null; exit 1
fi
iface=$(awk 'NR==1{print $2}' "$can_log")
start=$(date +%s.%N)
canplayer -I "$can_log" "vcan0=$iface"
echo "canplayer: rc $? after $(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s"
sleep 2
kill -TERM "$pid"
wait "$pid"
rc=$?
cat "$out/run.log"
exit $rc
