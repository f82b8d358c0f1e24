# 64-bit ARM Linux (e.g. an in-vehicle computer) with Debian's cross compiler and
# multiarch arm64 packages (libpcap-dev:arm64). Tests run under qemu-user via ctest.
# Usage: cmake -S . -B build/aarch64 -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64-linux-gnu.cmake
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# The cross libc lives in /usr/aarch64-linux-gnu; multiarch packages install into
# /usr/lib/aarch64-linux-gnu and /usr/include, which the "/" root reaches through
# CMAKE_LIBRARY_ARCHITECTURE. Host x86-64 libraries are never searched (their
# multiarch dir differs), but host programs such as python3 are.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# pkg-config (FindPkgConfig) must read arm64 .pc files, not the host's.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")

# -L: qemu resolves the arm64 dynamic loader and libc from the cross sysroot.
set(CMAKE_CROSSCOMPILING_EMULATOR /usr/bin/qemu-aarch64 -L /usr/aarch64-linux-gnu)

# No arm64 GoogleTest package: tests build it from /usr/src/googletest. Benchmarks
# under an emulator measure nothing. Not FORCEd, so -D on the command line still wins.
set(LIDARWX_USE_SYSTEM_GTEST OFF CACHE BOOL "")
set(LIDARWX_BUILD_BENCHMARKS OFF CACHE BOOL "")
