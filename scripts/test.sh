#!/usr/bin/env bash
# The README's test command: installs missing Debian packages, builds
# everything (Release, warnings as errors), runs the whole test suite with
# CTest, then a reduced suite cross-built for aarch64 under qemu-user
# (scripts/test-arm64.sh), then the suite again under ASan+UBSan and the
# threaded tests under TSan.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install-deps.sh
build="${SHAPESAC_BUILD_DIR:-build/ci}"
jobs="${SHAPESAC_JOBS:-$(nproc)}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSHAPESAC_WARNINGS_AS_ERRORS=ON \
      -DSHAPESAC_DATA_DIR="$(cd "$root/.." && pwd)/shared/data/real"
source "$root/scripts/run-ctest.sh"
cmake --build "$build" -j "$jobs"
run_ctest "$build"
# The reduced suite cross-built for aarch64, under qemu-user (set
# SHAPESAC_ARM64=0 to skip; scripts/test-arm64.sh --compare also compares
# the tool's results with this build's).
if [ "${SHAPESAC_ARM64:-1}" != "0" ]; then
  SHAPESAC_BUILD_DIR="$build" SHAPESAC_JOBS="$jobs" bash scripts/test-arm64.sh
fi
# The same suite under sanitizers (set SHAPESAC_SANITIZERS=0 to skip).
if [ "${SHAPESAC_SANITIZERS:-1}" != "0" ]; then
  bash scripts/sanitize.sh
fi
