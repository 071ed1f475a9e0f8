#!/usr/bin/env bash
# Peer benchmarks and the roofline (docs/performance.md), in one command:
#   scripts/bench-peers.sh            # build, run everything, rewrite the tables and plots
#   scripts/bench-peers.sh --report   # only rewrite the tables and plots from the last run's JSON
# Needs the peers and gnuplot from Debian (not in scripts/debian-packages.txt:
# CI never builds the peers):
#   sudo apt-get install -y libpcl-dev libopen3d-dev gnuplot-nox
# Builds in Release with Debian's baseline flags (no -march=native) into
# build/peers (SHAPESAC_BUILD_DIR to change). Not native: PCL's libraries are
# built for baseline x86-64, where Eigen aligns to 16 bytes; a translation unit
# built with AVX aligns PCL's Eigen members to 32 or 64, the two disagree on
# the layout of PCL's objects, and SACSegmentationFromNormals crashed ("double
# free or corruption") in the native build. SHAPESAC_NATIVE=ON at your own
# risk (Open3D and our own rows are not affected). Environment:
#   SHAPESAC_PEER_LIMIT_S   seconds one peer call may take before it is killed (default 60)
#   SHAPESAC_PEER_FILTER    --benchmark_filter for the peer binary (default: all)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${SHAPESAC_PERF_OUT:-$root/docs/performance}"   # JSON, data files and PNGs
doc="${SHAPESAC_PERF_DOC:-$root/docs/performance.md}"  # its tables are rewritten in place
mkdir -p "$out"
if [ "${1:-}" != "--report" ]; then
  build="${SHAPESAC_BUILD_DIR:-build/peers}"
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSHAPESAC_BUILD_TESTS=OFF -DSHAPESAC_BUILD_EXAMPLES=OFF \
        -DSHAPESAC_BUILD_PEER_BENCHMARKS=ON -DSHAPESAC_NATIVE="${SHAPESAC_NATIVE:-OFF}" \
        -DSHAPESAC_DATA_DIR="$(cd "$root/.." && pwd)/shared/data/real"
  cmake --build "$build" -j "$(nproc)" --target shapesac_bench shapesac_peer_bench
  # One core for everyone: Open3D's RANSAC loop is OpenMP-parallel (its rows
  # report process CPU time anyway, so threads would not flatter it).
  export OMP_NUM_THREADS=1
  "$build/benchmarks/shapesac_bench" --benchmark_filter='Roofline|FitPlaneThreads|PlaneFitPeakMemory' \
      --benchmark_out="$out/roofline.json" --benchmark_out_format=json
  "$build/benchmarks/peers/shapesac_peer_bench" --benchmark_filter="${SHAPESAC_PEER_FILTER:-.}" \
      --benchmark_out="$out/peers.json" --benchmark_out_format=json
fi
python3 - "$out" "$doc" <<'PY'
import json, math, os, re, subprocess, sys
out, doc = sys.argv[1], sys.argv[2]
peers = json.load(open(os.path.join(out, "peers.json")))
roof = json.load(open(os.path.join(out, "roofline.json")))

def rows(data):
    r = {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration": continue
        name = re.sub(r"/iterations:\d+|/manual_time|/real_time", "", b["name"])
        r[name] = b
    return r
P, R = rows(peers), rows(roof)

def ms(b):
    if b is None: return None
    if b.get("error_occurred"): return None
    t = b["real_time"]  # manual time = the call's CPU time
    return {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]] * t

def cell_time(b):
    if b is None: return "—"
    if b.get("error_occurred"): return "**" + b.get("error_message", "error") + "**"
    t = ms(b)
    return f"{t:.3g}" if t < 100 else f"{t:.0f}"

impls = ["ours_ransac", "ours_msac", "ours_prosac", "ours_mlesac", "ours_lmeds",
         "pcl_ransac", "pcl_msac", "pcl_prosac", "pcl_mlesac", "pcl_lmeds", "pcl_rransac", "pcl_rmsac",
         "open3d_segment_plane"]
sizes = ["30000", "300000", "1000000", "10000000"]
label = {"30000": "30k", "300000": "300k", "1000000": "1M", "10000000": "10M"}
lines = []
host = peers.get("context", {})
caches = ", ".join(f"{c.get('size', 0) // 1024} KiB L{c.get('level', '?')}{'d' if c.get('type') == 'Data' else ''}"
                   for c in host.get("caches", []) if c.get("type") in ("Data", "Unified"))
