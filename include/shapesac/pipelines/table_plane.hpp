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
#include <shapesac/consensus/stopping/adaptive_stopping.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/constraints/inlier_support.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/hough/standard_hough.hpp>
#include <shapesac/kernels/surface_facing.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/pipelines/table_plane/approach.hpp>
#include <shapesac/pipelines/table_plane/options.hpp>
#include <shapesac/pipelines/table_plane/region_fits.hpp>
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

/// One region of Algorithm 1: voxel centroids, each weighing the points it stands for.
struct TableRegion {
    PointCloud cloud;           ///< voxel centroids (empty until examined, on a depth frame)
    std::vector<Index> weight;  ///< points per centroid
    double total = 0;           ///< points of the region
    int row0 = 0, row1 = -1, col0 = 0, col1 = -1;  ///< depth frames: the pixel bounding box in the strided image
};

/// Step 1 and Algorithm 1's output: the frame's sample and its regions.
///  * A depth frame (organized): Euclidean clusters over the strided image
///    (union-find over neighbouring pixels within cluster_tolerance, the
///    organized path of spatial/euclidean_clustering.hpp); each region large
///    enough to be the table goes through the voxel grid when it is examined.
///  * Any other cloud: the voxel grid of the whole cloud, then kd-tree
///    clusters of the voxels, as paper 000 orders the steps.
/// Either way a region is a set of voxel centroids, each weighing the points
/// it stands for: the voxel grid evens out density, and the 10 % rule counts
/// points, so the near table keeps its share of the frame.
struct TableRegions {
    TableSceneSample sample;
    double scene_weight = 0;  ///< points of the (strided) frame
    double min_points = 0;    ///< the least a table holds: min_scene_share of the frame, 3 at least
    std::vector<TableRegion> regions;
    spatial::VoxelGridOptions voxels;
    spatial::Clusters pixel_clusters;            ///< depth frames: the regions' pixels, largest first
    std::vector<std::int32_t> region_of_sample;  ///< depth frames: sampled point -> region, -1 when in none
    spatial::VoxelGridResult whole;              ///< other clouds: the grid of the whole cloud
    spatial::Clusters clusters;                  ///< other clouds: the voxel clusters
};

inline TableRegions find_table_regions(const PointCloud& cloud, const TablePlaneOptions& options, std::size_t& scene_points) {
    TableRegions s;
    s.sample = sample_table_scene(cloud, options.pixel_stride);
    s.scene_weight = double(s.sample.cloud.size());
    s.min_points = std::max(3.0, options.min_scene_share * s.scene_weight);
    s.voxels.leaf_size = Eigen::Vector3f::Constant(options.voxel_leaf);
    spatial::ClusteringOptions co;
    co.tolerance = options.cluster_tolerance;
    co.min_size = 3;
    if (s.sample.organized) {
        co.search = spatial::ClusterSearch::Organized;
        // Only regions that may hold the table are examined: smaller ones are
        // not collected at all.
        co.min_size = Index(std::ceil(s.min_points));
        s.pixel_clusters = spatial::euclidean_clusters(s.sample.cloud, co);
        s.region_of_sample.assign(std::size_t(s.sample.cloud.size()), -1);
        // Each region's voxel grid waits until the region is examined
        // (voxelise_region): one that cannot beat the best plane so far is not.
        for (const auto& members : s.pixel_clusters) {
            if (double(members.size()) < s.min_points) break;  // largest first
            s.regions.push_back(TableRegion{PointCloud(), {}, double(members.size())});
        }
    } else {
        s.whole = spatial::voxel_grid(s.sample.cloud, s.voxels);
        scene_points = s.whole.cloud.size();
        s.clusters = spatial::euclidean_clusters(s.whole.cloud, co);
        for (const auto& members : s.clusters) {
            TableRegion r{PointCloud(), {}, 0.0};
            for (const Index v : members) r.total += double(s.whole.counts[v]);
            if (r.total >= s.min_points) {  // a smaller region is never examined: leave its cloud empty
                r.cloud = s.whole.cloud.select(members);
                r.weight.reserve(members.size());
                for (const Index v : members) r.weight.push_back(s.whole.counts[v]);
            }
            s.regions.push_back(std::move(r));
        }
    }
    return s;
}

