// Hough engines against RANSAC on the same synthetic frames:
//
//  * a 30k-point LiDAR-like frame after paper 002 (hallway: ground r_s = 0.145 m
//    below a tilted sensor, two side walls, an end wall, clutter, the
//    operator's hands within 0.35 m), cropped like paper 002 Sec. IV-B: remove
//    r < r_fil = 0.35 m, then the height-limited sphere (r = 2 m, h = 0.2 m)
//    around p_q = r_s n (Eqs. 1-2). Target: the ground plane of the sub-cloud
//    in <= 0.5 ms on one core (paper 002: 2.6 ms for RHT with pre-processing).
//  * a VGA depth-like frame (640 x 480 = 307,200 points, fx = fy = 525): floor,
//    back wall and a table top seen by a camera pitched 25 degrees down.
//
// Counters: planes returned, planes matching the truth (2 degrees, 5 cm), and
// for the ground the share of runs that found it and the mean angle error.
// RHT uses paper 002's Table I values; RANSAC its 1 cm / 0.99 (Table I).
#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/sequential.hpp>
#include <shapesac/hough/randomized_hough.hpp>
#include <shapesac/hough/standard_hough.hpp>
#include <shapesac/spatial/crops.hpp>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

namespace {

using namespace shapesac;
namespace sh = shapesac::hough;

constexpr double kRs = 0.145;  // sphere radius r_s, paper 002 Table I

Eigen::Vector3f to_f(const Eigen::Vector3d& v) { return v.cast<float>(); }

struct LidarFrame {
    PointCloud full;       // 30,000 points
    PointCloud sub;        // after the r_fil filter and the height-limited sphere
    Plane<double> ground;  // in the sensor frame
    std::vector<Plane<double>> truth;  // ground, side walls, end wall (12 m: beyond Table I's rho_max)
    Eigen::Vector3f down;  // ground normal pointing from the sensor to the ground
    LidarFrame() {
        Random rng(2011);
        // World: ground z = 0, sensor (sphere centre) at (0, 0, r_s); hallway along x.
        std::vector<Eigen::Vector3d> w;
        const auto noise = [&] { return rng.normal(0.0, 0.005); };
        for (int i = 0; i < 9000; ++i) {  // ground: density falls off with range like a LiDAR's
            const double r = 0.3 * std::pow(40.0, rng.uniform01()), a = rng.uniform(0, 2 * sh::kPi);
            const double x = r * std::cos(a), y = std::clamp(r * std::sin(a), -1.5, 1.5);
            w.emplace_back(x, y, noise());
        }
        for (int i = 0; i < 12000; ++i) {  // side walls y = +-1.5, 3 m high
            const double y = (i % 2 ? 1.5 : -1.5) + noise();
            w.emplace_back(rng.uniform(-12, 12), y, rng.uniform(0.0, 3.0));
        }
        for (int i = 0; i < 3000; ++i) w.emplace_back(12.0 + noise(), rng.uniform(-1.5, 1.5), rng.uniform(0.0, 3.0));  // end wall
        for (int i = 0; i < 4000; ++i) w.emplace_back(rng.uniform(-8, 8), rng.uniform(-1.4, 1.4), rng.uniform(0.02, 2.5));  // clutter
        for (int i = 0; i < 2000; ++i) {  // hands and the shell within r_fil of the sensor
            const Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
            w.push_back(Eigen::Vector3d(0, 0, kRs) + d.normalized() * rng.uniform(0.15, 0.34));
        }
        // Sensor orientation: rolled and pitched (the sphere rotates freely).
        const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY())).toRotationMatrix();
        PointMatrix pts(Eigen::Index(w.size()), 3);
        for (std::size_t i = 0; i < w.size(); ++i) pts.row(Eigen::Index(i)) = to_f(R.transpose() * (w[i] - Eigen::Vector3d(0, 0, kRs))).transpose();
        full = PointCloud(pts);
        const Eigen::Vector3d n = R.transpose() * Eigen::Vector3d(0, 0, -1);
        down = to_f(n);
        ground = Plane<double>::through(kRs * n, n);
        // A world plane n_w . p_w + d = 0 with p_w = R p + (0, 0, r_s), in the sensor frame.
        const auto sensor = [&](const Eigen::Vector3d& n_w, double d) { return Plane<double>(R.transpose() * n_w, d + n_w.z() * kRs); };
        truth = {ground, sensor(Eigen::Vector3d::UnitY(), -1.5), sensor(Eigen::Vector3d::UnitY(), 1.5), sensor(Eigen::Vector3d::UnitX(), -12.0)};
        sub = crop(full);
    }
    /// Paper 002 Sec. IV-B: geometrical filter (r_fil 0.35 m), then the sub-cloud (Eq. 2).
    PointCloud crop(const PointCloud& cloud) const {
        const PointCloud filtered = cloud.select(spatial::remove_within_radius(cloud, Eigen::Vector3f::Zero(), 0.35f));
        const Eigen::Vector3f p_q = spatial::ground_contact_point(down, float(kRs));
        return filtered.select(spatial::height_limited_sphere(filtered, p_q, down, 2.0f, 0.2f));
    }
};

