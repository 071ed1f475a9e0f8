// shapesac_ground_normal — paper 002's ground-plane normal, frame by frame.
//
//   shapesac_ground_normal INPUT [--filter none|geo|kdtree] [--subcloud geo|knn]
//                          [--method lsf|pca|ransac|rht] [--sphere-radius R] ...
//   shapesac_ground_normal --evaluate DIR [--plot FILE] [--max-frames N]
//
// INPUT is a simulator LiDAR dataset (shapesac_simulate --kind lidar: PCD
// frames with ground truth), a folder of PCD / KITTI .bin frames (sorted by
// name, one sequence), or one such file. The previous frame's normal seeds the
// next frame's sub-cloud. For simulated frames --imu picks the orientation the
// tracker is given: exact (the truth pose), realistic (the truth with an IMU
// filter's tilt error: eval::SimulatedImu) or none (the normal carried in the
// sensor frame, alpha_max against the previous normal).
//
// --evaluate runs all 6 pre-processing combinations x 4 methods over a
// simulated dataset with each of the three IMUs and prints paper 002's
// Table II (pre-processing runtime) and Table III (runtime, MAE, MedAE, fail
// rate) per IMU, the per-experiment errors of geo-geo + RANSAC, a single-frame
// check of `shapesac ground --prev-normal` (prior 10 deg off, no gravity), and
// plots the exact-IMU angle error over time like Fig. 6 (PNG through gnuplot;
// skipped with a message when gnuplot is absent). The error is Eq. 6's in the
// world frame of the IMU the tracker had (paper 002 step 4), so an IMU's tilt
// error shows in it as it does on the robot; without an IMU there is no world
// frame, and the error is the 3-D angle to the true normal.
#include <shapesac/eval/ground_normal_metrics.hpp>
#include <shapesac/eval/progress.hpp>
#include <shapesac/io/read_input.hpp>
#include <shapesac/pipelines/ground_normal.hpp>
#include <shapesac/sim/ground_truth_json.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace shapesac;
using namespace shapesac::pipelines;
namespace fs = std::filesystem;

struct Frame {
    fs::path cloud_file;
    std::optional<sim::GroundTruth> truth;
};

/// The frames of INPUT in sequence order (see the file comment).
std::vector<Frame> list_frames(const fs::path& input) {
    std::vector<Frame> frames;
    if (!fs::exists(input)) throw InvalidArgument("input " + input.string() + " does not exist");
    if (fs::is_regular_file(input)) {
        frames.push_back({input, std::nullopt});
        return frames;
    }
    const fs::path index = input / "dataset.json";
    if (fs::exists(index)) {
        std::ifstream in(index);
        const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
        if (j.is_discarded() || !j.contains("scenes") || !j["scenes"].is_array())
            throw ParseError(index.string() + ": expected a shapesac dataset index with a \"scenes\" array");
        for (const auto& s : j["scenes"]) {
            const std::string stem = s.get<std::string>();
            Frame f{input / (stem + ".pcd"), std::nullopt};
            if (fs::exists(input / (stem + ".json"))) f.truth = sim::read_ground_truth((input / (stem + ".json")).string());
            frames.push_back(std::move(f));
        }
        return frames;
    }
    for (const auto& e : fs::directory_iterator(input)) {
        const std::string ext = io::lower_extension(e.path());
        if (e.is_regular_file() && (ext == ".pcd" || ext == ".bin")) frames.push_back({e.path(), std::nullopt});
    }
    std::sort(frames.begin(), frames.end(), [](const Frame& a, const Frame& b) { return a.cloud_file < b.cloud_file; });
    if (frames.empty()) throw InvalidArgument("no .pcd or .bin frames in " + input.string());
    return frames;
}

PointCloud load_cloud(const fs::path& file) {
    return io::read_input(file).data.cloud;
}

/// A new run starts where the simulator's frame counter restarts or the experiment changes.
bool starts_run(const std::vector<Frame>& frames, std::size_t i) {
    if (i == 0) return true;
    const auto& a = frames[i - 1].truth;
    const auto& b = frames[i].truth;
    if (!a || !b) return false;
    return b->frame == 0 || a->environment != b->environment;
}


