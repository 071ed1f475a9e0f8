// The mug of PCL's cylinder-segmentation tutorial: PCL's
// SACSegmentationFromNormals against our cylinder model, on the same points
// with normals from the same k = 50 (each library's own normal estimator).
// Pipeline before the timed call, as in the tutorial: 0 < z < 1.5 m, normals,
// the table removed (our MSAC at 2 cm, the same inliers for both).
// PCL runs twice: with the tutorial's parameters (5 cm threshold, normal
// weight 0.1) and with our 5 mm threshold. Agreement: against the published
// mug (MANIFEST.md) and against the table's normal, which is the true axis.
#include "pcl_convert.hpp"
#include "plane_common.hpp"

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/spatial/normal_estimation.hpp>

#include <pcl/features/normal_3d.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <vector>

namespace shapesac::peers {

namespace {

constexpr const char* kMugFile = "pcl/table_scene_mug_stereo_textured.pcd";
constexpr int kCylinderMaxIterations = 10000;

struct MugScene {
    PointCloud ours;  ///< the points left after table removal, with our normals
    pcl::PointCloud<pcl::PointXYZ>::Ptr points;
    pcl::PointCloud<pcl::Normal>::Ptr normals;  ///< PCL's, same points
    Eigen::Vector3d table_normal;
};

const MugScene& mug_scene() {
    static const std::unique_ptr<MugScene> scene = [] {
        auto s = std::make_unique<MugScene>();
        const PointCloud raw = read_real_frame(data_dir(), kMugFile);
        std::vector<Index> keep;
        for (Index i = 0; i < raw.size(); ++i)
            if (raw.point(i).z() > 0.f && raw.point(i).z() < 1.5f) keep.push_back(i);
        const PointCloud pass(PointMatrix(raw.select(keep).points()));
        spatial::KnnNormalOptions opt;
        opt.k = 50;
        const PointMatrix our_n = spatial::estimate_normals(pass, opt).normals;
        const auto pcl_pass = to_pcl_xyz(pass);
        pcl::PointCloud<pcl::Normal> pcl_n;
        pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
        ne.setInputCloud(pcl_pass);
        ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
        ne.setKSearch(50);
        ne.compute(pcl_n);
        const auto table = Msac<Plane<float>>(ConsensusOptions(0.02)).fit(pass, 1);
        s->table_normal = table.model ? Eigen::Vector3d(table.model->normal().cast<double>()) : Eigen::Vector3d::UnitZ();
        std::vector<Index> rest;
        std::size_t k = 0;
        for (Index i = 0; i < pass.size(); ++i) {
            if (k < table.inliers.size() && table.inliers[k] == i) {
                ++k;
                continue;
            }
            rest.push_back(i);
        }
        PointMatrix pts(Eigen::Index(rest.size()), 3), nrm(Eigen::Index(rest.size()), 3);
        s->points.reset(new pcl::PointCloud<pcl::PointXYZ>);
        s->normals.reset(new pcl::PointCloud<pcl::Normal>);
        for (std::size_t r = 0; r < rest.size(); ++r) {
            pts.row(Eigen::Index(r)) = pass.point(rest[r]).transpose();
            nrm.row(Eigen::Index(r)) = our_n.row(Eigen::Index(rest[r]));
            s->points->push_back(pcl_pass->points[rest[r]]);
            s->normals->push_back(pcl_n.points[rest[r]]);
        }
        // Our cloud keeps only rows with finite points and normals; PCL gets the same rows.
        s->ours = PointCloud(pts, nrm);
        return s;
    }();
    return *scene;
}

/// Values: [0] inliers, [1..3] axis point, [4..6] axis direction, [7] radius.
void cylinder_counters(benchmark::State& state, const Outcome& o) {
    const Eigen::Vector3d published_point(0.0452105, 0.0924601, 0.790215);
    const Eigen::Vector3d published_axis = Eigen::Vector3d(0.20495, -0.721649, -0.661225).normalized();
    const Eigen::Vector3d point(o.value[1], o.value[2], o.value[3]), axis(o.value[4], o.value[5], o.value[6]);
    state.counters["points"] = double(mug_scene().points->size());
    state.counters["inliers"] = o.value[0];
    state.counters["radius_mm"] = 1e3 * o.value[7];
    if (axis.norm() > 0) {
        const Eigen::Vector3d a = axis.normalized();
        state.counters["axis_to_table_normal_deg"] = line_angle_deg(a, mug_scene().table_normal);
        state.counters["axis_to_published_deg"] = line_angle_deg(a, published_axis);
        state.counters["published_point_offset_mm"] = 1e3 * (published_point - point).cross(a).norm();
    }
}

/// One PCL SACSegmentationFromNormals cylinder fit in a child process
/// (run_limited); values as cylinder_counters reads them.
Outcome pcl_cylinder_once(const MugScene& s, int method, double threshold) {
    return run_limited(peer_time_limit_s(), [&](auto& v) {
        pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
        seg.setOptimizeCoefficients(true);
        seg.setModelType(pcl::SACMODEL_CYLINDER);
        seg.setMethodType(method);
        seg.setNormalDistanceWeight(0.1);
        seg.setMaxIterations(kCylinderMaxIterations);
        seg.setProbability(kPlaneConfidence);
        seg.setDistanceThreshold(threshold);
        seg.setRadiusLimits(0, 0.1);
        seg.setInputCloud(s.points);
        seg.setInputNormals(s.normals);
        pcl::PointIndices inliers;
        pcl::ModelCoefficients coefficients;
        seg.segment(inliers, coefficients);
        v[0] = double(inliers.indices.size());
        for (std::size_t k = 0; k < 7 && k < coefficients.values.size(); ++k) v[k + 1] = coefficients.values[k];
    });
}

/// One fit of ours (5 mm, normals within 20 degrees), in this process.
Outcome ours_cylinder_once(const MugScene& s, Estimator e, std::uint64_t seed) {
    return run_here([&](auto& v) {
        using Model = Cylinder<float, NormalAngleWithinDeg<20>>;
        const ConsensusOptions opt(0.005, kPlaneConfidence, kCylinderMaxIterations);
        const auto r = fit_with<Model>(e, s.ours, opt, seed, RadiusRange(0.0, 0.1));
        v[0] = double(r.inlier_count());
        if (r.model) {
            for (int k = 0; k < 3; ++k) {
                v[std::size_t(k + 1)] = double(r.model->point()(k));
                v[std::size_t(k + 4)] = double(r.model->axis()(k));
            }
            v[7] = double(r.model->radius());
        }
    });
}

double median_of(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

void register_cylinder() {
    if (!std::filesystem::exists(std::filesystem::path(data_dir()) / kMugFile)) return;
    struct PclCase {
        const char* name;
        int method;
        double threshold;
    };
    // The 1-4 cm rows look for the threshold at which PCL's inlier count
    // matches ours (times are compared at the same inlier count): PCL's
    // residual mixes metres with 0.1 x radians, so at our 5 mm it keeps a
    // tenth of the mug.
    for (const PclCase c : {PclCase{"pcl_ransac_tutorial_5cm", pcl::SAC_RANSAC, 0.05}, PclCase{"pcl_ransac_5mm", pcl::SAC_RANSAC, 0.005},
                            PclCase{"pcl_msac_5mm", pcl::SAC_MSAC, 0.005}, PclCase{"pcl_ransac_1cm", pcl::SAC_RANSAC, 0.01},
                            PclCase{"pcl_ransac_2cm", pcl::SAC_RANSAC, 0.02}, PclCase{"pcl_ransac_3cm", pcl::SAC_RANSAC, 0.03},
                            PclCase{"pcl_ransac_4cm", pcl::SAC_RANSAC, 0.04},
                            PclCase{"pcl_msac_2cm", pcl::SAC_MSAC, 0.02}, PclCase{"pcl_msac_3cm", pcl::SAC_MSAC, 0.03}})
        benchmark::RegisterBenchmark((std::string("Cylinder/") + c.name + "/real/" + kMugFile).c_str(),
                                     [c](benchmark::State& state) {
                                         const MugScene& s = mug_scene();
                                         measure(
                                             state, [&] { return pcl_cylinder_once(s, c.method, c.threshold); },
                                             cylinder_counters);
                                     })
            ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);
    for (const Estimator e : {Estimator::Ransac, Estimator::Msac})
        benchmark::RegisterBenchmark((std::string("Cylinder/ours_") + to_string(e) + "_5mm/real/" + kMugFile).c_str(),
                                     [e](benchmark::State& state) {
                                         const MugScene& s = mug_scene();
                                         std::uint64_t seed = 0;
                                         measure(
                                             state, [&] { return ours_cylinder_once(s, e, ++seed); },
                                             cylinder_counters);
                                     })
            ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);
    // The time ratio, paired: every iteration runs PCL (at the threshold
    // where its inlier count is nearest ours, and the tutorial's) and our
    // MSAC back to back, alternating which goes first, so the ratio is not
    // the quotient of two rows taken in different minutes of a VM whose
    // speed moves by 2x between them. Reported: both medians, and the median
    // of the per-iteration ratios (PCL / ours).
    for (const PclCase c : {PclCase{"pcl_ransac_4cm", pcl::SAC_RANSAC, 0.04}, PclCase{"pcl_ransac_tutorial_5cm", pcl::SAC_RANSAC, 0.05}})
        benchmark::RegisterBenchmark((std::string("Cylinder/paired_") + c.name + "_vs_ours_msac_5mm/real/" + kMugFile).c_str(),
                                     [c](benchmark::State& state) {
                                         const MugScene& s = mug_scene();
                                         std::vector<double> peer_ms, ours_ms, ratio;
                                         Outcome peer, ours;
                                         std::uint64_t seed = 0;
                                         for (auto _ : state) {
                                             const bool peer_first = peer_ms.size() % 2 == 0;
                                             if (peer_first) peer = pcl_cylinder_once(s, c.method, c.threshold);
                                             // The fork behind each PCL call leaves this process's pages
                                             // copy-on-write: an untimed fit (another seed) takes those
                                             // write faults, so the timed one pays none the plain rows do not.
                                             ours_cylinder_once(s, Estimator::Msac, 1000 + seed);
                                             ours = ours_cylinder_once(s, Estimator::Msac, ++seed);
                                             if (!peer_first) peer = pcl_cylinder_once(s, c.method, c.threshold);
                                             if (!peer.finished || !ours.finished) {
                                                 state.SkipWithError("a call failed or timed out");
                                                 return;
                                             }
                                             peer_ms.push_back(1e3 * peer.cpu_s);
                                             ours_ms.push_back(1e3 * ours.cpu_s);
                                             ratio.push_back(peer.cpu_s / std::max(ours.cpu_s, 1e-9));
                                             state.SetIterationTime(peer.cpu_s + ours.cpu_s);
                                         }
                                         state.counters["peer_ms"] = median_of(peer_ms);
                                         state.counters["ours_ms"] = median_of(ours_ms);
                                         state.counters["ratio"] = median_of(ratio);
                                         state.counters["peer_inliers"] = peer.value[0];
                                         state.counters["ours_inliers"] = ours.value[0];
                                     })
            ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(15);
}

const int registered = (register_cylinder(), 0);

}  // namespace

}  // namespace shapesac::peers
