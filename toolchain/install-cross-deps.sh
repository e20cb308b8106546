#!/usr/bin/env bash
# Installs the Debian packages the cross builds need (only those missing; quick when all present):
# Debian's cross compilers, qemu-user (tests run under qemu-<arch> -L <sysroot>; no binfmt_misc
# needed) and mmdebstrap (toolchain/make-sysroot.sh). Called by `make cross-*` and by CI.
#   toolchain/install-cross-deps.sh [arm64] [armhf] [s390x]     (default: all three)
set -euo pipefail
arches=("$@")
((${#arches[@]} > 0)) || arches=(arm64 armhf s390x)
PKGS=(mmdebstrap qemu-user ccache cmake file libcli11-dev)
for a in "${arches[@]}"; do
  case "$a" in
    arm64 | armhf | s390x) PKGS+=("crossbuild-essential-$a") ;;
    *) echo "install-cross-deps: unknown architecture '$a'" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "install-cross-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