double deg(double rad) { return rad * 180.0 / 3.14159265358979323846; }

double full_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return deg(std::atan2(a.cross(b).norm(), a.dot(b))); }


struct Combination {
    GroundFilter filter;
    GroundSubCloud subcloud;
    std::string name() const {
        const char* f = filter == GroundFilter::None ? "none" : filter == GroundFilter::Geometric ? "geo" : "kdt";
        const char* s = subcloud == GroundSubCloud::Geometric ? "geo" : "kdt";
        return std::string(f) + "-" + s;
    }
    const char* complexity() const { return filter == GroundFilter::KdTree || subcloud == GroundSubCloud::Knn ? "O(n log n)" : "O(n)"; }
};

// Table II's row order.
const std::vector<Combination> kCombinations = {
    {GroundFilter::None, GroundSubCloud::Geometric},   {GroundFilter::None, GroundSubCloud::Knn},
    {GroundFilter::KdTree, GroundSubCloud::Geometric}, {GroundFilter::Geometric, GroundSubCloud::Geometric},
    {GroundFilter::Geometric, GroundSubCloud::Knn},    {GroundFilter::KdTree, GroundSubCloud::Knn}};
const std::vector<GroundMethod> kMethods = {GroundMethod::Lsf, GroundMethod::Pca, GroundMethod::Ransac, GroundMethod::Rht};

struct Cell {
    eval::AngleErrorAccumulator inclination;  // paper 002's metric (radians inside)
    eval::AngleErrorAccumulator full;         // 3-D angle between the normals
    double total_ms = 0, pre_ms = 0;
    std::size_t frames = 0;

    void add(const GroundNormalResult& r, double inclination_err_deg, double full_err_deg) {
        ++frames;
        total_ms += r.elapsed_ms;
        pre_ms += r.preprocess_ms;
        if (r.failed) {
            inclination.add_failure();
            full.add_failure();
            return;
        }
        inclination.add(inclination_err_deg * 3.14159265358979323846 / 180.0);
        full.add(full_err_deg * 3.14159265358979323846 / 180.0);
    }
};

/// Where the tracker's orientation comes from (see the file comment).
enum class ImuMode { Exact, Realistic, None };
const char* to_string(ImuMode m) { return m == ImuMode::Exact ? "exact" : m == ImuMode::Realistic ? "realistic" : "none"; }
ImuMode imu_mode_from_string(const std::string& s) {
    if (s == "exact") return ImuMode::Exact;
    if (s == "realistic") return ImuMode::Realistic;
    if (s == "none") return ImuMode::None;
    throw InvalidArgument("--imu: expected exact, realistic or none (got '" + s + "')");
}

/// `n` turned by `deg` degrees about an axis perpendicular to it, drawn from `rng`.
Eigen::Vector3d tilted(const Eigen::Vector3d& n, double deg_off, Random& rng) {
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    const double a = rng.uniform(0.0, 2.0 * 3.14159265358979323846);
    const Eigen::Vector3d axis = std::cos(a) * u + std::sin(a) * v;
    return Eigen::AngleAxisd(deg_off * 3.14159265358979323846 / 180.0, axis.normalized()) * n;
}

