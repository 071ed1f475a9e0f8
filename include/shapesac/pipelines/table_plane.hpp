// shapesac/pipelines/table_plane.hpp — the table plane of a depth frame,
// after paper 000 ("Table plane detection using geometrical constraints on
// depth images"): cloud (Eq. 2) -> voxel grid -> Euclidean clustering
// (Algorithm 1) -> a sample-consensus plane per large region, accepted only
// when it satisfies the scene's geometry (Algorithm 3).
//
// The geometry, for a camera above the table and pitched down (x right,
// y down, z forward): orient the plane's normal toward the camera (the
// camera is on its positive side). Then
//  * the table's normal points up: its angle to the camera's -y axis is the
//    pitch (paper 000 Fig. 3: 90 + (90 - alpha) to the optical axis), while a
//    wall facing the camera has a normal with positive y — this is the y
//    ordering of paper 000 Eq. 3 (see the erratum in DESIGN.md);
//  * its distance is the camera's height above the table (0.4–0.9 m),
//    which separates it from the floor (the table's height further down);
//  * it holds at least 10 % of the scene's points (paper 000: minpoint).
// With the gravity direction known (the Kinect's accelerometer), the normal
// must instead lie within a tolerance of -gravity.
//
// Unlike paper 000, which repeats PROSAC until a plane passes, the
// constraints sit inside the estimator: a hypothesis that cannot be the table
// is rejected before it is scored, so one run per region suffices.
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/constraints/inlier_support.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/spatial/euclidean_clustering.hpp>
#include <shapesac/spatial/voxel_grid.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines {

struct TablePlaneOptions {
    float voxel_leaf = 0.015f;         ///< voxel grid leaf, metres (paper 000 step 1)
    float cluster_tolerance = 0.04f;   ///< Algorithm 1's threshD, metres
    double min_scene_share = 0.10;     ///< paper 000: the table holds >= 10 % of the scene
    double threshold = 0.02;           ///< inlier distance, metres
    double confidence = 0.99;
    std::size_t max_iterations = 2000;
    /// MSAC by default: on simulated Kinect frames it finds the table where PROSAC
    /// (quality 1/z^2, the Kinect's noise model after Khoshelham & Elberink 2012)
    /// sometimes stops on a plane through the table and the objects' tops,
    /// because the nearest points, which it samples first, are all on the table
    /// region. Paper 000's Table 1 also ranks MSAC most accurate.
    Estimator estimator = Estimator::Msac;
    std::uint64_t seed = 1;

    double pitch_min_deg = 20.0;       ///< camera pitched down between these (issue defaults 20-50 degrees)
    double pitch_max_deg = 50.0;
    double angle_tolerance_deg = 12.0; ///< slack on the pitch range and for the camera's roll
    double height_min = 0.3;           ///< camera above the table, metres
    double height_max = 1.0;
    /// Unit gravity in the camera frame, when known (the accelerometer); replaces the pitch range.
    std::optional<Eigen::Vector3d> gravity;
    double gravity_tolerance_deg = 10.0;

    void validate() const {
        detail::require(voxel_leaf > 0 && std::isfinite(voxel_leaf), "voxel_leaf", "> 0", voxel_leaf);
        detail::require(cluster_tolerance > 0 && std::isfinite(cluster_tolerance), "cluster_tolerance", "> 0", cluster_tolerance);
        detail::require(min_scene_share >= 0 && min_scene_share <= 1, "min_scene_share", "in [0, 1]", min_scene_share);
        detail::require(pitch_min_deg <= pitch_max_deg && pitch_min_deg >= -90 && pitch_max_deg <= 90, "pitch range",
                        "-90 <= min <= max <= 90 degrees", pitch_max_deg);
        detail::require(angle_tolerance_deg >= 0 && angle_tolerance_deg < 90, "angle_tolerance_deg", "in [0, 90)", angle_tolerance_deg);
        detail::require(height_min >= 0 && height_min <= height_max, "height range", "0 <= min <= max", height_max);
        if (gravity && !(gravity->norm() > 0)) detail::throw_invalid("gravity must be a non-zero vector");
    }
};

/// The geometric constraints of paper 000 for a camera above the table (hypothesis stage).
struct TableGeometry : Constraint<TableGeometry> {
    double cos_max_from_up, cos_min_from_up, max_sin_roll, height_min, height_max;
    std::optional<Eigen::Vector3d> up;  ///< -gravity, when known
    double cos_gravity_tolerance = 1.0;

    explicit TableGeometry(const TablePlaneOptions& o)
        : cos_max_from_up(std::cos(deg_to_rad(std::min(90.0, o.pitch_max_deg + o.angle_tolerance_deg)))),
          cos_min_from_up(std::cos(deg_to_rad(std::max(0.0, o.pitch_min_deg - o.angle_tolerance_deg)))),
          max_sin_roll(std::sin(deg_to_rad(o.angle_tolerance_deg))),
          height_min(o.height_min),
          height_max(o.height_max) {
        if (o.gravity) {
            up = -o.gravity->normalized();
            cos_gravity_tolerance = std::cos(deg_to_rad(o.gravity_tolerance_deg));
        }
    }

