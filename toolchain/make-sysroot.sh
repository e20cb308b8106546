#!/usr/bin/env bash
# Builds (once per machine) a Debian bookworm sysroot for cross-compiling slipnav.
#   toolchain/make-sysroot.sh ARCH [PROFILE]     ARCH: arm64 | armhf | s390x
#     PROFILE full (default): OpenCV, Eigen, GoogleTest, libc/libstdc++ dev files (~1 GB for arm64)
#     PROFILE min: only libc/libstdc++ and GoogleTest (the s390x endianness check; ~100 MB)
# Prints the sysroot's path on its last line of stdout. The sysroot lives in the per-machine cache
#   ${SLIPNAV_SYSROOT_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/slipnav}/sysroot-ARCH[-min]
# and is rebuilt only when missing or when this script's package list changes (a stamp file holds
# the list). The toolchain files (toolchain/*.cmake) compute the same path (toolchain/sysroot.cmake).
#
# mmdebstrap --variant=extract unpacks the packages without running any maintainer script, so this
# script repairs what those scripts would have done:
#   - absolute symlinks (e.g. libm.so -> /lib/<triplet>/libm.so.6) are made relative to the sysroot;
#   - the update-alternatives links for BLAS/LAPACK (libblas.so.3, liblapack.so.3, which OpenCV
#     needs at link time) are created, pointing at the implementation that was unpacked;
#   - merged-/usr links (/lib -> usr/lib) are created when the packages did not ship them.
# A final check resolves every DT_NEEDED of the OpenCV libraries inside the sysroot and fails loudly
# on any that is missing (so a broken sysroot is caught here, not as a baffling link error later).
# Mirror: $SLIPNAV_DEBIAN_MIRROR, else the first Debian URI in the machine's apt sources, else
# deb.debian.org.
set -euo pipefail
arch=${1:?usage: make-sysroot.sh arm64|armhf|s390x [full|min]}
profile=${2:-full}
case "$arch" in
  arm64) triplet=aarch64-linux-gnu ;;
  armhf) triplet=arm-linux-gnueabihf ;;
  s390x) triplet=s390x-linux-gnu ;;
  *) echo "make-sysroot: unknown architecture '$arch' (arm64, armhf, s390x)" >&2; exit 2 ;;
esac
base_pkgs=libc6-dev,libstdc++-12-dev,libgcc-12-dev,linux-libc-dev,libgtest-dev,libgmock-dev
case "$profile" in
  full) pkgs=$base_pkgs,libopencv-dev,libeigen3-dev; suffix="" ;;
  min) pkgs=$base_pkgs; suffix="-min" ;;
  *) echo "make-sysroot: unknown profile '$profile' (full, min)" >&2; exit 2 ;;
esac
cache=${SLIPNAV_SYSROOT_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/slipnav}
dir=$cache/sysroot-$arch$suffix
stamp_text="bookworm $arch $pkgs v2"
# The test-only exec shim (toolchain/qemu-exec-shim.c) lives in the sysroot; rebuilt when its source
# is newer (one compiler call, so an existing sysroot picks up a changed shim at once).
shim_src=$(cd "$(dirname "$0")" && pwd)/qemu-exec-shim.c
build_shim() {
  local root=$1 out=$1/usr/lib/slipnav/qemu-exec-shim.so
  if [[ -f $out && $out -nt $shim_src ]]; then return 0; fi
  mkdir -p "$root/usr/lib/slipnav"
  "$triplet-gcc" --sysroot="$root" -O2 -fPIC -shared -Wall -Wextra -Werror -o "$out.tmp" "$shim_src"
  mv "$out.tmp" "$out"
}
if [[ -f $dir/.slipnav-sysroot && "$(cat "$dir/.slipnav-sysroot")" == "$stamp_text" ]]; then
  build_shim "$dir"
  echo "$dir"
  exit 0
fi
if ! command -v "$triplet-gcc" >/dev/null; then
  echo "make-sysroot: $triplet-gcc missing: run toolchain/install-cross-deps.sh" >&2
  exit 1
fi
if ! command -v mmdebstrap >/dev/null; then
  echo "make-sysroot: mmdebstrap missing: run toolchain/install-cross-deps.sh" >&2
  exit 1
fi

