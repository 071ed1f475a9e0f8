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
source "$root/scripts/run-ctest.sh"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export TSAN_OPTIONS="halt_on_error=1"

echo "== ASan + UBSan (clang) =="
cmake -S . -B build/asan "${common[@]}" -DSHAPESAC_SANITIZE=address,undefined
cmake --build build/asan -j "$jobs"
run_ctest build/asan

# Readers (pcd, ply, depth) and engines (consensus, hough_region, spatial);
# each target's seeds are tests/fuzz/corpus/<name>/ (docs/reliability.md).
echo "== libFuzzer: the file readers and the engines, ${SHAPESAC_FUZZ_SECONDS:-15} s each =="
cmake -S . -B build/fuzz "${common[@]}" -DSHAPESAC_BUILD_TESTS=ON -DSHAPESAC_BUILD_FUZZERS=ON
fuzzers=$(cd build/fuzz && ninja -t targets all 2>/dev/null | sed -n 's/^\(fuzz_[a-z0-9_]*\): .*/\1/p' | sort -u)
for f in $fuzzers; do
  cmake --build build/fuzz --target "$f" -j "$jobs"
  name="${f#fuzz_}"
  scratch="build/fuzz/corpus-$name"
  mkdir -p "$scratch"
  # New inputs go to the scratch folder (first), never into the committed seeds.
  "build/fuzz/tests/$f" -max_total_time="${SHAPESAC_FUZZ_SECONDS:-15}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      "$scratch" "tests/fuzz/corpus/$name" 2>&1 | tail -n 3
done

echo "== TSan (clang), multi-threaded tests =="
cmake -S . -B build/tsan "${common[@]}" -DSHAPESAC_SANITIZE=thread
cmake --build build/tsan -j "$jobs"
run_ctest build/tsan