/// Fig. 6: the angle error of geo-geo + RANSAC over time, one panel per experiment.
void plot_errors(const fs::path& png, const std::vector<std::pair<std::string, std::vector<double>>>& runs, double rate_hz) {
    if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
        std::printf("plot skipped: gnuplot not found (Debian package gnuplot-nox)\n");
        return;
    }
    const fs::path dat = fs::path(png).replace_extension(".dat"), gp = fs::path(png).replace_extension(".gp");
    std::ofstream d(dat);
    d << "# time_s angle_error_deg (NaN: failed frame), one block per experiment\n";
    for (const auto& [name, errs] : runs) {
        d << "# " << name << "\n";
        for (std::size_t k = 0; k < errs.size(); ++k) d << double(k) / rate_hz << " " << (std::isnan(errs[k]) ? std::string("NaN") : std::to_string(errs[k])) << "\n";
        d << "\n\n";
    }
    d.close();
    std::ofstream g(gp);
    g << "set terminal pngcairo size 900," << 160 * runs.size() + 60 << " font 'sans,9'\n";
    g << "set output '" << png.string() << "'\n";
    g << "set multiplot layout " << runs.size() << ",1 title 'geo-geo + RANSAC: absolute inclination error per frame (paper 002 Fig. 6)'\n";
    g << "set termoption noenhanced\nset datafile missing 'NaN'\nset ylabel 'error [deg]'\nset grid\nunset key\n";
    for (std::size_t r = 0; r < runs.size(); ++r) {
        if (r + 1 == runs.size()) g << "set xlabel 'time [s]'\n";
        g << "set title '" << runs[r].first << "' offset 0,-0.8\n";
        g << "plot '" << dat.string() << "' index " << r << " using 1:2 with linespoints pt 7 ps 0.3 lc rgb '#1f77b4'\n";
    }
    g << "unset multiplot\n";
    g.close();
    const std::string cmd = "gnuplot '" + gp.string() + "'";
    if (std::system(cmd.c_str()) != 0) {
        std::printf("plot failed: gnuplot returned an error on %s\n", gp.string().c_str());
        return;
    }
    std::printf("plot: %s (data %s)\n", png.string().c_str(), dat.string().c_str());
}

/// What --evaluate runs and how (the IMU model and the single-frame check).
struct EvaluationSetup {
    eval::ImuErrorModel imu;
    std::uint64_t imu_seed = 1;
    double prior_off_deg = 10.0;     ///< no-IMU runs and the single-frame check: the first prior's error
    double wrong_plane_deg = 10.0;   ///< an accepted plane farther than this from the truth is the wrong plane
};

/// Table III (runtime, MAE, MedAE, fail rate, 3-D MedAE) of one IMU mode.
void print_table_iii(const std::vector<Cell>& cells, ImuMode mode) {
    const std::size_t nc = kCombinations.size(), nm = kMethods.size();
    const char* what = mode == ImuMode::Exact ? "exact IMU (the simulator's pose)"
                       : mode == ImuMode::Realistic ? "realistic IMU (tilt bias + random walk)"
                                                    : "no IMU (the previous normal only)";
    std::printf("\nTABLE III, %s: total runtime [ms], MAE [deg], MedAE [deg] (%s) and fail rate [%%]\n", what,
                mode == ImuMode::None ? "3-D angle to the true normal: without an IMU there is no world frame for Eq. 6"
                                      : "inclination error, Eq. 6, in the world frame of this IMU");
    std::printf("%-10s %-14s %9s %9s %9s %9s\n", "", "Avg. Results", "LSF", "PCA", "RAN", "RHT");
    for (std::size_t c = 0; c < nc; ++c) {
        const auto row = [&](const char* label, auto value) {
            std::printf("%-10s %-14s", label == std::string("Runtime [ms]") ? kCombinations[c].name().c_str() : "", label);
            for (std::size_t m = 0; m < nm; ++m) std::printf(" %9.3f", value(cells[c * nm + m]));
            std::printf("\n");
        };
        row("Runtime [ms]", [](const Cell& x) { return x.total_ms / double(x.frames); });
        row("MAE [deg]", [](const Cell& x) { return x.inclination.summary().mae_deg(); });
        row("MedAE [deg]", [](const Cell& x) { return x.inclination.summary().medae_deg(); });
        row("Fail rate [%]", [](const Cell& x) { return 100.0 * x.inclination.summary().fail_rate(); });
        row("3-D MedAE", [](const Cell& x) { return x.full.summary().medae_deg(); });
    }
}

