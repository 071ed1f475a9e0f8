#!/usr/bin/env bash
# Builds the benchmarks in Release (-march=native unless SHAPESAC_NATIVE=OFF)
# and runs them; extra arguments go to every Google Benchmark binary, e.g.
#   scripts/bench.sh --benchmark_filter=DominantPlane --benchmark_repetitions=5
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install-deps.sh
build="${SHAPESAC_BUILD_DIR:-build/bench}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSHAPESAC_BUILD_TESTS=OFF -DSHAPESAC_BUILD_EXAMPLES=OFF \
      -DSHAPESAC_NATIVE="${SHAPESAC_NATIVE:-ON}" -DSHAPESAC_DATA_DIR="$(cd "$root/.." && pwd)/shared/data/real"
cmake --build "$build" -j "$(nproc)"
for b in "$build"/benchmarks/shapesac_bench "$build"/benchmarks/shapesac_io_bench; do
  [ -x "$b" ] && "$b" "$@"
done
