#!/usr/bin/env bash
# One checksum over what the library computes on simulated and real frames:
# the `shapesac` tool's JSON for every subcommand and engine over simulated
# tabletop, time-of-flight and LiDAR frames (fixed seeds) and over the real
# frames of ../shared/data/real (or --data DIR), with the timing fields
# removed. A change that should not change results (a refactoring, a new
# kernel, another compiler) must leave it identical.
#
#   scripts/results-checksum.sh [--build DIR] [--data DIR] [--keep DIR]
#
# Prints one line per run ("<sha256>  <run>") and the total last. --keep DIR
# keeps the JSON (one file per run) there, to diff two trees' outputs.
# The build folder needs the shapesac_cli target (default build/dev).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build/dev"
data="$root/../shared/data/real"
keep=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$(cd "${2:?--build needs a folder}" && pwd)"; shift 2 ;;
    --data) data="${2:?--data needs a folder}"; shift 2 ;;
    --keep) keep="${2:?--keep needs a folder}"; shift 2 ;;
    -h|--help) sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "results-checksum.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
shapesac="$build/examples/shapesac_cli/shapesac"
[ -x "$shapesac" ] || { echo "results-checksum.sh: $shapesac is missing (ninja -C $build shapesac_cli)" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
out="${keep:-$work/out}"
mkdir -p "$out"

# The JSON of one run without its timing fields (they change from run to run)
# and with each input's folder dropped (only its file name is part of the result).
strip_times() {
  python3 -c '
import json, sys
def clean(v):
    if isinstance(v, dict):
        return {k: (x.rsplit("/", 1)[-1] if k == "input" else clean(x)) for k, x in v.items()
                if not (k.endswith("_ms") or k in ("seconds", "output"))}
    if isinstance(v, list):
        return [clean(x) for x in v]
    return v
for line in sys.stdin:
    line = line.strip()
    if line:
        print(json.dumps(clean(json.loads(line)), sort_keys=True))
'
}

run() {
  local name="$1"; shift
  # A failing input is part of the result too: its exit code is kept, not fatal.
  local rc=0
  "$shapesac" "$@" --json 2>"$out/$name.err" | strip_times >"$out/$name.json" || rc=$?
  echo "exit $rc" >>"$out/$name.json"
  printf '%s  %s\n' "$(sha256sum <"$out/$name.json" | cut -d' ' -f1)" "$name"
}

sim="$work/sim"
"$shapesac" simulate --kind tabletop --count 8 --seed 2026 --out "$sim/tabletop" >/dev/null
"$shapesac" simulate --kind tabletop_tof --count 4 --seed 2026 --out "$sim/tof" >/dev/null
"$shapesac" simulate --kind lidar --count 6 --seed 2026 --out "$sim/lidar" >/dev/null
tabletop_png=("$sim"/tabletop/scene_*.png)
tabletop_pcd=("$sim"/tabletop/scene_*.pcd)
tof_pcd=("$sim"/tof/scene_*.pcd)
lidar=("$sim"/lidar/*.pcd)

{
  run sim-table table "${tabletop_png[@]}"
  run sim-objects objects "${tabletop_png[@]}"
  run sim-shapes shapes "${tabletop_pcd[@]:0:3}"
  run sim-tof-objects objects "${tof_pcd[@]}"
  run sim-ground ground "${lidar[@]}"
  for engine in ransac msac mlesac lmeds prosac rht lsq; do
    run "sim-fit-plane-$engine" fit --model plane --engine "$engine" "${tabletop_pcd[@]:0:3}"
  done
  for engine in ransac msac prosac; do
    run "sim-fit-cylinder-$engine" fit --model cylinder --engine "$engine" --radius-max 0.2 "${tabletop_pcd[@]:0:2}"
  done
  run sim-fit-cylinder-lsq fit --model cylinder --engine lsq "${tabletop_pcd[@]:0:1}"
  run sim-fit-cuboid fit --model cuboid "${tabletop_pcd[@]:0:2}"

  if [ -d "$data/mosd-learn" ]; then
    mosd=("$data"/mosd-learn/learn*.pcd)
    run real-mosd-table table "${mosd[@]}"
    run real-mosd-objects objects "${mosd[@]}"
    run real-mosd-fit-plane fit --model plane "${mosd[@]:0:6}"
  else
    echo "skipped: $data/mosd-learn is absent" >&2
  fi
  if [ -d "$data/pcl" ]; then
    run real-pcl-fit-plane fit --model plane "$data"/pcl/*.pcd
    run real-pcl-table table "$data/pcl/table_scene_mug_stereo_textured.pcd"
    run real-pcl-shapes shapes "$data/pcl/milk.pcd"
  fi
  # `if`, not `[ -d ] && run`: an absent folder must not end the group with
  # status 1, which set -e and pipefail would turn into a silent exit.
  if [ -d "$data/pyransac3d" ]; then run real-caixa-fit-cuboid fit --model cuboid "$data/pyransac3d/caixa.ply"; fi
  if [ -d "$data/kitti" ]; then run real-kitti-ground ground "$data"/kitti/velodyne/*.bin; fi
  if [ -d "$data/tum" ]; then run real-tum-table table "$data/tum/TUM_depth.png" --depth-scale 0.0002; fi
} | tee "$work/lines"
printf '%s  total\n' "$(cut -d' ' -f1 "$work/lines" | sha256sum | cut -d' ' -f1)"
