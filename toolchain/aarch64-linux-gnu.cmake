# The vehicle ECU: 64-bit Arm Linux (aarch64), Debian's g++-aarch64-linux-gnu. CMake presets
# `aarch64` and `ecu` use it (CMakePresets.json); `make ecu` is the front door.
#
# Libraries: the C and C++ runtimes come with the cross compiler (/usr/aarch64-linux-gnu); the
# few arm64 libraries of the host tools and tests built beside the firmware (libpng, zlib,
# NLopt; Eigen's and Catch2's headers) come from a private root, ERM_AARCH64_ROOT, that
# toolchain/aarch64/install-sysroot.sh fills from Debian's arm64 .debs without installing them.
# CMake searches only that root, so nothing of the x86-64 host is picked up by mistake.
#
# Tests run under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR) on a Cortex-A53, the smallest core
# class the firmware is built for; the dynamic loader and the root's libraries are given to it.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)

# The code is built for the ARMv8.0-A baseline, tuned for the A53: it runs on any 64-bit Arm
# core. The int8 kernels' dot-product path enables +dotprod per function and is chosen at run
# time (HWCAP_ASIMDDP), so A55/A76-class cores still use it.
#
# -ffp-contract=off: GCC would otherwise fuse a*b+c into one multiply-add (one rounding instead of
# two) wherever the ISA has it, which aarch64 always does and x86-64's baseline does not. Without
# fusing, every floating-point operation rounds as IEEE 754 says on both, and the closed loop
# gives the same telemetry bit for bit on the ECU and on the host (tests/cross).
set(CMAKE_CXX_FLAGS_INIT "-march=armv8-a -mtune=cortex-a53 -ffp-contract=off")

set(ERM_AARCH64_ROOT "${CMAKE_CURRENT_LIST_DIR}/../build/aarch64-root" CACHE PATH
  "Private root of arm64 libraries (toolchain/aarch64/install-sysroot.sh)")
# The toolchain file is read again by try_compile projects: pass the root on to them.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES ERM_AARCH64_ROOT)

set(CMAKE_FIND_ROOT_PATH "${ERM_AARCH64_ROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# libpng needs zlib at link time: let the linker find the root's copy by itself.
set(_erm_root_libs "${ERM_AARCH64_ROOT}/usr/lib/aarch64-linux-gnu:${ERM_AARCH64_ROOT}/lib/aarch64-linux-gnu")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_erm_root_libs}")

set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -cpu cortex-a53 -L /usr/aarch64-linux-gnu
  -E LD_LIBRARY_PATH=${_erm_root_libs})
