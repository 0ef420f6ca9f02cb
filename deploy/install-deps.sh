#!/usr/bin/env bash
# Installs the Debian 12 packages Digitus needs to build, test and run. Safe to run twice:
# it asks apt only for what is missing. Run as root (or through sudo).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config
  # numerical core, configuration, command lines, tests, benchmarks
  libeigen3-dev nlohmann-json3-dev libyaml-cpp-dev libcli11-dev catch2
  # plots written by the tools (gnuplot renders PNG without X)
  gnuplot-nox
  # DDS: Fast DDS (with its IDL generator) and Cyclone DDS (C API + idlc)
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools cyclonedds-dev cyclonedds-tools
  # process tools the launcher and multi-process tests use (unshare, ip, pkill)
  util-linux iproute2 procps
  # DDS Security (docs/security.md): tools/digitus-pki makes the CAs, certificates and the
  # S/MIME-signed governance and permissions documents with the openssl command (libssl-dev:
  # it hashes certificate subjects, docs/security.md)
  openssl libssl-dev
  # deploying (docs/deploy.md): package checks, loss between board namespaces, unit checks,
  # and the added delay there (tests/boards nfq_delay: NFQUEUE, netem is not in these kernels)
  lintian iptables systemd libnetfilter-queue-dev
  # fuzzing (preset fuzz, docs/testing.md): clang with libFuzzer and its sanitizer runtimes,
  # llvm-symbolizer for readable stacks (the gcc sanitizer presets need nothing more)
  clang libclang-rt-14-dev llvm-14
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -q --no-install-recommends -o DPkg::Lock::Timeout=600 "${missing[@]}"
