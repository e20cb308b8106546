#!/usr/bin/env bash
# Boots a user-mode-linux kernel (Debian's user-mode-linux package: linux.uml, modules under
# /usr/lib/uml/modules/<version>/) with the host's root as hostfs, loads can, can-raw, can-dev and
# vcan with busybox insmod, creates vcan0 and runs COMMAND inside, as root, in the current folder.
# UML always exits 0, so the guest writes the command's exit status and output into OUT_DIR and this
# script returns that status. The kernel is $SLIPNAV_UML_LINUX (default: Debian's linux.uml on PATH).
# Exit 77 (CTest skip) when the machine cannot run the test: no kernel, UML does not boot, a module
# (can, can-raw, can-dev, vcan) does not load or vcan0 cannot be created (then COMMAND is not run).
# With SLIPNAV_REQUIRE_UML=1 (.ci/run sets it) each of those is a failure (exit 1).
#   run-in-uml.sh OUT_DIR TIMEOUT_S COMMAND [ARGS...]
set -uo pipefail
out=$1 timeout_s=$2
shift 2
skip() {
  echo "SKIP: $*"
  if [[ ${SLIPNAV_REQUIRE_UML:-0} == 1 ]]; then echo "FAIL: SLIPNAV_REQUIRE_UML=1"; exit 1; fi
  exit 77
}
if [[ -n ${SLIPNAV_UML_LINUX:-} ]]; then
  uml=$SLIPNAV_UML_LINUX
  [[ -x $uml ]] || skip "SLIPNAV_UML_LINUX=$uml is not an executable file"
else
  uml=$(command -v linux.uml || true)
  [[ -n $uml ]] || skip "linux.uml not found (Debian package user-mode-linux; toolchain/install-deps.sh installs it)"
fi
command -v busybox >/dev/null || skip "busybox not found (package busybox-static)"
vcan=$(ls /usr/lib/uml/modules/*/kernel/drivers/net/can/vcan.ko 2>/dev/null | head -1)
[[ -n $vcan ]] || skip "no vcan.ko under /usr/lib/uml/modules"
mkdir -p "$out"
out=$(cd "$out" && pwd)
rm -f "$out/started" "$out/rc" "$out/guest.log" "$out/setup-failed"
cmd=""
for a in "$@"; do cmd+=" $(printf '%q' "$a")"; done
cat >"$out/init.sh" <<GUEST
#!/bin/sh
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root TMPDIR=/tmp LANG=C
mount -t proc proc /proc 2>/dev/null
mount -t sysfs sys /sys 2>/dev/null
echo started > "$out/started"
M=/usr/lib/uml/modules/\$(uname -r)/kernel
fail() { echo "\$*" >>"$out/setup-failed"; }
for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
  busybox insmod \$M/\$m >>"$out/guest.log" 2>&1 || fail "insmod \$M/\$m failed"
done
ip link add dev vcan0 type vcan >>"$out/guest.log" 2>&1 || fail "ip link add dev vcan0 type vcan failed"
ip link set up vcan0 >>"$out/guest.log" 2>&1 || fail "ip link set up vcan0 failed"
if [ -f "$out/setup-failed" ]; then sync; busybox poweroff -f; fi
cd "$PWD"
$cmd >>"$out/guest.log" 2>&1
echo \$? > "$out/rc.tmp"
mv "$out/rc.tmp" "$out/rc"
sync
busybox poweroff -f
GUEST
chmod +x "$out/init.sh"
# UML keeps guest memory in a file under TMPDIR: tmpfs is fastest.
umltmp=/dev/shm
[[ -w $umltmp ]] || umltmp=${TMPDIR:-/tmp}
start=$(date +%s.%N)
TMPDIR=$umltmp timeout "$timeout_s" "$uml" mem=512M root=/dev/root rootfstype=hostfs rootflags=/ rw \
  init="$out/init.sh" con=null con0=null,fd:1 </dev/null >"$out/boot.log" 2>&1
uml_rc=$?
end=$(date +%s.%N)
if [[ ! -f $out/started ]]; then
  tail -30 "$out/boot.log"
  skip "user-mode-linux did not boot (exit $uml_rc), see $out/boot.log"
fi
cat "$out/guest.log"
if [[ -f $out/setup-failed ]]; then
  cat "$out/setup-failed"
  skip "CAN setup inside user-mode-linux failed (see $out/guest.log)"
fi
echo "uml: boot + run $(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.1f", b-a}') s"
if [[ ! -f $out/rc ]]; then
  tail -20 "$out/boot.log"
  echo "FAIL: the guest command did not finish (timeout ${timeout_s}s or crash)"
  exit 1
fi
exit "$(cat "$out/rc")"