struct DepthFrame {
    PointCloud cloud;
    std::vector<Plane<double>> truth;  // floor, wall, table (camera frame)
    DepthFrame() {
        Random rng(525);
        const double f = 525.0, cx = 319.5, cy = 239.5, pitch = 25.0 * sh::kPi / 180.0;
        // World axes like the camera's (x right, y down, z forward) before the pitch.
        Eigen::Matrix3d R;
        R << 1, 0, 0, 0, std::cos(pitch), std::sin(pitch), 0, -std::sin(pitch), std::cos(pitch);
        const double floor_y = 1.3, wall_z = 3.5, table_y = 0.55;
        PointMatrix pts(640 * 480, 3);
        for (int v = 0; v < 480; ++v)
            for (int u = 0; u < 640; ++u) {
                const Eigen::Vector3d dc((u - cx) / f, (v - cy) / f, 1.0);
                const Eigen::Vector3d dw = R * dc;
                double t = wall_z / dw.z();
                if (dw.y() > 0) {
                    t = std::min(t, floor_y / dw.y());
                    const double tt = table_y / dw.y();
                    const Eigen::Vector3d hit = tt * dw;
                    if (tt < t && std::abs(hit.x()) < 0.6 && hit.z() > 1.2 && hit.z() < 2.2) t = tt;
                }
                // The hit is t * dw in the world, t * dc in the camera frame (dc.z = 1, so z = t).
                const Eigen::Vector3d p = t * dc * (1.0 + rng.normal(0.0, 0.0012 * t));  // Kinect-like depth noise ~ z^2
                pts.row(v * 640 + u) = p.cast<float>().transpose();
            }
        cloud = PointCloud::organized(640, 480, pts);
        const Eigen::Matrix3d Rt = R.transpose();  // world -> camera
        truth = {Plane<double>(Rt * Eigen::Vector3d(0, -1, 0), floor_y), Plane<double>(Rt * Eigen::Vector3d(0, 0, -1), wall_z),
                 Plane<double>(Rt * Eigen::Vector3d(0, -1, 0), table_y)};
    }
};

const LidarFrame& lidar() {
    static const LidarFrame f;
    return f;
}
const DepthFrame& depth() {
    static const DepthFrame f;
    return f;
}

double angle_deg(const Plane<float>& a, const Plane<double>& b) { return a.cast<double>().angle_to(b) * 180.0 / sh::kPi; }

/// Planes of `found` that match one of `truth` within 2 degrees and 5 cm.
template <class Planes>
double matched(const Planes& found, const std::vector<Plane<double>>& truth) {
    std::size_t m = 0;
    for (const auto& t : truth)
        for (const auto& p : found)
            if (angle_deg(*p.model, t) < 2.0 && p.model->template cast<double>().offset_difference(t) < 0.05) {
                ++m;
                break;
            }
    return double(m);
}

// ---- paper 002's case: the ground plane of the sub-cloud -------------------

void BM_Lidar30k_SubCloudCrop(benchmark::State& state) {
    const LidarFrame& f = lidar();
    for (auto _ : state) benchmark::DoNotOptimize(f.crop(f.full));
    state.counters["points_in"] = double(f.full.size());
    state.counters["points_out"] = double(f.sub.size());
}
BENCHMARK(BM_Lidar30k_SubCloudCrop)->Unit(benchmark::kMillisecond);