lines.append(f"Machine (as the benchmark recorded it): {host.get('num_cpus','?')} CPUs at {host.get('mhz_per_cpu','?')} MHz"
             + (f", caches {caches}" if caches else "") + ".")
lines.append("")

# --- targets -------------------------------------------------------------------
lines.append("### Dominant plane at 300k points: the targets")
lines.append("")
lines.append("| input | ours RANSAC (ms) | PCL RANSAC (ms) | PCL / ours | Open3D (ms) | Open3D / ours | PCL inliers vs ours | Open3D inliers vs ours |")
lines.append("|---|---|---|---|---|---|---|---|")
for kind in ["camera", "lidar"]:
    key = f"{kind}/300000"
    o, p, d = P.get(f"Plane/ours_ransac/{key}"), P.get(f"Plane/pcl_ransac/{key}"), P.get(f"Plane/open3d_segment_plane/{key}")
    def ratio(a, b):
        return f"**{ms(a)/ms(b):.0f}×**" if ms(a) and ms(b) else "—"
    def dinl(b):
        return f"{b['inlier_diff_pct']:+.2f} %, {b['angle_deg']:.2f}°" if b and not b.get("error_occurred") else "—"
    lines.append(f"| simulated {kind}, 300k | {cell_time(o)} | {cell_time(p)} | {ratio(p, o)} | {cell_time(d)} | {ratio(d, o)} | {dinl(p)} | {dinl(d)} |")
lines.append("")

# --- time against N --------------------------------------------------------------
for kind in ["camera", "lidar"]:
    lines.append(f"### Plane, simulated {kind}: CPU time (ms) against N; inliers vs our RANSAC (%), angle to its normal")
    lines.append("")
    lines.append("| implementation | " + " | ".join(label[s] for s in sizes) + " | agreement at 300k |")
    lines.append("|---|" + "---|" * (len(sizes) + 1))
    for im in impls:
        bs = [P.get(f"Plane/{im}/{kind}/{s}") for s in sizes]
        if all(b is None for b in bs): continue
        b3 = P.get(f"Plane/{im}/{kind}/300000")
        agree = f"{b3['inlier_diff_pct']:+.2f} %, {b3['angle_deg']:.2f}°" if b3 and not b3.get("error_occurred") else "—"
        lines.append(f"| {im} | " + " | ".join(cell_time(b) for b in bs) + f" | {agree} |")
    lines.append("")
    with open(os.path.join(out, f"plane_{kind}.dat"), "w") as f:
        f.write("# N " + " ".join(impls) + "\n")
        for s in sizes:
            vals = []
            for im in impls:
                t = ms(P.get(f"Plane/{im}/{kind}/{s}"))
                vals.append(f"{t:.6g}" if t else "NaN")
            f.write(s + " " + " ".join(vals) + "\n")

# --- real frames ------------------------------------------------------------------
reals = sorted({k.split("/", 2)[2] for k in P if k.startswith("Plane/") and "/real/" in k})
if reals:
    lines.append("### Plane, real frames: CPU time (ms), inliers vs our RANSAC, angle to its normal")
    lines.append("")
    lines.append("| implementation | " + " | ".join(os.path.basename(r) for r in reals) + " |")
    lines.append("|---|" + "---|" * len(reals))
    for im in impls:
        cells = []
        for r in reals:
            b = P.get(f"Plane/{im}/{r}")
            if b is None: cells.append("—"); continue
            if b.get("error_occurred"): cells.append(cell_time(b)); continue
            cells.append(f"{cell_time(b)} ({b['inlier_diff_pct']:+.1f} %, {b['angle_deg']:.1f}°)")
        if any(c != "—" for c in cells): lines.append(f"| {im} | " + " | ".join(cells) + " |")
    lines.append("")

# --- cylinder ---------------------------------------------------------------------
cyl = [k for k in P if k.startswith("Cylinder/") and not k.startswith("Cylinder/paired_")]
paired = [k for k in P if k.startswith("Cylinder/paired_")]
def add_table(columns, keys, name_of, cells_of):
    """A markdown table, one row per benchmark in keys (sorted); a failed row
    keeps its name and error message, its other cells empty."""
    lines.append("| " + " | ".join(columns) + " |")
    lines.append("|" + "---|" * len(columns))
    for k in sorted(keys):
        b = P[k]
        if b.get("error_occurred"):
            lines.append(f"| {name_of(k)} | {cell_time(b)} |" + " |" * (len(columns) - 2)); continue
        lines.append(f"| {name_of(k)} | " + " | ".join(cells_of(b)) + " |")
    lines.append("")

