#!/usr/bin/env bash
# The README's main job: installs missing Debian packages, builds the
# `shapesac` command-line tool (Release), simulates one Kinect tabletop frame
# with ground truth, and finds its table, cups and boxes:
#   shapesac simulate --kind tabletop --count 1 --seed S --out DIR
#   shapesac objects DIR/scene_000000.png --json --output DIR/objects.png
# The JSON goes to stdout; the picture (table red, cups green, boxes blue)
# and the frame's ground truth stay in DIR.
#
#   scripts/demo.sh [--seed S] [--out DIR]
#   scripts/demo.sh --estimators [estimator_comparison options]   # the older demo: every estimator on a noisy scene
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
build="${SHAPESAC_BUILD_DIR:-build/demo}"
seed=1
out=""
estimators=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seed) seed="${2:?--seed needs a value}"; shift 2 ;;
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    --estimators) estimators=1; shift; break ;;
    -h|--help)
      sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
      exit 0 ;;
    *) echo "demo.sh: unknown option '$1' (see scripts/demo.sh --help)" >&2; exit 2 ;;
  esac
done
out="${out:-$build/demo-frame}"

bash scripts/install-deps.sh
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSHAPESAC_BUILD_TESTS=OFF -DSHAPESAC_BUILD_BENCHMARKS=OFF >/dev/null
if [ "$estimators" -eq 1 ]; then
  cmake --build "$build" --target estimator_comparison -j "$(nproc)"
  exec "$build/examples/estimator_comparison/estimator_comparison" "$@"
fi
cmake --build "$build" --target shapesac_cli -j "$(nproc)"
shapesac="$build/examples/shapesac_cli/shapesac"

"$shapesac" simulate --kind tabletop --count 1 --seed "$seed" --out "$out"
frame="$out/scene_000000.png"
picture="$out/objects.png"
echo
echo "\$ shapesac objects $frame --json --output $picture"
"$shapesac" objects "$frame" --json --output "$picture"
echo
"$shapesac" objects "$frame"
echo
echo "picture:      $picture (table red, cups green, boxes blue)"
echo "ground truth: $out/scene_000000.json (the simulator's table plane and objects, to compare)"
echo "more:         $shapesac --help, docs/cli.md"
