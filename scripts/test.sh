#!/usr/bin/env bash
# The README's test command: installs missing Debian packages, builds
# everything (Release, warnings on) and runs the whole test suite with CTest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install-deps.sh
build="${SHAPESAC_BUILD_DIR:-build/ci}"
jobs="${SHAPESAC_JOBS:-$(nproc)}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSHAPESAC_WARNINGS_AS_ERRORS=ON \
      -DSHAPESAC_DATA_DIR="$(cd "$root/.." && pwd)/shared/data/real"
cmake --build "$build" -j "$jobs"
ctest --test-dir "$build" --output-on-failure -j "$jobs"
