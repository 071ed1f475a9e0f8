// shapesac/pipelines/table_plane/options.hpp — what paper 000's table-plane
// pipeline takes (TablePlaneOptions), the geometric constraints it builds from
// them (TableGeometry, Eq. 3 and the height window) and what it returns.
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/pipelines/table_plane/approach.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace shapesac::pipelines {

/// The approaches that run an estimator with the constraints inside, and which
/// one: the single table both directions read.
inline constexpr std::pair<Estimator, TableApproach> kConstrainedEstimators[] = {
    {Estimator::Ransac, TableApproach::Ransac}, {Estimator::Msac, TableApproach::Msac},   {Estimator::Mlesac, TableApproach::Mlesac},
    {Estimator::Lmeds, TableApproach::Lmeds},   {Estimator::Prosac, TableApproach::Prosac}};

/// The approach that puts the constraints inside `e`.
inline TableApproach approach_inside(Estimator e) noexcept {
    for (const auto& [estimator, approach] : kConstrainedEstimators)
        if (estimator == e) return approach;
    return TableApproach::Msac;
}

/// The estimator of a constrained approach (MSAC for the others, which run none of these).
inline Estimator estimator_inside(TableApproach a) noexcept {
    for (const auto& [estimator, approach] : kConstrainedEstimators)
        if (approach == a) return estimator;
    return Estimator::Msac;
}

struct TablePlaneOptions {
    /// Voxel grid leaf, metres (paper 000 step 1): finer than the inlier threshold, so the
    /// grid does not blur the table's plane, and coarse enough to even out the depth
    /// camera's 1/z^2 point density over a table 0.5-2 m away.
    float voxel_leaf = 0.015f;
    /// Algorithm 1's threshD, metres: well above the spacing of neighbouring points on a
    /// table 2 m away (the 1.5 cm voxel leaf; 3 strided pixels are 1.1 cm there), so that
    /// depth noise and thin objects do not cut the table in pieces, and below the gaps
    /// that separate it from what it must not join: a chair seat 15-35 cm from its edge,
    /// the floor 0.7 m below.
    float cluster_tolerance = 0.04f;
    /// The table holds at least this share of the scene's points (counted after the pixel
    /// stride, each voxel weighing the points it stands for). Paper 000's "minpoint" is 10 %.
    /// Half of it, because a camera pointed at a table still sees it when the table's far
    /// part or one side leaves the image, or when objects cover much of the top; a box top
    /// (at most 20 x 20 cm, paper 003) at a metre holds about 2-3 % of a Kinect frame, so
    /// it stays below. A chair seat (about 42 x 42 cm) can hold more; it is refused only
    /// when the table beside it has more support (the best-supported plane wins).
    double min_scene_share = 0.05;
    /// Inlier distance, metres: about 3 sigma of the Kinect's depth noise at 1.5 m
    /// (sigma_z = 1.43e-3 z^2 m, Khoshelham & Elberink 2012), the far end of a table seen
    /// from a robot's or a person's head.
    double threshold = 0.02;
    double confidence = 0.99;
    std::size_t max_iterations = 2000;
    /// MSAC by default: on simulated Kinect frames it finds the table where PROSAC
    /// (quality 1/z^2, the Kinect's noise model after Khoshelham & Elberink 2012)
    /// sometimes stops on a plane through the table and the objects' tops,
    /// because the nearest points, which it samples first, are all on the table
    /// region. Paper 000's Table 1 also ranks MSAC most accurate.
    Estimator estimator = Estimator::Msac;
    std::uint64_t seed = 1;

    /// The camera's pitch below the horizontal, nominal range. A camera pointed at the
    /// table sees its middle on the optical axis: pitch = atan(h / d) for a camera h above
    /// the table and the table's middle d away horizontally. With h in the height window
    /// below (0.3-1.0 m) and d from about 0.6 m (the table's near edge within an arm's
    /// reach, 0.3-0.4 m, plus half a table) to 2 m (across a room), that is 8.5-59 degrees;
    /// with angle_tolerance_deg the window accepts 8-62 degrees, which covers it.
    double pitch_min_deg = 20.0;
    double pitch_max_deg = 50.0;
    /// Slack on the pitch window and the largest roll accepted (|n_x| <= sin of it): a head
    /// camera or a hand-held one is levelled by eye or by a pan-tilt unit, not to the degree.
    double angle_tolerance_deg = 12.0;
    /// The camera above the table, metres (the plane's offset). Tables are 0.7-0.9 m high
    /// (dining tables and desks 0.72-0.76 m, counters 0.9 m); the cameras that look at them
    /// sit 1.1-1.6 m above the floor (robot heads, e.g. PR2, Fetch, TIAGo at 1.1-1.5 m; a
    /// camera on a person's chest, 1.2-1.4 m), so 0.3-0.9 m above the table. The window stops
    /// at 1.0 m because it is what separates the table from the floor, the table's height
    /// further down: such a camera is more than 1.0 m above the floor. A camera higher
    /// above the table (a standing adult's head camera, 1.6-1.8 m, over a desk) needs a
    /// larger height_max, at the price of that separation.
    double height_min = 0.3;
    double height_max = 1.0;
    /// Unit gravity in the camera frame, when known (the accelerometer); replaces the pitch range.
    std::optional<Eigen::Vector3d> gravity;
    /// The table's normal within this of -gravity: tables are level to a degree or two,
    /// and an accelerometer at rest reads gravity to about a degree; the rest is the
    /// camera's mount moving against the accelerometer (a head on a pan-tilt unit).
    double gravity_tolerance_deg = 10.0;

    /// Which row of paper 000's Table 1; unset: the constraints inside `estimator` (MSAC),
    /// the same as TableApproach::Msac for the default estimator.
    std::optional<TableApproach> approach;
    /// Organized clouds: rows and columns kept before the voxel grid (1 = every pixel).
    int pixel_stride = 3;
    /// Algorithm 3: a region with at least this share of the scene ("pc" = 50 %) may hold table
    /// and wall together, so PROSAC is repeated on it, without the previous plane's inliers,
    /// until a plane satisfies the constraints ...
    double repeat_region_share = 0.5;
    /// ... at most this many times (paper 000 loops without a bound).
    std::size_t max_repeats = 6;
    /// Voters of the 3-D Hough approach per region (a seeded subset; 0 = all).
    std::size_t hough_voters = 4000;
    /// The final inliers also face like the table: the surface normal at a point
    /// (from its neighbours in the strided depth image, or the cloud's own normals)
    /// lies within this angle of the plane's, as PCL's SACSegmentationFromNormals
    /// asks of its inliers. Without it, a table against a wall takes in the wall's
    /// strip within the threshold of the table's plane, across the whole frame
    /// (the Euclidean region joins wall and table). 90 turns the test off.
    double inlier_normal_max_deg = 60.0;

    /// The approach that runs: `approach`, or the constraints inside `estimator`.
    TableApproach effective_approach() const noexcept {
        return approach ? *approach : approach_inside(estimator);
    }

    void validate() const {
        shapesac::detail::require(voxel_leaf > 0 && std::isfinite(voxel_leaf), "voxel_leaf", "> 0", voxel_leaf);
        shapesac::detail::require(cluster_tolerance > 0 && std::isfinite(cluster_tolerance), "cluster_tolerance", "> 0", cluster_tolerance);
        shapesac::detail::require(min_scene_share >= 0 && min_scene_share <= 1, "min_scene_share", "in [0, 1]", min_scene_share);
        shapesac::detail::require(pitch_min_deg <= pitch_max_deg && pitch_min_deg >= -90 && pitch_max_deg <= 90, "pitch range",
                        "-90 <= min <= max <= 90 degrees", pitch_max_deg);
        shapesac::detail::require(angle_tolerance_deg >= 0 && angle_tolerance_deg < 90, "angle_tolerance_deg", "in [0, 90)", angle_tolerance_deg);
        shapesac::detail::require(height_min >= 0 && height_min <= height_max, "height range", "0 <= min <= max", height_max);
        if (gravity && !(gravity->norm() > 0 && gravity->allFinite())) shapesac::detail::throw_invalid("gravity must be a finite non-zero vector");
        shapesac::detail::require(pixel_stride >= 1 && pixel_stride <= 16, "pixel_stride", "in [1, 16]", pixel_stride);
        shapesac::detail::require(repeat_region_share >= 0 && repeat_region_share <= 1, "repeat_region_share", "in [0, 1]", repeat_region_share);
        shapesac::detail::require(max_repeats >= 1, "max_repeats", ">= 1", max_repeats);
        shapesac::detail::require(threshold > 0 && std::isfinite(threshold), "threshold", "> 0", threshold);
        shapesac::detail::require(inlier_normal_max_deg > 0 && inlier_normal_max_deg <= 90, "inlier_normal_max_deg", "in (0, 90]",
                                  inlier_normal_max_deg);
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
    /// Depth frames: the inliers on the kept pixels (every pixel_stride-th row and
    /// column), the refit's points, ascending; empty for other clouds (the refit
    /// used all inliers). A 1/stride^2 sample for what needs the table's extent only.
    std::vector<Index> sampled_inliers;
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< of the inliers (depth frames: of those on the kept pixels)
    std::size_t regions = 0;            ///< clusters examined
    std::size_t scene_points = 0;       ///< voxels after the voxel grid (depth frames: of the examined regions)
    std::string message;                ///< why nothing was found
    double elapsed_ms = 0.0;
    TableApproach approach = TableApproach::Msac;  ///< the approach that ran
    std::size_t fits = 0;               ///< plane fits (estimator runs) over all regions
    double support = 0.0;               ///< points (after the pixel stride) the winning voxels stand for
    bool found() const noexcept { return plane.has_value(); }
};

}  // namespace shapesac::pipelines
