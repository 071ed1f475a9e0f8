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
//    ordering of paper 000 Eq. 3 (see its erratum in docs/papers.md);
//  * its distance is the camera's height above the table (0.3–1.0 m, see
//    height_min), which separates it from the floor (the table's height further down);
//  * it holds at least 10 % of the scene's points (paper 000: minpoint; our
//    default is 5 %, see min_scene_share).
// With the gravity direction known (the Kinect's accelerometer), the normal
// must instead lie within a tolerance of -gravity.
//
// Paper 000 repeats PROSAC until a plane passes; our default instead puts the
// constraints inside the estimator: a hypothesis that cannot be the table is
// rejected before it is scored, so one run per region suffices. Every row of
// paper 000's Table 1 is an option (TablePlaneOptions::approach, see
// table_plane/approach.hpp), the paper's own loop included.
//
// Speed (a depth frame, i.e. an organized cloud): only every pixel_stride-th
// row and column is kept (a 1.5 cm voxel at the Kinect's 0.5-2 m spans 4-15
// pixels, so the voxels barely change); Algorithm 1 runs on that image by
// union-find over neighbouring pixels (O(n), no kd-tree), and only the regions
// large enough to be the table go through the voxel grid.
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/stopping.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/constraints/inlier_support.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/hough/standard_hough.hpp>
#include <shapesac/kernels/surface_facing.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/pipelines/table_plane/approach.hpp>
#include <shapesac/pipelines/table_plane/plane_band.hpp>
#include <shapesac/spatial/euclidean_clustering.hpp>
#include <shapesac/spatial/voxel_grid.hpp>


#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines {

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
    /// the same as TableApproach::msac for the default estimator.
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
        if (approach) return *approach;
        switch (estimator) {
            case Estimator::Ransac: return TableApproach::ransac;
            case Estimator::Mlesac: return TableApproach::mlesac;
            case Estimator::Prosac: return TableApproach::prosac;
            case Estimator::Lmeds: return TableApproach::lmeds;
            case Estimator::Msac: return TableApproach::msac;
        }
        return TableApproach::msac;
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
    TableApproach approach = TableApproach::msac;  ///< the approach that ran
    std::size_t fits = 0;               ///< plane fits (estimator runs) over all regions
    double support = 0.0;               ///< points (after the pixel stride) the winning voxels stand for
    bool found() const noexcept { return plane.has_value(); }
};