int evaluate(const fs::path& dir, const GroundNormalOptions& base, const EvaluationSetup& setup, std::size_t max_frames, const fs::path& plot_file) {
    std::vector<Frame> frames = list_frames(dir);
    if (max_frames && frames.size() > max_frames) frames.resize(max_frames);
    for (const auto& f : frames)
        if (!f.truth || !f.truth->ground_normal)
            throw InvalidArgument("--evaluate needs a simulator LiDAR dataset with ground truth (" + f.cloud_file.string() + " has none)");
    const std::size_t nc = kCombinations.size(), nm = kMethods.size();
    const std::vector<ImuMode> modes = {ImuMode::Exact, ImuMode::Realistic, ImuMode::None};
    const auto options_of = [&](std::size_t k, ImuMode mode) {
        GroundNormalOptions o = base;
        o.filter = kCombinations[k / nm].filter;
        o.subcloud = kCombinations[k / nm].subcloud;
        o.method = kMethods[k % nm];
        if (mode == ImuMode::None) o.reference = InclinationReference::PreviousNormal;
        return o;
    };
    // trackers[mode][combination * methods + method]
    std::vector<std::vector<GroundNormalTracker>> trackers(modes.size());
    std::vector<std::vector<Cell>> cells(modes.size(), std::vector<Cell>(nc * nm));
    std::vector<eval::SimulatedImu> imus(modes.size(), eval::SimulatedImu(setup.imu, setup.imu_seed));
    // geo-geo + RANSAC per experiment and mode, and Fig. 6's series (exact IMU).
    const std::size_t fig6_cell = 3 * nm + 2;
    std::vector<std::pair<std::string, std::vector<double>>> fig6;
    std::vector<std::map<std::string, Cell>> per_experiment(modes.size());
    // The single-frame check of `shapesac ground --prev-normal` (prior 10 deg off, no --gravity)
    // against the old sensor -z reference and the true gravity: failures, wrong planes.
    struct Check {
        explicit Check(const char* n) : name(n) {}
        const char* name;
        std::size_t frames = 0, failed = 0, wrong = 0, frames_planar = 0, failed_planar = 0, wrong_planar = 0;
    };
    std::vector<Check> checks = {Check("previous_normal"), Check("sensor_z"), Check("gravity")};
    std::size_t run = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const sim::GroundTruth& t = *frames[i].truth;
        const Eigen::Matrix3d rot = t.world_from_sensor.linear();
        const Eigen::Vector3d truth = *t.ground_normal;
        if (starts_run(frames, i)) {
            ++run;
            Random prior_rng(setup.imu_seed * 7919u + run);
            const Eigen::Vector3d first_prior = tilted(truth, setup.prior_off_deg, prior_rng);
            for (std::size_t m = 0; m < modes.size(); ++m) {
                trackers[m].clear();
                for (std::size_t k = 0; k < nc * nm; ++k) {
                    GroundNormalOptions o = options_of(k, modes[m]);
                    if (modes[m] == ImuMode::None) o.prev_normal = first_prior;  // the robot starts 10 deg off its ground
                    trackers[m].emplace_back(o);
                }
                imus[m].reset(setup.imu_seed + 1000003u * run);
            }
            fig6.emplace_back(t.environment, std::vector<double>{});
        }
        const PointCloud cloud = load_cloud(frames[i].cloud_file);
        for (std::size_t m = 0; m < modes.size(); ++m) {
            const Eigen::Matrix3d reported = modes[m] == ImuMode::Exact ? rot : imus[m].next(rot);
            for (std::size_t k = 0; k < nc * nm; ++k) {
                const GroundNormalResult r = modes[m] == ImuMode::None ? trackers[m][k].update(cloud) : trackers[m][k].update(cloud, reported);
                const double full = r.failed ? 0.0 : full_angle_deg(r.normal, truth);
                // Paper 002 step 4 with the robot's own orientation; no IMU: the 3-D angle.
                const double incl = r.failed ? 0.0
                                    : modes[m] == ImuMode::None ? full
                                                                : deg(eval::inclination_error(reported * r.normal, rot * truth));
                cells[m][k].add(r, incl, full);
                if (k != fig6_cell) continue;
                per_experiment[m][t.environment].add(r, incl, full);
                if (modes[m] == ImuMode::Exact) fig6.back().second.push_back(r.failed ? std::nan("") : incl);
            }
        }
        {
            Random prior_rng(setup.imu_seed * 104729u + i);
            GroundNormalOptions o = base;
            o.prev_normal = tilted(truth, setup.prior_off_deg, prior_rng);
            const bool planar = t.environment != "H_tunnel";
            for (auto& c : checks) {
                GroundNormalOptions co = o;
                const std::string name = c.name;
                co.reference = name == "previous_normal" ? InclinationReference::PreviousNormal : InclinationReference::Gravity;
                co.gravity = name == "gravity" ? t.gravity : Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
                const GroundNormalResult r = estimate_ground_normal(cloud, co);
                const bool wrong = !r.failed && full_angle_deg(r.normal, truth) > setup.wrong_plane_deg;
                ++c.frames;
                c.failed += r.failed;
                c.wrong += wrong;
                if (planar) {
                    ++c.frames_planar;
                    c.failed_planar += r.failed;
                    c.wrong_planar += wrong;
                }
            }
        }
        eval::print_progress(i + 1, frames.size(), "frames");
    }

    std::printf("\n%zu frames of %s; runtimes are wall time per frame on this machine, one thread\n", frames.size(), dir.string().c_str());
    std::printf("realistic IMU: tilt bias %.2f deg (random horizontal direction per run) + random walk %.2f deg/sqrt(s), seed %llu\n",
                setup.imu.bias_deg, setup.imu.drift_deg_per_sqrt_s, static_cast<unsigned long long>(setup.imu_seed));
    std::printf("no IMU: normal carried in the sensor frame, alpha_max against the previous normal, first prior %.1f deg off\n\n",
                setup.prior_off_deg);
    // Table II (exact IMU).
    std::printf("TABLE II: pre-processing runtime and total time, averaged over all experiments and methods (exact IMU)\n");
    std::printf("%-10s %14s %12s %11s\n", "", "Pre-Proc. [ms]", "Complexity", "Total [ms]");
    for (std::size_t c = 0; c < nc; ++c) {
        double pre = 0, total = 0, n = 0;
        for (std::size_t m = 0; m < nm; ++m) {
            pre += cells[0][c * nm + m].pre_ms;
            total += cells[0][c * nm + m].total_ms;
            n += double(cells[0][c * nm + m].frames);
        }
        std::printf("%-10s %14.3f %12s %11.3f\n", kCombinations[c].name().c_str(), pre / n, kCombinations[c].complexity(), total / n);
    }
    for (std::size_t m = 0; m < modes.size(); ++m) print_table_iii(cells[m], modes[m]);
    std::printf("(3-D MedAE: median angle between estimated and true normal, which Eq. 6 does not see)\n");
    // Per experiment, geo-geo + RANSAC, each IMU mode.
    std::printf("\ngeo-geo + RANSAC per experiment (MAE, MedAE as in Table III of each mode)\n%-14s %-9s %7s %9s %9s %9s %9s %11s\n", "experiment",
                "IMU", "frames", "MAE", "MedAE", "fail [%]", "3-D MedAE", "time [ms]");
    for (const auto& [name, e0] : per_experiment[0]) {
        (void)e0;
        for (std::size_t m = 0; m < modes.size(); ++m) {
            const Cell& e = per_experiment[m].at(name);
            const auto s = e.inclination.summary();
            std::printf("%-14s %-9s %7zu %9.3f %9.3f %9.2f %9.3f %11.3f\n", name.c_str(), to_string(modes[m]), e.frames, s.mae_deg(), s.medae_deg(),
                        100.0 * s.fail_rate(), e.full.summary().medae_deg(), e.total_ms / double(e.frames));
        }
    }
    // The single-frame check.
    std::printf("\nsingle frames, geo-geo + RANSAC, prior %.1f deg off the truth (shapesac ground --prev-normal); alpha_max against:\n",
                setup.prior_off_deg);
    std::printf("%-16s %13s %15s %16s %18s\n", "reference", "failed [%]", "wrong plane [%]", "failed A-G [%]", "wrong plane A-G [%]");
    for (const auto& c : checks)
        std::printf("%-16s %13.2f %15.2f %16.2f %18.2f\n", c.name, 100.0 * double(c.failed) / double(c.frames), 100.0 * double(c.wrong) / double(c.frames),
                    100.0 * double(c.failed_planar) / double(std::max<std::size_t>(c.frames_planar, 1)),
                    100.0 * double(c.wrong_planar) / double(std::max<std::size_t>(c.frames_planar, 1)));
    std::printf("(wrong plane: accepted, and more than %.1f deg from the true normal; A-G: without the tunnel, which has no planar ground)\n",
                setup.wrong_plane_deg);
    plot_errors(plot_file.empty() ? dir / "ground_normal_errors.png" : plot_file, fig6, 20.0);
    return 0;
}

