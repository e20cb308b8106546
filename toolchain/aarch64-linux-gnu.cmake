# Cross toolchain: aarch64 rover avionics (Debian arm64), tests under qemu-aarch64.
# Sysroot: toolchain/make-sysroot.sh arm64. See toolchain/cross-common.cmake.
set(SLIPNAV_CROSS_ARCH arm64)
set(SLIPNAV_CROSS_TRIPLET aarch64-linux-gnu)
set(SLIPNAV_CROSS_PROCESSOR aarch64)
set(SLIPNAV_CROSS_QEMU qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