namespace detail {

/// The frame the pipeline works on: an organized cloud keeps every
/// pixel_stride-th row and column as a smaller organized image; any other
/// cloud is taken whole.
struct TableSceneSample {
    PointCloud cloud;
    std::vector<Index> input_of;  ///< kept point -> input index (empty: the identity)
    int stride = 1;
    bool organized = false;
};

/// A hint that `p` will be read soon (no effect where the compiler has none).
inline void prefetch(const void* p) noexcept {
#if defined(__GNUC__) || defined(__clang__)
    __builtin_prefetch(p);
#else
    (void)p;
#endif
}

/// The same for every cache line of `count` consecutive values.
template <typename T>
void prefetch_span(const T* first, std::size_t count) noexcept {
    constexpr std::size_t kLine = 64 / sizeof(T);
    for (std::size_t k = 0; k < count; k += kLine) prefetch(first + k);
}

inline TableSceneSample sample_table_scene(const PointCloud& cloud, int stride) {
    TableSceneSample s;
    if (!cloud.is_organized()) {
        s.cloud = cloud;
        return s;
    }
    s.stride = std::max(1, stride);
    s.organized = true;
    const int w = cloud.width(), h = cloud.height();
    const int w2 = (w + s.stride - 1) / s.stride, h2 = (h + s.stride - 1) / s.stride;
    const auto& map = cloud.pixel_map();
    // The kept points are a subset of a valid organized cloud's, in pixel
    // order: finite, strictly increasing pixels; the maps are built here, so
    // the cloud adopts them without organized_valid's O(N) re-validation.
    std::vector<std::uint32_t> pixels;
    std::vector<std::int32_t> pixel_to_point(std::size_t(w2) * std::size_t(h2), -1);
    pixels.reserve(std::size_t(cloud.size()) / std::size_t(s.stride * s.stride) + 1);
    s.input_of.reserve(pixels.capacity());
    for (int r2 = 0; r2 < h2; ++r2) {
        const std::size_t row = std::size_t(r2) * std::size_t(s.stride) * std::size_t(w);
        // The rows read are `stride` apart, so the hardware prefetcher starts
        // over on each: ask for the next kept row while this one is read.
        if (!map.empty() && r2 + 1 < h2) prefetch_span(map.data() + row + std::size_t(s.stride) * std::size_t(w), std::size_t(w));
        for (int c2 = 0; c2 < w2; ++c2) {
            const std::size_t p = row + std::size_t(c2) * std::size_t(s.stride);
            const std::int32_t j = map.empty() ? std::int32_t(p) : map[p];
            if (j < 0) continue;
            const std::uint32_t q = std::uint32_t(r2) * std::uint32_t(w2) + std::uint32_t(c2);
            pixel_to_point[q] = std::int32_t(pixels.size());
            pixels.push_back(q);
            s.input_of.push_back(Index(j));
        }
    }
    const Eigen::Index n = Eigen::Index(s.input_of.size());
    PointMatrix points(n, 3);
    const auto& P = cloud.points();
    // The three columns in one pass: three independent gathers in flight.
    const float *from_x = P.col(0).data(), *from_y = P.col(1).data(), *from_z = P.col(2).data();
    float *to_x = points.col(0).data(), *to_y = points.col(1).data(), *to_z = points.col(2).data();
    constexpr Eigen::Index kAhead = 64;  // points: a few rows of the strided image
    for (Eigen::Index k = 0; k < n; ++k) {
        const Index j = s.input_of[std::size_t(k)];
        if (k + kAhead < n && (k & 3) == 0) {  // a cache line holds about five kept points of a column
            const Index ahead = s.input_of[std::size_t(k + kAhead)];
            prefetch(from_x + ahead);
            prefetch(from_y + ahead);
            prefetch(from_z + ahead);
        }
        to_x[k] = from_x[j];
        to_y[k] = from_y[j];
        to_z[k] = from_z[j];
    }
    s.cloud = shapesac::detail::OrganizedCloudAssembly::adopt(w2, h2, std::move(points), std::move(pixels), std::move(pixel_to_point));
    return s;
}

// The surface-normal test of faces_like() (kernels/surface_facing.hpp).
namespace faces = kernels::facing;

/// Per point of the strided image: does the surface there face like `normal`
/// (|n_local · normal| >= cos_max)? n_local is the cross product of the
/// differences to the left/right and upper/lower neighbours (one-sided at a gap),
/// using only neighbours of the same region so that a depth edge does not bend
/// it. A point without a neighbour in either direction passes: nothing says it
/// is not on the table. Only the points of `region` within the box
/// [row0, row1] x [col0, col1] are judged; the rest stay 0.
inline std::vector<char> faces_like(const PointCloud& image, const std::vector<std::int32_t>& region_of, std::int32_t region,
                                    int row0, int row1, int col0, int col1, const Eigen::Vector3f& normal, float cos_max) {
    std::vector<char> ok(std::size_t(image.size()), 0);
    const int w = image.width(), h = image.height();
    const auto& kept = image.pixel_map();
    row0 = std::max(row0, 0);
    col0 = std::max(col0, 0);
    row1 = std::min(row1, h - 1);
    col1 = std::min(col1, w - 1);
    if (row0 > row1 || col0 > col1) return ok;
    // The region's points over the box and a margin of the widest span (2),
    // as three padded coordinate images (NaN elsewhere) and their indices (-1
    // elsewhere): neighbour reads in order, without bounds or region tests.
    // Rows get 3 more columns so that the last 4-wide step stays inside.
    constexpr int kMargin = 2;
    const std::size_t cols = std::size_t(col1 - col0 + 1);
    const std::size_t pw = cols + 2 * kMargin + 3, ph = std::size_t(row1 - row0 + 1 + 2 * kMargin);
    const std::size_t padded = pw * ph;
    std::vector<std::int32_t> label(padded, -1);
    std::vector<float> coords(3 * padded, std::numeric_limits<float>::quiet_NaN());
    float* const PX = coords.data();
    float* const PY = PX + padded;
    float* const PZ = PY + padded;
    const float* X = image.points().col(0).data();
    const float* Y = image.points().col(1).data();
    const float* Z = image.points().col(2).data();
    for (int r = std::max(0, row0 - kMargin); r <= std::min(h - 1, row1 + kMargin); ++r)
        for (int c = std::max(0, col0 - kMargin); c <= std::min(w - 1, col1 + kMargin); ++c) {
            const std::size_t p = std::size_t(r) * std::size_t(w) + std::size_t(c);
            const std::int32_t s = kept.empty() ? std::int32_t(p) : kept[p];
            if (s < 0 || region_of[std::size_t(s)] != region) continue;
            const std::size_t q = std::size_t(r - row0 + kMargin) * pw + std::size_t(c - col0 + kMargin);
            label[q] = s;
            PX[q] = X[s];
            PY[q] = Y[s];
            PZ[q] = Z[s];
        }
    const faces::Images im{PX, PY, PZ, normal.x(), normal.y(), normal.z(), cos_max * cos_max};
    // Two spans, and a point must not fail either: the Kinect's depth is
    // quantised (about 2 cm steps at 2.5 m), so across one strided pixel a wall
    // can look flat toward the camera; across two, a wall point near the
    // table's edge leans toward the table.
    for (int r = row0; r <= row1; ++r) {
        const std::size_t first = std::size_t(r - row0 + kMargin) * pw + kMargin;
        const std::int32_t* q = label.data() + first;
        std::size_t c = 0;
        for (; c < cols; c += 4) {
            const std::int32_t* s = q + c;
            if ((s[0] & s[1] & s[2] & s[3]) < 0) continue;  // none of the four is the region's
            const int pass = faces::faces_at4(im, first + c, 1, pw) & faces::faces_at4(im, first + c, 2, 2 * pw);
            // Lanes past the box's last column (its margin) are not judged.
            for (std::size_t lane = 0; lane < 4 && c + lane < cols; ++lane)
                if (s[lane] >= 0) ok[std::size_t(s[lane])] = char((pass >> lane) & 1);
        }
        for (; c < cols; ++c)
            if (q[c] >= 0) ok[std::size_t(q[c])] = char(faces::faces_at(im, first + c, 1, pw) && faces::faces_at(im, first + c, 2, 2 * pw));
    }
    return ok;
}

/// The most hypotheses a uniform sampler needs on a region of voxels with
/// these weights (points per voxel) when the table must hold at least
/// `min_support` points. Such a table covers at least v voxels, v the fewest
/// heaviest voxels that reach min_support, so its inlier share is at least
/// v / n, and any plane the constraints accept has at least that share: the
/// adaptive rule (consensus/stopping.hpp, Fischler & Bolles 1981) would stop
/// it by k(v / n) anyway. A region where no hypothesis passes (a wall, the
/// floor) stops there instead of at max_iterations: with probability
/// `confidence` it would have drawn an all-table sample by then. The result
/// is the same whenever an acceptable plane is found within the cap.
inline std::size_t table_iteration_cap(const std::vector<Index>& weight, double min_support, std::size_t sample_size,
                                       double confidence, std::size_t max_iterations) {
    if (weight.empty()) return max_iterations;
    // The heaviest voxels first, by a count per weight (weights are small integers).
    const Index heaviest = *std::max_element(weight.begin(), weight.end());
    std::vector<std::size_t> voxels_of_weight(std::size_t(heaviest) + 1, 0);
    for (const Index w : weight) ++voxels_of_weight[w];
    double support = 0;
    std::size_t fewest = 0;
    for (Index w = heaviest; w > 0 && support < min_support; --w) {
        const std::size_t c = voxels_of_weight[w];
        if (c == 0) continue;
        // Only as many of this weight as still needed.
        const std::size_t needed = std::size_t(std::ceil((min_support - support) / double(w)));
        const std::size_t taken = std::min(c, needed);
        fewest += taken;
        support += double(taken) * double(w);
    }
    if (support < min_support) return max_iterations;  // no table fits here: the constraint refuses every plane anyway
    const std::size_t k = shapesac::detail::required_samples(double(fewest) / double(weight.size()), sample_size, confidence);
    return std::max<std::size_t>(1, std::min(max_iterations, k));
}

/// A region's plane candidate: the plane and its inliers (indices into the region).
struct TableCandidate {
    Plane<float> plane;
    double support = 0;  ///< the points the inlier voxels stand for
};

}  // namespace detail