int run_sequence(const fs::path& input, GroundNormalOptions o, ImuMode mode, const EvaluationSetup& setup) {
    const std::vector<Frame> frames = list_frames(input);
    GroundNormalTracker tracker(o);
    eval::SimulatedImu imu(setup.imu, setup.imu_seed);
    eval::AngleErrorAccumulator acc;
    std::size_t run = 0;
    std::printf("# frame nx ny nz inclination_deg failed inliers time_ms [error_deg] [message]\n");
    for (std::size_t i = 0; i < frames.size(); ++i) {
        if (starts_run(frames, i)) {
            tracker.reset();
            imu.reset(setup.imu_seed + 1000003u * ++run);
        }
        const PointCloud cloud = load_cloud(frames[i].cloud_file);
        const auto& t = frames[i].truth;
        const bool with_imu = mode != ImuMode::None && t.has_value();
        const Eigen::Matrix3d reported = !with_imu ? Eigen::Matrix3d::Identity()
                                         : mode == ImuMode::Exact ? Eigen::Matrix3d(t->world_from_sensor.linear())
                                                                  : imu.next(t->world_from_sensor.linear());
        const GroundNormalResult r = with_imu ? tracker.update(cloud, reported) : tracker.update(cloud);
        std::printf("%s %.6f %.6f %.6f %.3f %d %zu %.3f", frames[i].cloud_file.filename().string().c_str(), r.normal.x(), r.normal.y(),
                    r.normal.z(), r.inclination_deg, int(r.failed), r.inliers, r.elapsed_ms);
        if (t && t->ground_normal && !r.failed) {
            const double e = with_imu ? deg(eval::inclination_error(reported * r.normal, t->world_from_sensor.linear() * *t->ground_normal))
                                      : full_angle_deg(r.normal, *t->ground_normal);
            acc.add(e * 3.14159265358979323846 / 180.0);
            std::printf(" %.3f", e);
        } else if (t && t->ground_normal) {
            acc.add_failure();
        }
        if (r.failed) std::printf(" %s", r.message.c_str());
        std::printf("\n");
    }
    const auto s = acc.summary();
    if (s.frames)
        std::printf("# %s: MAE %.3f deg, MedAE %.3f deg, fail rate %.2f %% over %zu frames\n",
                    mode == ImuMode::None ? "3-D angle to the true normal" : "inclination error (Eq. 6)", s.mae_deg(), s.medae_deg(),
                    100 * s.fail_rate(), s.frames);
    return 0;
}

