# Cross toolchain: 32-bit ARM rover avionics (Debian armhf: ARMv7, hard float), tests under qemu-arm.
# Sysroot: toolchain/make-sysroot.sh armhf. See toolchain/cross-common.cmake.
set(SLIPNAV_CROSS_ARCH armhf)
set(SLIPNAV_CROSS_TRIPLET arm-linux-gnueabihf)
set(SLIPNAV_CROSS_PROCESSOR arm)
set(SLIPNAV_CROSS_QEMU qemu-arm)
include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