/// Paper 000: cloud -> voxel grid -> Algorithm 1 -> the chosen approach of
/// Table 1 on every region holding >= min_scene_share of the scene -> the
/// best-supported plane that satisfies the constraints, with its inliers at
/// full resolution.
inline TablePlaneResult detect_table_plane(const PointCloud& cloud, const TablePlaneOptions& options = {}) {
    options.validate();
    Stopwatch clock;
    TablePlaneResult out;
    const TableApproach approach = options.effective_approach();
    out.approach = approach;
    if (cloud.size() < 3) {
        out.message = "the cloud has " + std::to_string(cloud.size()) + " points";
        out.elapsed_ms = clock.elapsed_ms();
        return out;
    }
    // Step 1 and Algorithm 1. The cloud itself came from Eq. 2.
    //  * A depth frame (organized): Euclidean clusters over the strided image
    //    (union-find over neighbouring pixels within cluster_tolerance, the
    //    organized path of spatial/euclidean_clustering.hpp), then the voxel
    //    grid of each region large enough to be the table.
    //  * Any other cloud: the voxel grid of the whole cloud, then kd-tree
    //    clusters of the voxels, as paper 000 orders the steps.
    // Either way a region is a set of voxel centroids, each weighing the
    // points it stands for: the voxel grid evens out density, and the 10 %
    // rule counts points, so the near table keeps its share of the frame.
    const detail::TableSceneSample sample = detail::sample_table_scene(cloud, options.pixel_stride);
    const double scene_weight = double(sample.cloud.size());
    const double min_points = std::max(3.0, options.min_scene_share * scene_weight);
    spatial::VoxelGridOptions vg;
    vg.leaf_size = Eigen::Vector3f::Constant(options.voxel_leaf);
    spatial::ClusteringOptions co;
    co.tolerance = options.cluster_tolerance;
    co.min_size = 3;
    struct Region {
        PointCloud cloud;           // voxel centroids
        std::vector<Index> weight;  // points per centroid
        double total = 0;
        int row0 = 0, row1 = -1, col0 = 0, col1 = -1;  // organized path: pixel bounding box in the strided image
    };
    std::vector<Region> regions;
    spatial::Clusters pixel_clusters;            // the organized path's regions, largest first
    std::vector<std::int32_t> region_of_sample;  // sampled point -> region, -1 when in none (organized path)
    spatial::VoxelGridResult whole;              // the unorganized path's grid
    spatial::Clusters clusters;                  // the unorganized path's voxel clusters
    if (sample.organized) {
        co.search = spatial::ClusterSearch::organized;
        // Only regions that may hold the table are examined: smaller ones are
        // not collected at all.
        co.min_size = Index(std::ceil(min_points));
        pixel_clusters = spatial::euclidean_clusters(sample.cloud, co);
        region_of_sample.assign(std::size_t(sample.cloud.size()), -1);
        // Each region's voxel grid waits until the region is examined (see
        // `examine` below): one that cannot beat the best plane so far is not.
        for (const auto& members : pixel_clusters) {
            if (double(members.size()) < min_points) break;  // largest first
            regions.push_back(Region{PointCloud(), {}, double(members.size())});
        }
    } else {
        whole = spatial::voxel_grid(sample.cloud, vg);
        out.scene_points = whole.cloud.size();
        clusters = spatial::euclidean_clusters(whole.cloud, co);
        for (const auto& members : clusters) {
            Region r{PointCloud(), {}, 0.0};
            for (const Index v : members) r.total += double(whole.counts[v]);
            if (r.total >= min_points) {  // a smaller region is never examined: leave its cloud empty
                r.cloud = whole.cloud.select(members);
                r.weight.reserve(members.size());
                for (const Index v : members) r.weight.push_back(whole.counts[v]);
            }
            regions.push_back(std::move(r));
        }
    }

    // The organized path's region c: its voxel grid, its pixel bounding box,
    // and its points labelled c in region_of_sample.
    spatial::VoxelGrid grid(vg);
    PointMatrix member_points;  // one region's points, the voxel grid's input
    const auto examine = [&](std::size_t c) {
        const std::vector<Index>& members = pixel_clusters[c];
        const float* SX = sample.cloud.points().col(0).data();
        const float* SY = sample.cloud.points().col(1).data();
        const float* SZ = sample.cloud.points().col(2).data();
        // The members' coordinates only: the grid needs no pixel maps.
        const Eigen::Index m = Eigen::Index(members.size());
        member_points.resize(m, 3);
        float *to_x = member_points.col(0).data(), *to_y = member_points.col(1).data(), *to_z = member_points.col(2).data();
        for (Eigen::Index k = 0; k < m; ++k) {
            const Index i = members[std::size_t(k)];
            to_x[k] = SX[i];
            to_y[k] = SY[i];
            to_z[k] = SZ[i];
        }
        auto g = grid.apply(CloudView(PointsMap(member_points.data(), m, 3, Eigen::OuterStride<>(m)), std::nullopt, true));
        Region& r = regions[c];
        r.cloud = std::move(g.cloud);
        r.weight = std::move(g.counts);
        // The bounding box: members ascend, and so do their pixels (the
        // sample is in pixel order), so the row advances without a division.
        // The extremes are locals: stores into region_of_sample (int32)
        // could alias the Region's int fields and force them through memory.
        const std::int64_t w2 = sample.cloud.width();
        const std::int32_t region_id = std::int32_t(c);
        int row0 = std::numeric_limits<int>::max(), row1 = 0, col0 = std::numeric_limits<int>::max(), col1 = 0;
        int row = 0;
        std::int64_t row_start = 0;
        for (const Index i : members) {
            region_of_sample[i] = region_id;
            const std::int64_t p = sample.cloud.source_index(i);
            while (p >= row_start + w2) {
                ++row;
                row_start += w2;
            }
            const int col = int(p - row_start);
            row0 = std::min(row0, row);
            row1 = std::max(row1, row);
            col0 = std::min(col0, col);
            col1 = std::max(col1, col);
        }
        r.row0 = row0;
        r.row1 = row1;
        r.col0 = col0;
        r.col1 = col1;
        out.scene_points += std::size_t(r.cloud.size());
    };

    const TableGeometry geometry(options);
    const ConsensusOptions consensus{options.threshold, options.confidence, options.max_iterations};
    const bool constrained = approach != TableApproach::baseline;
    std::optional<detail::TableCandidate> best;
    std::size_t best_cluster = 0;
    for (std::size_t c = 0; c < regions.size(); ++c) {
        const double region_weight = regions[c].total;
        if (region_weight < min_points) continue;
        // A plane's support is at most its region's weight, and only a larger
        // support replaces the best: a region no heavier than the best support
        // so far cannot change the result.
        if (best && region_weight <= best->support) continue;
        if (sample.organized) examine(c);
        ++out.regions;
        const PointCloud& region = regions[c].cloud;
        const std::vector<Index>& weight = regions[c].weight;
        // PROSAC's quality: the Kinect's depth noise grows as z^2 (Khoshelham
        // & Elberink 2012), so the nearest points are sampled first. Only the
        // order matters to PROSAC; 1/z^2 names the reason.
        std::vector<float> quality(region.size());
        for (Index i = 0; i < region.size(); ++i) {
            const float z = region.point(i).z();
            quality[i] = z > 0 ? 1.0f / (z * z) : 0.0f;
        }
        const auto support_of = [&](const std::vector<Index>& inliers) {
            double w = 0;
            for (const Index k : inliers) w += double(weight[k]);
            return w;
        };
        const auto enough = consensus_constraint([&](const Plane<float>&, const Consensus<CloudView>& cons) {
            return support_of(cons.inliers) >= min_points;
        });
        const auto passes = [&](const Plane<float>& plane, double support) {
            return support >= min_points && geometry.accept_hypothesis(plane);
        };
        std::optional<detail::TableCandidate> candidate;
        const std::uint64_t seed = options.seed + c;
        switch (approach) {
            case TableApproach::baseline: {
                // The largest plane by PROSAC, whatever it is (paper 000's baseline).
                ++out.fits;
                const auto r = fit_with<Plane<float>, LocalOptimization>(Estimator::Prosac, region, consensus, seed, NoConstraint{},
                                                                         EstimatorInputs{&quality});
                if (r.found()) candidate = detail::TableCandidate{*r.model, support_of(r.inliers)};
                break;
            }
            case TableApproach::least_squares: {
                // One plane through every point of the region, then the constraints.
                ++out.fits;
                if (const auto fit = Plane<float>::fit_all(region.view())) {
                    std::vector<Index> inliers;
                    for (Index i = 0; i < region.size(); ++i)
                        if (fit->plane.distance(region.point(i)) < float(options.threshold)) inliers.push_back(i);
                    const double support = support_of(inliers);
                    if (passes(fit->plane, support)) candidate = detail::TableCandidate{fit->plane, support};
                }
                break;
            }
            case TableApproach::hough: {
                // Paper 000 Eq. 1 over a 4-degree direction ball and 2 cm rho bins
                // reaching past the highest camera; peaks refused by the
                // constraints are skipped (StandardHough::max_rejected).
                ++out.fits;
                hough::StandardHoughOptions ho;
                ho.ball.phi_num = 45;
                ho.ball.theta_num = 90;
                ho.ball.rho_max = std::max(1.0, options.height_max + 0.5);
                ho.ball.rho_num = std::size_t(std::ceil(ho.ball.rho_max / 0.02));
                ho.threshold = options.threshold;
                ho.max_planes = 1;
                ho.max_points = options.hough_voters;
                const auto r = hough::StandardHough(ho).fit(region.view(), seed, geometry && enough);
                if (r.found()) candidate = detail::TableCandidate{*r.model, support_of(r.inliers)};
                break;
            }
            case TableApproach::prosac_algorithm3: {
                // Paper 000 Algorithm 3, lines 5-19. A region of >= pc of the scene
                // may hold table and wall together: PROSAC is repeated until its
                // plane satisfies the constraints. Running it again on the same
                // points would return the same plane, so each repetition drops
                // the inliers of the refused plane (sequential extraction).
                const bool repeat = region_weight >= options.repeat_region_share * scene_weight;
                std::vector<Index> remaining(region.size());
                for (Index i = 0; i < region.size(); ++i) remaining[i] = i;
                const std::size_t tries = repeat ? options.max_repeats : 1;
                for (std::size_t t = 0; t < tries; ++t) {
                    const PointCloud part = region.select(remaining);
                    std::vector<float> part_quality(remaining.size());
                    for (std::size_t k = 0; k < remaining.size(); ++k) part_quality[k] = quality[remaining[k]];
                    ++out.fits;
                    const auto r = fit_with<Plane<float>, LocalOptimization>(Estimator::Prosac, part, consensus, seed + 977 * t,
                                                                             NoConstraint{}, EstimatorInputs{&part_quality});
                    if (!r.found()) break;
                    std::vector<Index> inliers(r.inliers.size());
                    for (std::size_t k = 0; k < inliers.size(); ++k) inliers[k] = remaining[r.inliers[k]];
                    const double support = support_of(inliers);
                    if (passes(*r.model, support)) {
                        candidate = detail::TableCandidate{*r.model, support};
                        break;
                    }
                    std::vector<char> taken(region.size(), 0);
                    for (const Index k : inliers) taken[k] = 1;
                    std::vector<Index> rest;
                    double rest_weight = 0;
                    for (const Index k : remaining)
                        if (!taken[k]) {
                            rest.push_back(k);
                            rest_weight += double(weight[k]);
                        }
                    if (rest_weight < min_points || rest.size() < 3) break;
                    remaining.swap(rest);
                }
                break;
            }
            default: {
                // RANSAC, MLESAC, MSAC, PROSAC (LMedS) with the constraints inside the estimator.
                const Estimator e = approach == TableApproach::ransac   ? Estimator::Ransac
                                    : approach == TableApproach::mlesac ? Estimator::Mlesac
                                    : approach == TableApproach::prosac ? Estimator::Prosac
                                    : approach == TableApproach::lmeds  ? Estimator::Lmeds
                                                                        : Estimator::Msac;
                ++out.fits;
                // Uniform samplers: no more hypotheses than the table's least
                // share of this region needs (detail::table_iteration_cap).
                ConsensusOptions region_consensus = consensus;
                if (e == Estimator::Ransac || e == Estimator::Msac || e == Estimator::Mlesac)
                    region_consensus.max_iterations =
                        detail::table_iteration_cap(weight, min_points, Plane<float>::kSampleSize, options.confidence, consensus.max_iterations);
                const auto r = fit_with<Plane<float>, LocalOptimization>(e, region, region_consensus, seed, geometry && enough,
                                                                         EstimatorInputs{&quality});
                if (r.found()) candidate = detail::TableCandidate{*r.model, support_of(r.inliers)};
                break;
            }
        }
        if (candidate && constrained) {
            // A plane that cuts obliquely through a surface outside the window (a table
            // seen from higher than height_max, the floor just beyond it) can satisfy the
            // constraints with the strip of points it crosses. The least-squares plane of
            // that strip is the surface's own and leaves the window: not the table.
            std::vector<Index> near;
            for (Index i = 0; i < region.size(); ++i)
                if (candidate->plane.distance(region.point(i)) < float(options.threshold)) near.push_back(i);
            const auto fit = Plane<float>::fit(region.view(), near);
            if (fit && !geometry.accept_hypothesis(fit->plane)) candidate.reset();
        }
        if (candidate && (!best || candidate->support > best->support)) {
            best = candidate;
            best_cluster = c;
        }
    }
    if (!best) {
        out.message = std::string(constrained ? "no plane satisfied the table constraints" : "no plane was found") + " in " +
                      std::to_string(out.regions) + " regions of >= " + std::to_string(std::size_t(min_points)) + " points";
        out.elapsed_ms = clock.elapsed_ms();
        return out;
    }
    out.support = best->support;
    // Back to full resolution: points within the threshold that belong to the
    // winning region (on a depth frame: whose block's kept pixel does).
    const Plane<float> hypothesis = best->plane;
    std::vector<Index> inliers;
    // The refit's points: the inliers on the kept pixels (on a depth frame a
    // 1/stride^2 sample, thousands of points; the PCA of all would cost as much
    // as the rest of the pipeline and move the plane by far less than the noise).
    std::vector<Index> fit_points;
    std::vector<char> in_best;
    if (!sample.organized) {
        in_best.assign(std::size_t(whole.cloud.size()), 0);
        for (const Index v : clusters[best_cluster]) in_best[v] = 1;
    }
    const float threshold = float(options.threshold);
    // |n . p + d| < threshold straight from the cloud's columns (this runs for
    // every pixel of the table's blocks).
    const float* PX = cloud.points().col(0).data();
    const float* PY = cloud.points().col(1).data();
    const float* PZ = cloud.points().col(2).data();
    const float hn_x = hypothesis.normal().x(), hn_y = hypothesis.normal().y(), hn_z = hypothesis.normal().z(), hd = hypothesis.offset();
    const detail::PlaneBand band(PX, PY, PZ, hn_x, hn_y, hn_z, hd, threshold);
    const auto near_plane = [&](Index i) { return band.near(i); };
    const bool normal_test = options.inlier_normal_max_deg < 90.0;
    const float cos_normal = float(std::cos(deg_to_rad(options.inlier_normal_max_deg)));
    if (sample.organized) {
        // Pixel order, the block's kept pixel found by row and column (no division per point).
        const int w = cloud.width(), h = cloud.height(), w2 = sample.cloud.width(), st = sample.stride;
        const auto& map = cloud.pixel_map();
        const auto& kept = sample.cloud.pixel_map();
        // At most every pixel of the region's bounding box.
        const Region& box = regions[best_cluster];
        inliers.reserve(std::min(std::size_t(w) * std::size_t(h), std::size_t(box.row1 - box.row0 + 1) * std::size_t(st) *
                                                                      std::size_t(box.col1 - box.col0 + 1) * std::size_t(st)));
        fit_points.reserve(std::size_t(best->support));
        // Only the rows and columns of the region's bounding box can hold its points.
        const Region& won = regions[best_cluster];
        // A point faces like the table when its block's kept pixel does (the
        // normal from the strided image: 1/stride^2 of the work, and neighbours
        // `stride` pixels apart see through more of the Kinect's depth noise).
        const std::vector<char> faces =
            normal_test ? detail::faces_like(sample.cloud, region_of_sample, std::int32_t(best_cluster), won.row0, won.row1, won.col0,
                                             won.col1, hypothesis.normal(), cos_normal)
                        : std::vector<char>(std::size_t(sample.cloud.size()), 1);
        // Per block (a kept pixel and the stride x stride pixels it stands for):
        // the region and normal tests once per block row, then the distance per
        // pixel over each run of passing blocks. Rows and runs go in pixel
        // order, so the inliers come out ascending.
        const std::int32_t won_id = std::int32_t(best_cluster);
        std::vector<std::pair<int, int>> runs;  // [first, last) full-resolution columns of passing blocks
        std::size_t found = 0;                  // inliers written so far
        const int r_end = std::min(h, (won.row1 + 1) * st);
        for (int r2 = won.row0; r2 <= won.row1; ++r2) {
            const std::size_t row2 = std::size_t(r2) * std::size_t(w2);
            runs.clear();
            for (int c2 = won.col0; c2 <= won.col1; ++c2) {
                const std::int32_t s = kept[row2 + std::size_t(c2)];
                if (s < 0 || !faces[std::size_t(s)] || region_of_sample[std::size_t(s)] != won_id) continue;
                // The sampled point itself: one of the refit's points when near the plane.
                if (near_plane(sample.input_of[std::size_t(s)])) fit_points.push_back(sample.input_of[std::size_t(s)]);
                const int c_begin = c2 * st, c_end = std::min(w, c_begin + st);
                if (!runs.empty() && runs.back().second == c_begin)
                    runs.back().second = c_end;
                else
                    runs.emplace_back(c_begin, c_end);
            }
            if (runs.empty()) continue;
            std::size_t run_pixels = 0;
            for (const auto& run : runs) run_pixels += std::size_t(run.second - run.first);
            const int r_last = std::min(r_end, (r2 + 1) * st);
            // Room for every pixel of these rows, then a branch-free append:
            // the index is written always and kept when the pixel passes.
            inliers.resize(found + run_pixels * std::size_t(r_last - r2 * st));
            Index* to = inliers.data();
            for (int r = r2 * st; r < r_last; ++r) {
                const std::size_t row = std::size_t(r) * std::size_t(w);
                for (const auto& [c_begin, c_end] : runs) {
                    if (map.empty())
                        band.append_dense(Index(row), c_begin, c_end, to, found);
                    else
                        band.append_mapped(map.data() + row, c_begin, c_end, to, found);
                }
            }
        }
        inliers.resize(found);
        if (!std::is_sorted(inliers.begin(), inliers.end())) std::sort(inliers.begin(), inliers.end());
    } else {
        for (Index i = 0; i < cloud.size(); ++i) {
            const Index v = whole.voxel_of[i];
            if (v == spatial::VoxelGridResult::kDropped || !in_best[v] || !near_plane(i)) continue;
            // Unorganized clouds: the test needs the cloud's own normals.
            if (normal_test && cloud.has_normals() && std::abs(cloud.normal(i).dot(hypothesis.normal())) < cos_normal) continue;
            inliers.push_back(i);
        }
    }
    Plane<float> chosen = hypothesis.offset() < 0 ? hypothesis.flipped() : hypothesis;
    if (auto fit = Plane<float>::fit(cloud.view(), sample.organized ? fit_points : inliers)) {
        const Plane<float> refined = fit->plane.offset() < 0 ? fit->plane.flipped() : fit->plane;
        // A refit never breaks the constraints (the baseline has none).
        if (!constrained || geometry.accept_hypothesis(refined)) chosen = refined;
        out.centroid = fit->centroid.cast<float>();
    }
    out.plane = chosen;
    out.inliers = std::move(inliers);
    if (sample.organized) out.sampled_inliers = std::move(fit_points);
    out.elapsed_ms = clock.elapsed_ms();
    return out;
}

}  // namespace shapesac::pipelines