if cyl:
    lines.append("### Cylinder: the mug scene (after table removal, normals k = 50)")
    lines.append("")
    add_table(["implementation", "CPU time (ms)", "inliers", "radius (mm)", "axis to table normal",
               "axis to PCL's published", "published axis point offset (mm)"], cyl,
              lambda k: k.split('/')[1],
              lambda b: [cell_time(b), f"{b['inliers']:.0f}", f"{b['radius_mm']:.1f}",
                         f"{b.get('axis_to_table_normal_deg', float('nan')):.1f}°",
                         f"{b.get('axis_to_published_deg', float('nan')):.1f}°",
                         f"{b.get('published_point_offset_mm', float('nan')):.1f}"])
if paired:
    # PCL and ours back to back in every iteration (cylinder_pcl.cpp): the
    # median of the per-iteration ratios, not a quotient of two rows.
    lines.append("Paired (every iteration runs PCL and ours back to back; medians, and the median per-iteration ratio):")
    lines.append("")
    add_table(["pair", "PCL (ms)", "ours (ms)", "PCL / ours", "PCL inliers", "our inliers"], paired,
              lambda k: k.split('/')[1][len("paired_"):],
              lambda b: [f"{b['peer_ms']:.3g}", f"{b['ours_ms']:.3g}", f"**{b['ratio']:.1f}×**",
                         f"{b['peer_inliers']:.0f}", f"{b['ours_inliers']:.0f}"])

# --- spatial ----------------------------------------------------------------------
sp = sorted({(k.split("/")[1], k.split("/", 3)[3]) for k in P if k.startswith("Spatial/")})
if sp:
    lines.append("### Voxel grid (1 cm), Euclidean clustering (2 cm, ≥ 50 points, after plane removal), normals (k = 16)")
    lines.append("")
    lines.append("| operation | input | points | ours (ms) | PCL (ms) | PCL / ours | agreement |")
    lines.append("|---|---|---|---|---|---|---|")
    for op, key in sp:
        o, p = P.get(f"Spatial/{op}/ours/{key}"), P.get(f"Spatial/{op}/pcl/{key}")
        ratio = f"{ms(p)/ms(o):.1f}×" if ms(o) and ms(p) else "—"
        agree = ""
        if o and p and not p.get("error_occurred"):
            if op == "voxel_grid": agree = f"voxels {o['voxels']:.0f} / {p['voxels']:.0f}"
            elif op == "euclidean_clusters": agree = f"clusters {o['clusters']:.0f} / {p['clusters']:.0f}, largest {o['largest']:.0f} / {p['largest']:.0f}"
            else: agree = f"median angle {p['median_angle_to_ours_deg']:.2f}°"
        pts = (o or p or {}).get("points", 0)
        lines.append(f"| {op} | {key} | {pts:.0f} | {cell_time(o)} | {cell_time(p)} | {ratio} | {agree} |")
    lines.append("")

# --- roofline ---------------------------------------------------------------------
def cpu_ms(b):
    return {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]] * b["cpu_time"]
fma = R.get("BM_RooflineFma")
fma2 = R.get("BM_RooflineFma/threads:2")
fma_rate = fma["fma_per_s"] if fma else float("nan")
lines.append("### Roofline of the residual kernel (12 bytes and 3 FMA = 6 flops per point)")
lines.append("")
lines.append(f"Peak FMA rate, one core: {fma_rate/1e9:.1f} G FMA/s ({2*fma_rate/1e9:.0f} Gflop/s)"
             + (f"; two threads: {fma2['fma_per_s']/1e9:.1f} G FMA/s" if fma2 else "")
             + f" → compute bound {fma_rate/3/1e9:.1f} G points/s.")
tri = [R.get(f"BM_RooflineTriad/{n}") for n in ["1000000", "10000000"]]
if all(tri):
    lines.append(f"STREAM triad: {tri[0]['bytes_per_second']/1e9:.1f} GB/s (12 MB), {tri[1]['bytes_per_second']/1e9:.1f} GB/s (120 MB).")
