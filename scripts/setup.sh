#!/usr/bin/env bash
# Installs the Debian 12 packages uavform builds, tests and runs with.
# Idempotent: packages already present are skipped, and apt is not touched when
# nothing is missing. Needs root (or sudo) only when something must be installed.
#
# Usage: scripts/setup.sh [run]
#   (none)  everything: building, running, testing and fuzzing
#   run     what building (CMake configures the tests too), running and
#           packaging need, without the tools only tests and fuzzing use
#           (Chromium, a Slurm cluster, clang): scripts/run.sh, scripts/package.sh
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  # the man page (help2man) and the Debian package (CPack runs file and dpkg-shlibdeps)
  help2man file
  libeigen3-dev libsundials-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libpng-dev libosmesa6-dev libegl-dev libegl-mesa0 libgl-dev
  libassimp-dev libfreetype-dev fonts-dejavu-core
  ffmpeg
  libplplot-dev plplot-driver-cairo
  # the tests' libxml2 reads the JUnit and HTML reports back (CMake looks for it with the tests)
  libxml2-dev
)
TEST_TOOLS=(
  # tests only: headless Chromium opens the HTML report
  chromium
  # tests only: a single-node Slurm cluster (scripts/slurm-cluster.sh)
  slurmctld slurmd slurm-client munge
  # fuzzing only (scripts/fuzz.sh): clang with libFuzzer and the sanitizer runtimes, llvm-symbolizer
  clang libclang-rt-14-dev llvm-14
)
case "${1:-}" in
  "") PACKAGES+=("${TEST_TOOLS[@]}") ;;
  run) ;;
  *)
    echo "setup: unknown mode \"$1\" (give nothing, or run)" >&2
    exit 2
    ;;
esac

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