void BM_Lidar30k_Ground_RHT(benchmark::State& state) {
    const LidarFrame& f = lidar();
    const sh::RandomizedHough rht;  // Table I
    std::uint64_t seed = 0;
    double err = 0, found = 0, runs = 0;
    for (auto _ : state) {
        const auto r = rht.fit(f.sub, ++seed);
        if (r.found()) {
            err += angle_deg(*r.model, f.ground);
            ++found;
        }
        ++runs;
        benchmark::DoNotOptimize(r);
    }
    state.counters["sub_points"] = double(f.sub.size());
    state.counters["found_share"] = found / runs;
    state.counters["angle_err_deg"] = found ? err / found : -1;
}
BENCHMARK(BM_Lidar30k_Ground_RHT)->Unit(benchmark::kMillisecond);

void BM_Lidar30k_Ground_RANSAC(benchmark::State& state) {
    const LidarFrame& f = lidar();
    const Ransac<Plane<float>> ransac(ConsensusOptions(0.01, 0.99));  // Table I: dist_thresh, probability
    std::uint64_t seed = 0;
    double err = 0, found = 0, runs = 0;
    for (auto _ : state) {
        const auto r = ransac.fit(f.sub, ++seed);
        if (r.found()) {
            err += angle_deg(*r.model, f.ground);
            ++found;
        }
        ++runs;
        benchmark::DoNotOptimize(r);
    }
    state.counters["sub_points"] = double(f.sub.size());
    state.counters["found_share"] = found / runs;
    state.counters["angle_err_deg"] = found ? err / found : -1;
}
BENCHMARK(BM_Lidar30k_Ground_RANSAC)->Unit(benchmark::kMillisecond);

void BM_Lidar30k_Ground_CropPlusRHT(benchmark::State& state) {
    const LidarFrame& f = lidar();
    const sh::RandomizedHough rht;
    std::uint64_t seed = 0;
    for (auto _ : state) {
        const PointCloud sub = f.crop(f.full);
        benchmark::DoNotOptimize(rht.fit(sub, ++seed));
    }
}
BENCHMARK(BM_Lidar30k_Ground_CropPlusRHT)->Unit(benchmark::kMillisecond);

// ---- every plane of the full frames ------------------------------------------

void BM_Lidar30k_AllPlanes_RHT(benchmark::State& state) {
    const LidarFrame& f = lidar();
    sh::RhtOptions o;
    o.max_planes = 4;
    const sh::RandomizedHough rht(o);
    std::uint64_t seed = 0;
    double planes = 0;
    for (auto _ : state) {
        const auto r = rht.detect(f.full, ++seed);
        planes = double(r.size());
        benchmark::DoNotOptimize(r);
    }
    state.counters["planes"] = planes;
    state.counters["matched"] = matched(rht.detect(f.full, 1).planes, f.truth);
}
BENCHMARK(BM_Lidar30k_AllPlanes_RHT)->Unit(benchmark::kMillisecond);

void BM_Lidar30k_AllPlanes_RHT_RhoMax15(benchmark::State& state) {
    // Table I but rho_max 15 m (21 cells of 0.71 m): the end wall at 12 m now counts.
    const LidarFrame& f = lidar();
    sh::RhtOptions o;
    o.max_planes = 4;
    o.ball.rho_max = 15.0;
    o.ball.rho_num = 21;
    const sh::RandomizedHough rht(o);
    std::uint64_t seed = 0;
    double planes = 0;
    for (auto _ : state) {
        const auto r = rht.detect(f.full, ++seed);
        planes = double(r.size());
        benchmark::DoNotOptimize(r);
    }
    state.counters["planes"] = planes;
    state.counters["matched"] = matched(rht.detect(f.full, 1).planes, f.truth);
}
BENCHMARK(BM_Lidar30k_AllPlanes_RHT_RhoMax15)->Unit(benchmark::kMillisecond);

