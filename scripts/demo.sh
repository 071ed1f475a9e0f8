#!/usr/bin/env bash
# The README's main job: installs missing Debian packages, builds the examples
# (Release) and runs the estimator comparison on a generated noisy scene.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install-deps.sh
build="${SHAPESAC_BUILD_DIR:-build/demo}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSHAPESAC_BUILD_TESTS=OFF -DSHAPESAC_BUILD_BENCHMARKS=OFF
cmake --build "$build" --target estimator_comparison -j "$(nproc)"
"$build/examples/estimator_comparison/estimator_comparison" "$@"
