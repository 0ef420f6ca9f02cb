# aarch64 (arm64) boards from a Debian 12 amd64 machine (docs/deploy.md, DEPLOY-NOTES.md):
# Debian's cross toolchain (crossbuild-essential-arm64, g++ 12) and the multiarch :arm64 -dev
# packages beside the amd64 ones (deploy/install-cross.sh). Preset `aarch64`.
# The code generators (idlc, fastddsgen) and gnuplot are host programs; libraries, headers
# and CMake package files are the arm64 ones in /usr/lib/aarch64-linux-gnu.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# Multiarch: find_package/find_library look in lib/aarch64-linux-gnu first.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
# Fast DDS's CMake config asks pkg-config for OpenSSL: the arm64 .pc files, not the host's.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(PKG_CONFIG_EXECUTABLE pkg-config CACHE FILEPATH "pkg-config (host program)")
# Tests and generators that run a target program do it under qemu-user (qemu-user-static 7.2;
# with multiarch installed, without -L: DEPLOY-NOTES.md).
find_program(DIGITUS_QEMU_AARCH64 qemu-aarch64-static)
if(DIGITUS_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${DIGITUS_QEMU_AARCH64})
endif()
# yaml-cpp's arm64 CMake package is unpacked beside dpkg (libyaml-cpp-dev is not Multi-Arch:
# installing its :arm64 package removes the amd64 one): deploy/install-cross.sh.
list(APPEND CMAKE_PREFIX_PATH /opt/digitus-cross/arm64/usr)
