# Shared part of slipnav's cross toolchain files (toolchain/<triplet>.cmake include this after
# setting SLIPNAV_CROSS_ARCH (Debian architecture), SLIPNAV_CROSS_TRIPLET, SLIPNAV_CROSS_PROCESSOR
# and SLIPNAV_CROSS_QEMU).
#
# The sysroot is the Debian bookworm tree toolchain/make-sysroot.sh builds, found in the same
# per-machine cache: ${SLIPNAV_SYSROOT_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/slipnav}/sysroot-ARCH
# (or wherever -DSLIPNAV_SYSROOT=... / the SLIPNAV_SYSROOT environment variable says).
# Compilers are Debian's crossbuild-essential-<arch> ones; libraries, headers and CMake package
# configs (OpenCV's in <sysroot>/usr/lib/<triplet>/cmake/opencv4, GTest, Eigen3) come from the
# sysroot only; programs (ccache, valgrind, the shell) from the host.
# Tests run under qemu-user through CMAKE_CROSSCOMPILING_EMULATOR, wrapped in `timeout`: every test
# process (one GoogleTest case each, and the PRE_TEST discovery run) is killed after
# SLIPNAV_QEMU_TIMEOUT_S seconds (default 120), which bounds fork-based death tests that can hang
# under qemu-user.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR ${SLIPNAV_CROSS_PROCESSOR})

if(NOT SLIPNAV_SYSROOT)
  if(DEFINED ENV{SLIPNAV_SYSROOT})
    set(SLIPNAV_SYSROOT "$ENV{SLIPNAV_SYSROOT}")
  else()
    if(DEFINED ENV{SLIPNAV_SYSROOT_CACHE})
      set(_slipnav_cache "$ENV{SLIPNAV_SYSROOT_CACHE}")
    elseif(DEFINED ENV{XDG_CACHE_HOME})
      set(_slipnav_cache "$ENV{XDG_CACHE_HOME}/slipnav")
    else()
      set(_slipnav_cache "$ENV{HOME}/.cache/slipnav")
    endif()
    set(SLIPNAV_SYSROOT "${_slipnav_cache}/sysroot-${SLIPNAV_CROSS_ARCH}${SLIPNAV_CROSS_SYSROOT_SUFFIX}")
  endif()
endif()
if(NOT EXISTS "${SLIPNAV_SYSROOT}/.slipnav-sysroot")
  message(FATAL_ERROR "slipnav: no ${SLIPNAV_CROSS_ARCH} sysroot at ${SLIPNAV_SYSROOT}: "
    "run toolchain/make-sysroot.sh ${SLIPNAV_CROSS_ARCH} (or `make cross-...`)")
endif()
# try_compile projects re-read this file: hand them the same sysroot.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES SLIPNAV_SYSROOT)

set(CMAKE_C_COMPILER ${SLIPNAV_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${SLIPNAV_CROSS_TRIPLET}-g++)
set(CMAKE_SYSROOT "${SLIPNAV_SYSROOT}")
set(CMAKE_LIBRARY_ARCHITECTURE ${SLIPNAV_CROSS_TRIPLET})
set(CMAKE_FIND_ROOT_PATH "${SLIPNAV_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# OpenBLAS (pulled in by OpenCV) sits in a subdirectory that ld.so.conf.d would name on the target.
set(CMAKE_EXE_LINKER_FLAGS_INIT
  "-Wl,-rpath-link,${SLIPNAV_SYSROOT}/usr/lib/${SLIPNAV_CROSS_TRIPLET}/openblas-pthread")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${SLIPNAV_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
  "${SLIPNAV_SYSROOT}/usr/lib/${SLIPNAV_CROSS_TRIPLET}/pkgconfig:${SLIPNAV_SYSROOT}/usr/share/pkgconfig")

if(DEFINED ENV{SLIPNAV_QEMU_TIMEOUT_S})
  set(_slipnav_qemu_timeout "$ENV{SLIPNAV_QEMU_TIMEOUT_S}")
else()
  set(_slipnav_qemu_timeout 120)
endif()
find_program(_slipnav_qemu ${SLIPNAV_CROSS_QEMU})
if(NOT _slipnav_qemu)
  set(_slipnav_qemu /usr/bin/${SLIPNAV_CROSS_QEMU})
endif()
# The exec shim (toolchain/qemu-exec-shim.c, built into the sysroot by make-sysroot.sh) lets
# GoogleTest's threadsafe death tests re-execute the test binary under qemu (no binfmt_misc needed).
set(CMAKE_CROSSCOMPILING_EMULATOR
  "timeout;--kill-after=10;${_slipnav_qemu_timeout};env;SLIPNAV_QEMU=${_slipnav_qemu};SLIPNAV_QEMU_LD_PREFIX=${SLIPNAV_SYSROOT};${_slipnav_qemu};-L;${SLIPNAV_SYSROOT}")
if(EXISTS "${SLIPNAV_SYSROOT}/usr/lib/slipnav/qemu-exec-shim.so")
  list(APPEND CMAKE_CROSSCOMPILING_EMULATOR "-E;LD_PRELOAD=/usr/lib/slipnav/qemu-exec-shim.so")
endif()
