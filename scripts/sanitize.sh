#!/usr/bin/env bash
# The test suite again under sanitizers (clang): AddressSanitizer +
# UndefinedBehaviorSanitizer (+ LeakSanitizer) over every test, then
# ThreadSanitizer over the multi-threaded tests. Called by scripts/test.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="${SHAPESAC_JOBS:-$(nproc)}"
data="$(cd "$root/.." && pwd)/shared/data/real"
common=(-G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHAPESAC_BUILD_BENCHMARKS=OFF
        -DSHAPESAC_BUILD_EXAMPLES=OFF -DSHAPESAC_DATA_DIR="$data")
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export TSAN_OPTIONS="halt_on_error=1"

echo "== ASan + UBSan (clang) =="
cmake -S . -B build/asan "${common[@]}" -DSHAPESAC_SANITIZE=address,undefined
cmake --build build/asan -j "$jobs"
ctest --test-dir build/asan --output-on-failure -j "$jobs"

echo "== TSan (clang), multi-threaded tests =="
cmake -S . -B build/tsan "${common[@]}" -DSHAPESAC_SANITIZE=thread
cmake --build build/tsan -j "$jobs"
ctest --test-dir build/tsan --output-on-failure -j "$jobs"
