# Cross toolchain: s390x, the big-endian check (byte order of CAN codecs and model files), tests
# under qemu-s390x. Sysroot: toolchain/make-sysroot.sh s390x (the top-level configure needs OpenCV).
# See toolchain/cross-common.cmake and toolchain/s390x-check.sh.
set(SLIPNAV_CROSS_ARCH s390x)
set(SLIPNAV_CROSS_TRIPLET s390x-linux-gnu)
set(SLIPNAV_CROSS_PROCESSOR s390x)
set(SLIPNAV_CROSS_QEMU qemu-s390x)

include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
