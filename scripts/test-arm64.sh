#!/usr/bin/env bash
# The arm64 (aarch64) check, run by scripts/test.sh after the host's suite:
#  1. cross-builds the library's reduced unit-test set and the `shapesac` tool
#     for aarch64 (Release, cmake/toolchains/aarch64-linux-gnu.cmake; Debian's
#     g++-aarch64-linux-gnu and the :arm64 multiarch libraries);
#  2. runs those tests with CTest under qemu-user (a case that skips reports
#     Skipped, as on the host);
#  3. with --compare: cross-builds the `shapesac` tool too and compares results:
#     scripts/results-checksum.sh's runs of the tool (every subcommand and
#     engine on simulated frames with fixed seeds; with --data, the real
#     frames too), once with the host's x86-64 build and once with the
#     aarch64 build under qemu, timing fields removed; it prints each run as
#     equal or DIFFERS and fails if any differs. Under qemu that takes tens of
#     minutes, so scripts/test.sh runs steps 1 and 2 only.
#
#   scripts/test-arm64.sh [--compare] [--host-build DIR] [--data DIR]
#
# --host-build: the host build with the shapesac_cli target built (default
# $SHAPESAC_BUILD_DIR, else build/ci). --data DIR: compare the real frames
# of DIR (../shared/data/real) too; they take long under qemu, so by default
# only the simulated ones. The cross build goes to $SHAPESAC_ARM64_BUILD_DIR (default
# build/arm64); $SHAPESAC_JOBS jobs (default nproc). Needs the packages of
# scripts/install-deps.sh. docs/portability.md says what is checked and why.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
host_build="${SHAPESAC_BUILD_DIR:-build/ci}"
data="$root/build/no-real-frames"
compare=0
while [ $# -gt 0 ]; do
  case "$1" in
    --compare) compare=1; shift ;;
    --host-build) host_build="${2:?--host-build needs a folder}"; shift 2 ;;
    --data) data="${2:?--data needs a folder}"; shift 2 ;;
    -h|--help) sed -n '2,24p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "test-arm64.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
build="${SHAPESAC_ARM64_BUILD_DIR:-build/arm64}"
jobs="${SHAPESAC_JOBS:-$(nproc)}"
sysroot=/usr/aarch64-linux-gnu

for tool in aarch64-linux-gnu-g++ qemu-aarch64; do
  command -v "$tool" >/dev/null || {
    echo "test-arm64: $tool is missing (bash scripts/install-deps.sh installs it)" >&2; exit 1; }
done
host_cli="$host_build/examples/shapesac_cli/shapesac"
[ "$compare" -eq 0 ] || [ -x "$host_cli" ] || { echo "test-arm64: $host_cli is missing (cmake --build $host_build --target shapesac_cli)" >&2; exit 2; }

# The reduced set: the plane model, and the pipelines whose x86-64 SIMD path
# (SSE2) has a scalar twin that runs on aarch64 (the table-plane band, the
# tabletop object points). The inlier mask and the voxel grid's scalar paths
# are checked by step 3, whose every run goes through them. Each file costs
# about a minute of cross-compiling on CI's cores; the run under qemu is short.
unit_files="plane_model.cpp;pipeline_table_plane.cpp;pipeline_tabletop_objects.cpp"

# 1. Cross build (no Python module, benchmarks or ROS node: the library, the tests, the tool).
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_TOOLCHAIN_FILE="$root/cmake/toolchains/aarch64-linux-gnu.cmake" \
      -DSHAPESAC_WARNINGS_AS_ERRORS=ON -DSHAPESAC_BUILD_BENCHMARKS=OFF -DSHAPESAC_BUILD_PYTHON=OFF \
      -DSHAPESAC_UNIT_TEST_FILES="$unit_files" >"$build.configure.log" \
  || { cat "$build.configure.log"; exit 1; }
targets=(shapesac_tests)
[ "$compare" -eq 0 ] || targets+=(shapesac_cli)
cmake --build "$build" -j "$jobs" --target "${targets[@]}"

# 2. The reduced set under qemu-user (the toolchain file's CMAKE_CROSSCOMPILING_EMULATOR).
status=0
ctest --test-dir "$build" -L '^unit$' --output-on-failure -j "$jobs" 2>&1 | tee "$build/ctest.log" || status=$?
echo "test-arm64: skipped: $(grep -c '(Skipped)$' "$build/ctest.log" || true) (listed above under 'The following tests did not run')"
[ "$status" -eq 0 ] || { echo "test-arm64: unit tests failed under qemu-aarch64" >&2; exit "$status"; }

[ "$compare" -eq 1 ] || { echo "test-arm64: the reduced suite passed under qemu-aarch64 (--compare also compares the tool's results)"; exit 0; }

# 3. The same runs of the tool on x86-64 and on aarch64. results-checksum.sh
# runs <build>/examples/shapesac_cli/shapesac: for aarch64 that is a wrapper
# that starts the cross-built tool under qemu.
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
wrapper="$work/arm64/examples/shapesac_cli/shapesac"
mkdir -p "$(dirname "$wrapper")"
printf '#!/bin/sh\nexec qemu-aarch64 -L %s %q "$@"\n' "$sysroot" "$(cd "$build" && pwd)/examples/shapesac_cli/shapesac" >"$wrapper"
chmod +x "$wrapper"
# Their own notes (skipped folders) go to a log; a failure says so instead of ending silently.
bash scripts/results-checksum.sh --build "$host_build" --data "$data" --keep "$work/x86-64.out" >"$work/x86-64" 2>"$work/x86-64.log" ||
  { cat "$work/x86-64.log" >&2; echo "test-arm64: results-checksum.sh failed with the x86-64 tool" >&2; exit 1; }
bash scripts/results-checksum.sh --build "$work/arm64" --data "$data" --keep "$work/aarch64.out" >"$work/aarch64" 2>"$work/aarch64.log" ||
  { cat "$work/aarch64.log" >&2; echo "test-arm64: results-checksum.sh failed with the aarch64 tool under qemu" >&2; exit 1; }
# Each run's JSON, with every input reduced to its file name (the two runs
# simulate into different folders).
normalise() {
  python3 -c '
import json, sys
def clean(v):
    if isinstance(v, dict):
        return {k: (x.rsplit("/", 1)[-1] if k == "input" and isinstance(x, str) else clean(x)) for k, x in v.items()}
    if isinstance(v, list):
        return [clean(x) for x in v]
    return v
for line in open(sys.argv[1]):
    line = line.strip()
    print(json.dumps(clean(json.loads(line)), sort_keys=True) if line.startswith("{") else line)
' "$1"
}
runs=0
differ=0
while read -r _ name; do
  [ "$name" = total ] && continue
  runs=$((runs + 1))
  if cmp -s <(normalise "$work/x86-64.out/$name.json") <(normalise "$work/aarch64.out/$name.json"); then
    echo "equal    $name"
  else
    echo "DIFFERS  $name"
    diff <(normalise "$work/x86-64.out/$name.json" | tr ',' '\n') <(normalise "$work/aarch64.out/$name.json" | tr ',' '\n') | head -n 8 || true
    differ=$((differ + 1))
  fi
done <"$work/x86-64"
echo "test-arm64: $runs runs of the tool compared with x86-64, $differ differ"
[ "$differ" -eq 0 ]
