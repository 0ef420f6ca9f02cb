#!/usr/bin/env bash
# Installs what the aarch64 build (preset aarch64, cmake/toolchain-aarch64.cmake) and the qemu
# test (label cross) need: Debian's cross toolchain, qemu-user-static and the multiarch :arm64
# -dev packages (docs/deploy.md). Safe to run twice. Root (or sudo).
# DEPLOY-NOTES.md: Multi-Arch: same packages must be at one version on both architectures, so
# the :arm64 ones pull the amd64 ones to their version. libc6 is pinned to the installed amd64
# version (no libc upgrade of the build machine); the openssl upgrade cannot be avoided.
# libyaml-cpp-dev is not Multi-Arch: its :arm64 package REPLACES the amd64 one (apt removes
# libyaml-cpp-dev and the native build loses yaml-cpp; measured 2026-12-18). So only the arm64
# runtime library (libyaml-cpp0.7:arm64, Multi-Arch: same) goes through dpkg, and the arm64
# CMake package files of libyaml-cpp-dev are unpacked to $yaml_prefix (apt-get download +
# dpkg-deb -x), which cmake/toolchain-aarch64.cmake puts on CMAKE_PREFIX_PATH. apt-get runs with
# --no-remove: it aborts before changing anything if it would remove a package.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
apt_opts=(-y -q --no-install-recommends --no-remove -o DPkg::Lock::Timeout=600)
yaml_prefix=/opt/digitus-cross/arm64/usr
yaml_config=$yaml_prefix/lib/aarch64-linux-gnu/cmake/yaml-cpp/yaml-cpp-config.cmake

libc=$(dpkg-query -W -f='${Version}' "libc6:$(dpkg --print-architecture)")
# The arm64 builds of the libraries this project links (CMakeLists.txt, digitusConfig.cmake.in);
# Eigen, nlohmann-json and CLI11 are header-only (Architecture: all), already installed.
arm64=(libc6:arm64="$libc" libc6-dev:arm64="$libc"
       libstdc++-12-dev:arm64 libyaml-cpp0.7:arm64
       libfastrtps-dev:arm64 libfastcdr-dev:arm64 cyclonedds-dev:arm64 libssl-dev:arm64)
host=(crossbuild-essential-arm64 qemu-user-static)

missing=()
for p in "${host[@]}" libyaml-cpp0.7:arm64 libfastrtps-dev:arm64 cyclonedds-dev:arm64 \
         libssl-dev:arm64; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ] && [ -e "$yaml_config" ]; then
  echo "install-cross: cross toolchain and :arm64 packages present"
  exit 0
fi
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  $SUDO dpkg --add-architecture arm64
fi
# Keep libc6 where it is on both architectures (apt would otherwise upgrade the amd64 one).
$SUDO tee /etc/apt/preferences.d/digitus-cross >/dev/null <<PIN
Package: libc6 libc6-dev libc-bin libc-dev-bin libc-l10n locales
Pin: version $libc
Pin-Priority: 1001
PIN
$SUDO apt-get update -qq
# The pinned libc6:arm64 must exist at the native version (a machine behind the mirror's point
# release cannot get it): say so before apt changes anything.
if ! apt-cache madison libc6:arm64 | awk '{print $3}' | grep -qxF "$libc"; then
  echo "install-cross: libc6:arm64 $libc (the installed amd64 version) is not in the archive;" \
       "upgrade libc6 first (apt-get install libc6) or use the sysroot way (docs/deploy.md)" >&2
  exit 1
fi
echo "install-cross: installing ${host[*]} ${arm64[*]}"
$SUDO apt-get install "${apt_opts[@]}" "${host[@]}" "${arm64[@]}"
# The arm64 yaml-cpp CMake package beside dpkg (see above); its paths are relative to itself,
# and its headers are the same as the amd64 ones.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
chmod 777 "$tmp"   # apt-get download fetches as user _apt
(cd "$tmp" && $SUDO apt-get download -q libyaml-cpp-dev:arm64)
deb=$(ls "$tmp"/libyaml-cpp-dev_*_arm64.deb)
$SUDO rm -rf /opt/digitus-cross/arm64
$SUDO mkdir -p /opt/digitus-cross/arm64
$SUDO dpkg-deb -x "$deb" /opt/digitus-cross/arm64
# The shared library itself is libyaml-cpp0.7:arm64's.
for so in "$yaml_prefix"/lib/aarch64-linux-gnu/libyaml-cpp.so.0.7*; do [ -e "$so" ] || $SUDO rm -f "$so"; done
$SUDO ln -sf /usr/lib/aarch64-linux-gnu/libyaml-cpp.so.0.7.0 "$yaml_prefix/lib/aarch64-linux-gnu/libyaml-cpp.so.0.7.0"
$SUDO ln -sf libyaml-cpp.so.0.7.0 "$yaml_prefix/lib/aarch64-linux-gnu/libyaml-cpp.so.0.7"
[ -e "$yaml_config" ] || { echo "install-cross: $yaml_config missing after unpacking $deb" >&2; exit 1; }
# Never leave the native build without its packages.
dpkg-query -W -f='${Status}' libyaml-cpp-dev:amd64 | grep -q "install ok installed" ||
  { echo "install-cross: libyaml-cpp-dev:amd64 is not installed (the native build needs it)" >&2; exit 1; }
echo "install-cross: done (arm64 yaml-cpp CMake package in $yaml_prefix)"