    template <class M>
    bool accept_hypothesis(const M& plane) const {
        Eigen::Vector3d n = plane.normal().template cast<double>();
        double d = double(plane.offset());
        if (d < 0) {  // orient toward the camera: the origin on the positive side
            n = -n;
            d = -d;
        }
        if (d < height_min || d > height_max) return false;
        if (up) return n.dot(*up) >= cos_gravity_tolerance;
        // Angle between n and the camera's up direction -y is the pitch.
        const double cos_from_up = -n.y();
        return cos_from_up >= cos_max_from_up && cos_from_up <= cos_min_from_up && std::abs(n.x()) <= max_sin_roll;
    }
};

struct TablePlaneResult {
    std::optional<Plane<float>> plane;  ///< normal toward the camera (up), n·p + d = 0
    std::vector<Index> inliers;         ///< indices into the input cloud (full resolution)
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    std::size_t regions = 0;            ///< clusters examined
    std::size_t scene_points = 0;       ///< after the voxel grid
    std::string message;                ///< why nothing was found
    double elapsed_ms = 0.0;
    bool found() const noexcept { return plane.has_value(); }
};

/// Paper 000, Algorithm 3 with the constraints inside the estimator.
inline TablePlaneResult detect_table_plane(const PointCloud& cloud, const TablePlaneOptions& options = {}) {
    options.validate();
    Stopwatch clock;
    TablePlaneResult out;
    if (cloud.size() < 3) {
        out.message = "the cloud has " + std::to_string(cloud.size()) + " points";
        out.elapsed_ms = clock.elapsed_ms();
        return out;
    }
    // Step 1: the voxel grid (the cloud itself came from Eq. 2).
    spatial::VoxelGridOptions vg;
    vg.leaf_size = Eigen::Vector3f::Constant(options.voxel_leaf);
    const auto grid = spatial::voxel_grid(cloud, vg);
    const PointCloud& scene = grid.cloud;
    out.scene_points = scene.size();
    // The voxel grid evens out density, so the 10 % rule counts the points
    // each voxel stands for: the near table keeps its share of the frame.
    const double min_points = std::max(3.0, options.min_scene_share * double(cloud.size()));
    const auto weight_of = [&](const std::vector<Index>& voxels) {
        double w = 0;
        for (const Index v : voxels) w += double(grid.counts[v]);
        return w;
    };

    // Algorithm 1: Euclidean clusters, largest first.
    spatial::ClusteringOptions co;
    co.tolerance = options.cluster_tolerance;
    co.min_size = 3;
    const auto clusters = spatial::euclidean_clusters(scene, co);

    const TableGeometry geometry(options);
    ConsensusOptions consensus{options.threshold, options.confidence, options.max_iterations};
    std::optional<Plane<float>> best;
    double best_support = 0;
    std::size_t best_cluster = 0;
    for (std::size_t c = 0; c < clusters.size(); ++c) {
        if (weight_of(clusters[c]) < min_points) continue;
        ++out.regions;
        const PointCloud region = scene.select(clusters[c]);
        std::vector<float> quality(region.size());
        for (Index i = 0; i < region.size(); ++i) {
            const float z = region.point(i).z();
            quality[i] = z > 0 ? 1.0f / (z * z) : 0.0f;  // Kinect sigma ~ z^2
        }
        const auto& members = clusters[c];
        const auto support_of = [&](const auto& inliers) {
            double w = 0;
            for (const Index k : inliers) w += double(grid.counts[members[k]]);
            return w;
        };
        const auto enough = consensus_constraint([&](const Plane<float>&, const Consensus<CloudView>& cons) {
            return support_of(cons.inliers) >= min_points;
        });
        const auto r = fit_with<Plane<float>, LocalOptimization>(options.estimator, region, consensus, options.seed + c,
                                                                 geometry && enough, EstimatorInputs{&quality});
        if (!r.found()) continue;
        const double support = support_of(r.inliers);
        if (support > best_support) {
            best = *r.model;
            best_support = support;
            best_cluster = c;
        }
    }
    if (!best) {
        out.message = "no plane satisfied the table constraints in " + std::to_string(out.regions) + " regions of >= " +
                      std::to_string(std::size_t(min_points)) + " points";
        out.elapsed_ms = clock.elapsed_ms();
        return out;
    }
    // Back to full resolution: points within the threshold whose voxel lies in the winning region.
    std::vector<char> in_cluster(scene.size(), 0);
    for (const Index i : clusters[best_cluster]) in_cluster[i] = 1;
    std::vector<Index> inliers;
    for (Index i = 0; i < cloud.size(); ++i) {
        const Index v = grid.voxel_of[i];
        if (v == spatial::VoxelGridResult::kDropped || !in_cluster[v]) continue;
        if (best->distance(cloud.point(i)) < float(options.threshold)) inliers.push_back(i);
    }
    if (auto fit = Plane<float>::fit(cloud.view(), inliers)) {
        const Plane<float> refined = fit->plane.offset() < 0 ? fit->plane.flipped() : fit->plane;
        if (geometry.accept_hypothesis(refined)) best = refined;  // a refit never breaks the constraints
        out.centroid = fit->centroid.cast<float>();
    }
    out.plane = best->offset() < 0 ? best->flipped() : *best;
    out.inliers = std::move(inliers);
    out.elapsed_ms = clock.elapsed_ms();
    return out;
}

}  // namespace shapesac::pipelines