Eigen::Vector3d parse_vector(const std::string& s) {
    std::stringstream in(s);
    Eigen::Vector3d v;
    char c1 = 0, c2 = 0;
    if (!(in >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',')
        throw InvalidArgument("expected a vector X,Y,Z (got '" + s + "')");
    return v;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Paper 002: the ground plane's normal from LiDAR on a rolling spherical robot"};
    std::string input, evaluate_dir, plot, filter = "geo", subcloud = "geo", method = "ransac", prev, gravity;
    GroundNormalOptions o;
    double contact = 0.0;
    bool no_imu = false;
    std::string imu = "exact";
    EvaluationSetup setup;
    std::size_t max_frames = 0;
    app.add_option("input", input, "simulator LiDAR dataset, folder of .pcd/.bin frames, or one file");
    app.add_option("--evaluate", evaluate_dir,
                   "print Tables II and III (exact, realistic and no IMU) over a simulated dataset, the single-frame check, and plot Fig. 6");
    app.add_option("--plot", plot, "PNG for --evaluate's error plot (default DIR/ground_normal_errors.png)");
    app.add_option("--max-frames", max_frames, "--evaluate: use only the first N frames");
    app.add_option("--filter", filter, "none, geo or kdtree")->check(CLI::IsMember({"none", "geo", "kdtree", "kdt"}));
    app.add_option("--subcloud", subcloud, "geo or knn")->check(CLI::IsMember({"geo", "knn", "kdt"}));
    app.add_option("--method", method, "lsf, pca, ransac or rht")->check(CLI::IsMember({"lsf", "pca", "ransac", "rht"}));
    app.add_option("--filter-radius", o.filter_radius, "r_fil [m]");
    app.add_option("--leaf", o.leaf_size, "d_ds, voxel leaf [m]");
    app.add_option("--sphere-radius", o.sphere_radius, "r_s [m] (sensor height above the ground)");
    app.add_option("--subcloud-radius", o.subcloud_radius, "r [m] of the height-limited sphere");
    app.add_option("--subcloud-height", o.subcloud_height, "h [m] of the height-limited sphere");
    app.add_option("--knn", o.knn, "k of the k-NN sub-cloud");
    app.add_option("--attempts", o.max_attempts, "detection attempts per frame (Table I max_iterations)");
    app.add_option("--alpha-max", o.max_inclination_deg, "largest ground inclination [deg]");
    app.add_option("--ransac-threshold", o.ransac_threshold, "RANSAC dist_thresh [m]");
    app.add_option("--contact-tolerance", contact, "accept only planes r_s +- this from the sensor [m] (not in the paper; 0 = off)");
    app.add_option("--prev-normal", prev, "initial normal X,Y,Z in the sensor frame (default 0,0,1)");
    app.add_option("--gravity", gravity,
                   "gravity X,Y,Z in the sensor frame without an IMU (a level-mounted sensor); without it and without an IMU, alpha_max "
                   "bounds the angle to the previous normal");
    app.add_option("--imu", imu, "sequences: the orientation of simulated frames: exact (the truth pose), realistic (tilt bias + random walk) or none")
        ->check(CLI::IsMember({"exact", "realistic", "none"}));
    app.add_flag("--no-imu", no_imu, "the same as --imu none: carry the normal in the sensor frame");
    app.add_option("--imu-bias-deg", setup.imu.bias_deg, "realistic IMU: constant tilt error [deg] (default 1.5)");
    app.add_option("--imu-drift", setup.imu.drift_deg_per_sqrt_s, "realistic IMU: tilt random walk [deg/sqrt(s)] (default 0.3)");
    app.add_option("--imu-seed", setup.imu_seed, "realistic IMU and the priors of --evaluate: random seed (default 1)");
    app.add_option("--prior-off-deg", setup.prior_off_deg, "--evaluate: error of the first prior without an IMU and of the single-frame check's prior (default 10)");
    app.add_flag("--paper-order", [&o](std::int64_t) { o.crop_before_downsampling = false; },
                 "down-sample the whole filtered frame before the geometric sub-cloud");
    app.add_option("--seed", o.seed, "random seed");
    CLI11_PARSE(app, argc, argv);
    try {
        o.filter = ground_filter_from_string(filter);
        o.subcloud = ground_subcloud_from_string(subcloud);
        o.method = ground_method_from_string(method);
        if (!prev.empty()) o.prev_normal = parse_vector(prev);
        if (!gravity.empty()) o.gravity = parse_vector(gravity);
        if (contact > 0) o.contact_tolerance = contact;
        o.validate();
        setup.imu.validate();
        if (!(setup.prior_off_deg >= 0 && setup.prior_off_deg < 90)) throw InvalidArgument("--prior-off-deg must be in [0, 90)");
        if (!evaluate_dir.empty()) return evaluate(evaluate_dir, o, setup, max_frames, plot);
        if (input.empty()) {
            std::fprintf(stderr, "shapesac_ground_normal: give INPUT or --evaluate DIR (--help)\n");
            return 2;
        }
        const ImuMode mode = no_imu ? ImuMode::None : imu_mode_from_string(imu);
        // No IMU and no fixed gravity: the previous normal is the only reference.
        if (mode == ImuMode::None && gravity.empty()) o.reference = InclinationReference::PreviousNormal;
        return run_sequence(input, o, mode, setup);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "shapesac_ground_normal: %s\n", e.what());
        return 1;
    }
}