void BM_Lidar30k_AllPlanes_SequentialRANSAC(benchmark::State& state) {
    const LidarFrame& f = lidar();
    const Ransac<Plane<float>> ransac(ConsensusOptions(0.05, 0.99));
    SequentialOptions so;
    so.max_models = 4;
    std::uint64_t seed = 0;
    double planes = 0;
    for (auto _ : state) {
        const auto r = extract_sequential(ransac, f.full, so, ++seed);
        planes = double(r.models.size());
        benchmark::DoNotOptimize(r);
    }
    state.counters["planes"] = planes;
    state.counters["matched"] = matched(extract_sequential(ransac, f.full, so, 1).models, f.truth);
}
BENCHMARK(BM_Lidar30k_AllPlanes_SequentialRANSAC)->Unit(benchmark::kMillisecond);

void BM_Lidar30k_AllPlanes_StandardHough3k(benchmark::State& state) {
    const LidarFrame& f = lidar();
    sh::StandardHoughOptions o;
    o.max_planes = 4;
    o.max_points = 3000;
    const sh::StandardHough sht(o);
    double planes = 0;
    for (auto _ : state) {
        const auto r = sht.detect(f.full, 1);
        planes = double(r.size());
        benchmark::DoNotOptimize(r);
    }
    state.counters["planes"] = planes;
    state.counters["matched"] = matched(sht.detect(f.full, 1).planes, f.truth);
}
BENCHMARK(BM_Lidar30k_AllPlanes_StandardHough3k)->Unit(benchmark::kMillisecond);

void BM_StandardHough_Vote3k(benchmark::State& state) {
    // The standard HT's cost: voters x directions.
    const LidarFrame& f = lidar();
    const sh::StandardHough sht;
    std::vector<Index> voters;
    for (Index i = 0; i < f.full.size() && voters.size() < 3000; i += 10) voters.push_back(i);
    for (auto _ : state) benchmark::DoNotOptimize(sht.vote(f.full.view(), voters));
    state.counters["vote_tries_per_s"] = benchmark::Counter(double(voters.size() * sht.layout().directions()),
                                                            benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_StandardHough_Vote3k)->Unit(benchmark::kMillisecond);

void BM_VGA_AllPlanes_RHT(benchmark::State& state) {
    const DepthFrame& f = depth();
    sh::RhtOptions o;
    o.max_planes = 3;
    const sh::RandomizedHough rht(o);
    std::uint64_t seed = 0;
    double planes = 0;
    for (auto _ : state) {
        const auto r = rht.detect(f.cloud, ++seed);
        planes = double(r.size());
        benchmark::DoNotOptimize(r);
    }
    state.counters["points"] = double(f.cloud.size());
    state.counters["planes"] = planes;
    state.counters["matched"] = matched(rht.detect(f.cloud, 1).planes, f.truth);
}
BENCHMARK(BM_VGA_AllPlanes_RHT)->Unit(benchmark::kMillisecond);

void BM_VGA_AllPlanes_SequentialRANSAC(benchmark::State& state) {
    const DepthFrame& f = depth();
    const Ransac<Plane<float>> ransac(ConsensusOptions(0.05, 0.99));
    SequentialOptions so;
    so.max_models = 3;
    std::uint64_t seed = 0;
    double planes = 0;
    for (auto _ : state) {
        const auto r = extract_sequential(ransac, f.cloud, so, ++seed);
        planes = double(r.models.size());
        benchmark::DoNotOptimize(r);
    }
    state.counters["points"] = double(f.cloud.size());
    state.counters["planes"] = planes;
    state.counters["matched"] = matched(extract_sequential(ransac, f.cloud, so, 1).models, f.truth);
}
BENCHMARK(BM_VGA_AllPlanes_SequentialRANSAC)->Unit(benchmark::kMillisecond);

void BM_VGA_AllPlanes_StandardHough3k(benchmark::State& state) {
    const DepthFrame& f = depth();
    sh::StandardHoughOptions o;
    o.max_planes = 3;
    o.max_points = 3000;
    const sh::StandardHough sht(o);
    double planes = 0;
    for (auto _ : state) {
        const auto r = sht.detect(f.cloud, 1);
        planes = double(r.size());
        benchmark::DoNotOptimize(r);
    }
    state.counters["points"] = double(f.cloud.size());
    state.counters["planes"] = planes;
    state.counters["matched"] = matched(sht.detect(f.cloud, 1).planes, f.truth);
}
BENCHMARK(BM_VGA_AllPlanes_StandardHough3k)->Unit(benchmark::kMillisecond);

}  // namespace
