#!/usr/bin/env bash
# Installs the Debian packages slipnav needs, only those missing. Idempotent; quick when all present.
set -euo pipefail
PKGS=(
  build-essential cmake ccache pkg-config
  libeigen3-dev libopencv-dev libcli11-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  valgrind python3
  can-utils user-mode-linux busybox-static iproute2
  clang libclang-rt-14-dev clang-format clang-tidy
  libaravis-dev libusb-1.0-0-dev aravis-tools aravis-tools-cli
  gcovr
)
missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