/// A depth frame's region c when it is examined: its voxel grid, its pixel
/// bounding box, and its points labelled c in region_of_sample. `member_points`
/// is scratch kept between regions. Returns the region's voxels.
inline std::size_t voxelise_region(TableRegions& s, std::size_t c, spatial::VoxelGrid& grid, PointMatrix& member_points) {
    const std::vector<Index>& members = s.pixel_clusters[c];
    const float* SX = s.sample.cloud.points().col(0).data();
    const float* SY = s.sample.cloud.points().col(1).data();
    const float* SZ = s.sample.cloud.points().col(2).data();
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
    TableRegion& r = s.regions[c];
    r.cloud = std::move(g.cloud);
    r.weight = std::move(g.counts);
    // The bounding box: members ascend, and so do their pixels (the
    // sample is in pixel order), so the row advances without a division.
    // The extremes are locals: stores into region_of_sample (int32)
    // could alias the region's int fields and force them through memory.
    const std::int64_t w2 = s.sample.cloud.width();
    const std::int32_t region_id = std::int32_t(c);
    int row0 = std::numeric_limits<int>::max(), row1 = 0, col0 = std::numeric_limits<int>::max(), col1 = 0;
    int row = 0;
    std::int64_t row_start = 0;
    for (const Index i : members) {
        s.region_of_sample[i] = region_id;
        const std::int64_t p = s.sample.cloud.source_index(i);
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
    return std::size_t(r.cloud.size());
}

/// The winning plane's inliers at full resolution, and the refit's points.
struct FullResolution {
    std::vector<Index> inliers;     ///< indices into the input cloud, ascending
    std::vector<Index> fit_points;  ///< depth frames: the inliers on the kept pixels
};

/// A depth frame: per block (a kept pixel and the stride x stride pixels it
/// stands for) the region and normal tests once per block row, then the
/// distance per pixel over each run of passing blocks. Rows and runs go in
/// pixel order, so the inliers come out ascending. A point faces like the
/// table when its block's kept pixel does (the normal from the strided image:
/// 1/stride^2 of the work, and neighbours `stride` pixels apart see through
/// more of the Kinect's depth noise).
inline FullResolution full_resolution_organized(const PointCloud& cloud, const TableRegions& s, std::size_t best, double support,
                                                const PlaneBand& band, const Eigen::Vector3f& normal, bool normal_test, float cos_normal) {
    FullResolution out;
    const int w = cloud.width(), h = cloud.height(), w2 = s.sample.cloud.width(), st = s.sample.stride;
    const auto& map = cloud.pixel_map();
    const auto& kept = s.sample.cloud.pixel_map();
    // Only the rows and columns of the region's bounding box can hold its
    // points: at most every pixel of it.
    const TableRegion& won = s.regions[best];
    out.inliers.reserve(std::min(std::size_t(w) * std::size_t(h), std::size_t(won.row1 - won.row0 + 1) * std::size_t(st) *
                                                                      std::size_t(won.col1 - won.col0 + 1) * std::size_t(st)));
    out.fit_points.reserve(std::size_t(support));
    const std::vector<char> faces = normal_test ? faces_like(s.sample.cloud, s.region_of_sample, std::int32_t(best), won.row0, won.row1,
                                                             won.col0, won.col1, normal, cos_normal)
                                                : std::vector<char>(std::size_t(s.sample.cloud.size()), 1);
    const std::int32_t won_id = std::int32_t(best);
    std::vector<std::pair<int, int>> runs;  // [first, last) full-resolution columns of passing blocks
    std::size_t found = 0;                  // inliers written so far
    const int r_end = std::min(h, (won.row1 + 1) * st);
    for (int r2 = won.row0; r2 <= won.row1; ++r2) {
        const std::size_t row2 = std::size_t(r2) * std::size_t(w2);
        runs.clear();
        for (int c2 = won.col0; c2 <= won.col1; ++c2) {
            const std::int32_t k = kept[row2 + std::size_t(c2)];
            if (k < 0 || !faces[std::size_t(k)] || s.region_of_sample[std::size_t(k)] != won_id) continue;
            // The sampled point itself: one of the refit's points when near the plane.
            if (band.near(s.sample.input_of[std::size_t(k)])) out.fit_points.push_back(s.sample.input_of[std::size_t(k)]);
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
        out.inliers.resize(found + run_pixels * std::size_t(r_last - r2 * st));
        Index* to = out.inliers.data();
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
    out.inliers.resize(found);
    if (!std::is_sorted(out.inliers.begin(), out.inliers.end())) std::sort(out.inliers.begin(), out.inliers.end());
    return out;
}

/// Any other cloud: the points of the winning region's voxels near the plane
/// (and, with the cloud's own normals, facing like it).
inline FullResolution full_resolution_unorganized(const PointCloud& cloud, const TableRegions& s, std::size_t best, const PlaneBand& band,
                                                  const Eigen::Vector3f& normal, bool normal_test, float cos_normal) {
    FullResolution out;
    std::vector<char> in_best(std::size_t(s.whole.cloud.size()), 0);
    for (const Index v : s.clusters[best]) in_best[v] = 1;
    for (Index i = 0; i < cloud.size(); ++i) {
        const Index v = s.whole.voxel_of[i];
        if (v == spatial::VoxelGridResult::kDropped || !in_best[v] || !band.near(i)) continue;
        if (normal_test && cloud.has_normals() && std::abs(cloud.normal(i).dot(normal)) < cos_normal) continue;
        out.inliers.push_back(i);
    }
    return out;
}

/// Back to full resolution: points within the threshold that belong to the
/// winning region (on a depth frame: whose block's kept pixel does), tested
/// by |n . p + d| < threshold straight from the cloud's columns. The refit's
/// points on a depth frame are the inliers on the kept pixels, a 1/stride^2
/// sample (thousands of points; the PCA of all would cost as much as the rest
/// of the pipeline and move the plane by far less than the noise).
inline FullResolution full_resolution_inliers(const PointCloud& cloud, const TableRegions& s, std::size_t best, double support,
                                              const Plane<float>& hypothesis, const TablePlaneOptions& options) {
    const float* PX = cloud.points().col(0).data();
    const float* PY = cloud.points().col(1).data();
    const float* PZ = cloud.points().col(2).data();
    const PlaneBand band(PX, PY, PZ, hypothesis.normal().x(), hypothesis.normal().y(), hypothesis.normal().z(), hypothesis.offset(),
                         float(options.threshold));
    const bool normal_test = options.inlier_normal_max_deg < 90.0;
    const float cos_normal = float(std::cos(deg_to_rad(options.inlier_normal_max_deg)));
    return s.sample.organized ? full_resolution_organized(cloud, s, best, support, band, hypothesis.normal(), normal_test, cos_normal)
                              : full_resolution_unorganized(cloud, s, best, band, hypothesis.normal(), normal_test, cos_normal);
}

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
    // Step 1 and Algorithm 1 (the cloud itself came from Eq. 2).
    detail::TableRegions scene = detail::find_table_regions(cloud, options, out.scene_points);
    spatial::VoxelGrid grid(scene.voxels);
    PointMatrix member_points;  // one region's points, the voxel grid's input
    const TableGeometry geometry(options);
    const ConsensusOptions consensus{options.threshold, options.confidence, options.max_iterations};
    const bool constrained = approach != TableApproach::Baseline;
    std::optional<detail::TableCandidate> best;
    std::size_t best_region = 0;
    for (std::size_t c = 0; c < scene.regions.size(); ++c) {
        const double region_weight = scene.regions[c].total;
        if (region_weight < scene.min_points) continue;
        // A plane's support is at most its region's weight, and only a larger
        // support replaces the best: a region no heavier than the best support
        // so far cannot change the result.
        if (best && region_weight <= best->support) continue;
        if (scene.sample.organized) out.scene_points += detail::voxelise_region(scene, c, grid, member_points);
        ++out.regions;
        const detail::TableRegion& region = scene.regions[c];
        const std::vector<float> quality = detail::nearest_first_quality(region.cloud);
        const detail::RegionFit fit{options,      geometry,           consensus,        region.cloud,     region.weight, quality,
                                    region_weight, scene.scene_weight, scene.min_points, options.seed + c, out.fits};
        std::optional<detail::TableCandidate> candidate = detail::fit_region(approach, fit);
        if (candidate && constrained && detail::cuts_obliquely(*candidate, fit)) candidate.reset();
        if (candidate && (!best || candidate->support > best->support)) {
            best = candidate;
            best_region = c;
        }
    }
    if (!best) {
        out.message = std::string(constrained ? "no plane satisfied the table constraints" : "no plane was found") + " in " +
                      std::to_string(out.regions) + " regions of >= " + std::to_string(std::size_t(scene.min_points)) + " points";
        out.elapsed_ms = clock.elapsed_ms();
        return out;
    }
    out.support = best->support;
    const Plane<float> hypothesis = best->plane;
    detail::FullResolution full = detail::full_resolution_inliers(cloud, scene, best_region, best->support, hypothesis, options);
    Plane<float> chosen = hypothesis.offset() < 0 ? hypothesis.flipped() : hypothesis;
    if (auto fit = Plane<float>::fit(cloud.view(), scene.sample.organized ? full.fit_points : full.inliers)) {
        const Plane<float> refined = fit->plane.offset() < 0 ? fit->plane.flipped() : fit->plane;
        // A refit never breaks the constraints (the baseline has none).
        if (!constrained || geometry.accept_hypothesis(refined)) chosen = refined;
        out.centroid = fit->centroid.cast<float>();
    }
    out.plane = chosen;
    out.inliers = std::move(full.inliers);
    if (scene.sample.organized) out.sampled_inliers = std::move(full.fit_points);
    out.elapsed_ms = clock.elapsed_ms();
    return out;
}

}  // namespace shapesac::pipelines
