#!/usr/bin/env bash
# Installs everything asmc needs from Debian's archive: compiler, build tools
# and libraries, and every program the build, the main job and the tests call.
# Safe to run again; it does nothing when all are present. Nothing is taken
# for granted beyond a minimal Debian 12 (debootstrap --variant=minbase):
# scripts/fresh_check.sh proves the README's two commands on such a root.
#   scripts/install_deps.sh [--profiling]   (--profiling adds Valgrind, for scripts/flops.sh)
set -euo pipefail

# Programs, beside the libraries below:
#   make      CMake's default generator (scripts/build.sh release)
#   gcc       cc, the C compiler of the main job's replay, asmc hil's client and the export tests
#   procps    pgrep and kill (the MPI tests find and stop a rank)
#   bsdutils  script (the terminal test); util-linux mount/umount (the full-disk test)
#   gnuplot-nox, chromium, openmpi-bin (mpirun), clang (the sanitizer build and the fuzz harnesses)
#   gcc-arm-none-eabi, libnewlib-arm-none-eabi, qemu-system-arm: asmc pil, the controller on a Cortex-M4F
# Libraries: libmujoco-dev is the contact engine (plant.engine: mujoco); its
# CMake package names /usr/include/libqhull_r, which libqhull-dev brings
# (Debian 12's libmujoco-dev does not depend on it).
packages=(
  g++ gcc make cmake ninja-build git ca-certificates procps bsdutils util-linux mount
  libeigen3-dev libnlopt-cxx-dev libceres-dev libboost-dev
  libbenchmark-dev libgtest-dev nlohmann-json3-dev libyaml-cpp-dev
  libcli11-dev libtbb-dev gnuplot-nox
  libmujoco-dev libqhull-dev
  openmpi-bin libopenmpi-dev
  clang libclang-rt-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
  chromium
  python3-dev pybind11-dev python3-numpy python3-pytest python3-scipy python3-pandas python3-matplotlib
)
case "${1:-}" in
  "") ;;
  --profiling) packages+=(valgrind) ;;
  *)
    echo "install_deps.sh: unknown option '$1' (allowed: --profiling)" >&2
    exit 2
    ;;
esac

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo >/dev/null; then
    echo "install_deps.sh: not root and no sudo: run it as root to install ${missing[*]}" >&2
    exit 2
  fi
  SUDO="sudo"
fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