mirror=${SLIPNAV_DEBIAN_MIRROR:-}
if [[ -z $mirror ]]; then
  mirror=$( (cat /etc/apt/sources.list.d/*.sources 2>/dev/null || true) |
    awk '/^URIs:/ && $2 ~ /debian\/?$/ && $2 !~ /security/ {print $2; exit}')
fi
if [[ -z $mirror ]]; then
  mirror=$( (cat /etc/apt/sources.list 2>/dev/null || true) |
    awk '$1 == "deb" && $2 ~ /debian\/?$/ && $2 !~ /security/ {print $2; exit}')
fi
mirror=${mirror:-http://deb.debian.org/debian}

start=$(date +%s)
mkdir -p "$cache"
tmp=$dir.tmp.$$
rm -rf "$tmp"
trap 'rm -rf "$tmp"' EXIT
echo "make-sysroot: building $dir ($arch, $profile) from $mirror" >&2
# Proxies configured for the host's apt are honoured by mmdebstrap's apt through the environment.
mmdebstrap --quiet --variant=extract --architectures="$arch" --include="$pkgs" \
  --aptopt='Acquire::Check-Valid-Until "false"' --aptopt='Acquire::Languages "none"' \
  --skip=cleanup/apt/lists \
  bookworm "$tmp" "deb $mirror bookworm main" >&2

# merged /usr (what the usrmerge/usr-is-merged scripts do on a real install): bookworm's libc6
# still ships /lib/<triplet>; move /lib, /bin, /sbin into /usr and leave links, so that one library
# directory holds everything and absolute links into /lib resolve.
for d in lib bin sbin; do
  if [[ -d $tmp/$d && ! -L $tmp/$d ]]; then
    mkdir -p "$tmp/usr/$d"
    cp -a "$tmp/$d/." "$tmp/usr/$d/"
    rm -rf "${tmp:?}/$d"
  fi
  if [[ ! -e $tmp/$d ]]; then ln -s "usr/$d" "$tmp/$d"; fi
done

# Absolute symlinks -> relative (the linker resolves them inside the sysroot, not on the host).
fixed=0
while IFS= read -r -d '' link; do
  target=$(readlink "$link")
  [[ $target == /* ]] || continue
  rel=$(realpath -m --relative-to="$(dirname "$link")" "$tmp$target")
  ln -sfn "$rel" "$link"
  fixed=$((fixed + 1))
done < <(find "$tmp" -type l -print0)

# update-alternatives links the extract variant leaves out.
libdir=$tmp/usr/lib/$triplet
alt=0
for name in libblas.so.3 liblapack.so.3 libblas.so liblapack.so; do
  [[ -e $libdir/$name ]] && continue
  cand=""
  for sub in openblas-pthread openblas-openmp openblas-serial blis-pthread blas lapack atlas; do
    if [[ -e $libdir/$sub/$name ]]; then cand=$sub/$name; break; fi
  done
  if [[ -n $cand ]]; then
    ln -sfn "$cand" "$libdir/$name"
    alt=$((alt + 1))
  fi
done

# Check: every library the OpenCV libraries need resolves inside the sysroot.
missing=0
if [[ $profile == full ]]; then
  readelf=$triplet-readelf
  command -v "$readelf" >/dev/null || readelf=readelf
  declare -A seen=()
  for lib in "$libdir"/libopencv_*.so.4*; do
    [[ -f $lib && ! -L $lib ]] || continue
    while read -r need; do
      [[ -n ${seen[$need]:-} ]] && continue
      seen[$need]=1
      if [[ ! -e $libdir/$need && ! -e $tmp/usr/lib/$need && ! -e $libdir/openblas-pthread/$need ]]; then
        echo "make-sysroot: $(basename "$lib") needs $need: not in the sysroot" >&2
        missing=$((missing + 1))
      fi
    done < <("$readelf" -d "$lib" | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p')
  done
  [[ -f $libdir/cmake/opencv4/OpenCVConfig.cmake ]] || { echo "make-sysroot: OpenCVConfig.cmake missing" >&2; missing=$((missing + 1)); }
fi
[[ -f $tmp/usr/include/gtest/gtest.h ]] || { echo "make-sysroot: gtest.h missing" >&2; missing=$((missing + 1)); }
if ((missing > 0)); then
  echo "make-sysroot: $missing problem(s); sysroot left incomplete in $tmp" >&2
  trap - EXIT
  exit 1
fi
# apt's lists and the downloaded .debs are not needed to cross-compile.
rm -rf "$tmp/var/cache/apt/archives/"*.deb "$tmp/var/lib/apt/lists/"*
build_shim "$tmp"
echo "$stamp_text" >"$tmp/.slipnav-sysroot"
rm -rf "$dir"
mv "$tmp" "$dir"
trap - EXIT
echo "make-sysroot: $dir ready in $(( $(date +%s) - start )) s: $(du -sh "$dir" | cut -f1)," \
  "$fixed absolute links made relative, $alt alternatives links created" >&2
echo "$dir"