lines.append("")
lines.append("| N | working set | read bandwidth (GB/s) | bound (G points/s) | kernel (G points/s) | kernel share of bound | whole RANSAC fit (ms) | fit ns/point |")
lines.append("|---|---|---|---|---|---|---|---|")
with open(os.path.join(out, "roofline.dat"), "w") as f:
    f.write("# N read_GBps bound_Gpts kernel_Gpts fit_ns_per_point\n")
    for n in ["30000", "100000", "300000", "1000000", "3000000", "10000000"]:
        rd, k, fit = R.get(f"BM_RooflineRead/{n}"), R.get(f"BM_RooflineKernel/{n}"), R.get(f"BM_RooflineFitPlane/{n}")
        if not rd or not k: continue
        bw = rd["bytes_per_second"]
        bound = min(bw / 12, fma_rate / 3)
        kr = k["items_per_second"]
        fit_ms = cpu_ms(fit) if fit else float("nan")
        nspp = fit["ns_per_point"] * 1e9 if fit and "ns_per_point" in fit else float("nan")
        lines.append(f"| {int(n):,} | {12*int(n)/1e6:.2f} MB | {bw/1e9:.1f} | {bound/1e9:.2f} | {kr/1e9:.2f} | **{100*kr/bound:.0f} %** | {fit_ms:.3g} | {nspp:.2f} |")
        f.write(f"{n} {bw/1e9:.4g} {bound/1e9:.4g} {kr/1e9:.4g} {nspp:.4g}\n")
for n in ["1000000", "10000000"]:
    rd, k = R.get(f"BM_RooflineRead/{n}/threads:2"), R.get(f"BM_RooflineKernel/{n}/threads:2")
    k1 = R.get(f"BM_RooflineKernel/{n}")
    if rd and k:
        # CPU time is summed over the two threads: the aggregate rate is twice the reported one.
        bw2, k2 = 2 * rd["bytes_per_second"], 2 * k["items_per_second"]
        bound = min(bw2 / 12, 2 * fma_rate / 3)
        sp1 = f" ({k2/k1['items_per_second']:.2f}× one thread)" if k1 else ""
        lines.append(f"| {int(n):,}, 2 threads | {12*int(n)/1e6:.2f} MB | {bw2/1e9:.1f} | {bound/1e9:.2f} | "
                     f"{k2/1e9:.2f}{sp1} | **{100*k2/bound:.0f} %** | | |")
lines.append("")
t1, t2 = R.get("BM_FitPlaneThreads/1000000/1"), R.get("BM_FitPlaneThreads/1000000/2")
if t1 and t2:
    lines.append(f"Whole RANSAC fit on 1M points (`options.threads`): wall time 1 thread {ms(t1):.3g} ms, 2 threads {ms(t2):.3g} ms "
                 f"(**{ms(t1)/ms(t2):.2f}×** in wall time on the loaded VM); CPU time of the calling thread {cpu_ms(t1):.3g} ms and "
                 f"{cpu_ms(t2):.3g} ms (**{cpu_ms(t1)/cpu_ms(t2):.2f}×**: the upper bound two free cores would give), "
                 f"CPU time of all threads {t1['cpu_ms']:.3g} ms and {t2['cpu_ms']:.3g} ms.")
m = R.get("BM_PlaneFitPeakMemory/10000000")
if m and not m.get("error_occurred"):
    lines.append(f"Peak memory of a 10M-point fit: cloud {m['cloud_MB']:.0f} MB, the fit adds {m['fit_extra_MB']:.1f} MB at its peak: "
                 f"**{m['peak_over_cloud']:.2f}× the cloud**.")
lines.append("")

text = open(doc).read()
begin, end = "<!-- bench-peers:begin -->", "<!-- bench-peers:end -->"
new = begin + "\n" + "\n".join(lines) + "\n" + end
text = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda _: new, text, flags=re.S) if begin in text else text + "\n" + new + "\n"
open(doc, "w").write(text)

gp = f"""
set terminal pngcairo size 900,600 noenhanced
set logscale xy
set grid
set key outside right
set xlabel 'points N'
set ylabel 'CPU time per fit (ms)'
"""
for kind in ["camera", "lidar"]:
    cols = [i for i, im in enumerate(impls) if any(P.get(f"Plane/{im}/{kind}/{s}") for s in sizes)]
    if not cols: continue
    plots = ", ".join(f"'{out}/plane_{kind}.dat' using 1:{i+2} with linespoints lw 2 title '{impls[i]}'" for i in cols)
    gp += f"set output '{out}/plane_{kind}.png'\nset title 'Dominant plane, simulated {kind} frames (timed-out rows missing)'\nplot {plots}\n"
gp += f"""set output '{out}/roofline.png'
set title 'Residual kernel against the bound min(read bandwidth / 12 B, FMA rate / 3)'
set ylabel 'G points/s'
plot '{out}/roofline.dat' using 1:3 with linespoints lw 2 title 'bound (measured)', '{out}/roofline.dat' using 1:4 with linespoints lw 2 title 'kernel (count_within)'
"""
subprocess.run(["gnuplot"], input=gp.encode(), check=True)
print("wrote", doc, "and the plots in", out)
PY
