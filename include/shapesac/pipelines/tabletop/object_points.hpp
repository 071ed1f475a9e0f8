// shapesac/pipelines/tabletop/object_points.hpp — paper 003, Step 4: the
// points above the table (0 < z < T in the table frame) and inside its
// outline, picked in one pass over the frame.
//
// Beyond the paper: the points are limited to the table's convex outline (the
// paper's false boxes on walls and chairs next to the table, Sec. IV.B), and
// the band t grows with the Kinect's depth noise.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/kernels/height_band.hpp>
#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/spatial/euclidean_clustering.hpp>
#include <shapesac/spatial/plane_hull.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace shapesac::pipelines::tabletop {

/// The inside of a counter-clockwise convex polygon (x, y), shrunk by a margin:
/// one half-plane n_k . p >= c_k + margin per edge, n_k its inward unit normal.
class ConvexRegion {
public:
    ConvexRegion(const std::vector<Eigen::Vector2d>& poly, double margin) {
        const std::size_t m = poly.size();
        if (m < 3) return;
        for (std::size_t k = 0; k < m; ++k) {
            const Eigen::Vector2d& a = poly[k];
            const Eigen::Vector2d e = poly[(k + 1) % m] - a;
            const double len = e.norm();
            if (!(len > 0)) continue;
            const Eigen::Vector2d n(-e.y() / len, e.x() / len);  // inward for counter-clockwise
            nx_.push_back(float(n.x()));
            ny_.push_back(float(n.y()));
            c_.push_back(float(n.dot(a) + margin));
        }
        // The margin (>= 0) only shrinks the polygon; 1 mm of slack covers the
        // half-plane tests' rounding.
        constexpr double kSlack = 1e-3;
        double x0 = poly[0].x(), x1 = x0, y0 = poly[0].y(), y1 = y0;
        for (const Eigen::Vector2d& v : poly) {
            x0 = std::min(x0, v.x()), x1 = std::max(x1, v.x());
            y0 = std::min(y0, v.y()), y1 = std::max(y1, v.y());
        }
        lo_x_ = float(x0 - kSlack), hi_x_ = float(x1 + kSlack), lo_y_ = float(y0 - kSlack), hi_y_ = float(y1 + kSlack);
        if (nx_.size() < 3) return;
        // Cells over the box, each known inside, outside or on the boundary:
        // inside when its four corners pass every half-plane by kSure (a
        // half-plane's test is linear, so the whole cell passes, and by more
        // than float rounding), outside when they all fail one by kSure. Only
        // a boundary cell's points take the test per edge.
        constexpr double kSure = 1e-4;
        cell_w_ = (double(hi_x_) - double(lo_x_)) / kCells, cell_h_ = (double(hi_y_) - double(lo_y_)) / kCells;
        inv_w_ = float(1.0 / cell_w_), inv_h_ = float(1.0 / cell_h_);
        const std::size_t e = nx_.size();
        std::vector<double> corner(std::size_t(kCells + 1) * (kCells + 1) * e);  // n . corner - c per edge
        for (int j = 0; j <= kCells; ++j)
            for (int i = 0; i <= kCells; ++i) {
                const double x = double(lo_x_) + i * cell_w_, y = double(lo_y_) + j * cell_h_;
                for (std::size_t k = 0; k < e; ++k)
                    corner[(std::size_t(j) * (kCells + 1) + std::size_t(i)) * e + k] = double(nx_[k]) * x + double(ny_[k]) * y - double(c_[k]);
            }
        for (int j = 0; j < kCells; ++j)
            for (int i = 0; i < kCells; ++i) {
                const double* at[4] = {&corner[(std::size_t(j) * (kCells + 1) + std::size_t(i)) * e],
                                       &corner[(std::size_t(j) * (kCells + 1) + std::size_t(i + 1)) * e],
                                       &corner[(std::size_t(j + 1) * (kCells + 1) + std::size_t(i)) * e],
                                       &corner[(std::size_t(j + 1) * (kCells + 1) + std::size_t(i + 1)) * e]};
                bool inside = true, outside = false;
                for (std::size_t k = 0; k < e; ++k) {
                    const double lo = std::min({at[0][k], at[1][k], at[2][k], at[3][k]});
                    const double hi = std::max({at[0][k], at[1][k], at[2][k], at[3][k]});
                    inside = inside && lo >= kSure;
                    outside = outside || hi <= -kSure;
                }
                cell_[std::size_t(j) * kCells + std::size_t(i)] = outside ? kOutside : inside ? kInside : kBoundary;
            }
    }
    /// The polygon's own box; every point inside the region is inside it.
    struct Box {
        float lo_x, hi_x, lo_y, hi_y;
    };
    /// An empty region has an inverted box (lo > hi): it holds nothing.
    Box box() const noexcept { return nx_.size() < 3 ? Box{1.f, -1.f, 1.f, -1.f} : Box{lo_x_, hi_x_, lo_y_, hi_y_}; }

    bool contains(float x, float y) const noexcept {
        if (nx_.size() < 3 || x < lo_x_ || x > hi_x_ || y < lo_y_ || y > hi_y_) return false;
        return contains_within_box(x, y);
    }

    /// contains() for a point already known inside box() (the caller tested
    /// lo <= x <= hi, 4 points at a time).
    bool contains_within_box(float x, float y) const noexcept {
        const int i = std::min(kCells - 1, std::max(0, int((x - lo_x_) * inv_w_)));
        const int j = std::min(kCells - 1, std::max(0, int((y - lo_y_) * inv_h_)));
        const std::uint8_t state = cell_[std::size_t(j) * kCells + std::size_t(i)];
        if (state != kBoundary) return state == kInside;
        for (std::size_t k = 0; k < nx_.size(); ++k)
            if (nx_[k] * x + ny_[k] * y < c_[k]) return false;
        return true;
    }

private:
    std::vector<float> nx_, ny_, c_;
    // The polygon's own box (the margin only shrinks the region); inverted: holds nothing.
    float lo_x_ = 1.f, hi_x_ = -1.f, lo_y_ = 1.f, hi_y_ = -1.f;
    static constexpr int kCells = 16;  // per side of the box
    static constexpr std::uint8_t kOutside = 0, kInside = 1, kBoundary = 2;
    double cell_w_ = 0, cell_h_ = 0;
    float inv_w_ = 0, inv_h_ = 0;
    std::array<std::uint8_t, std::size_t(kCells) * kCells> cell_{};
};

/// The convex hull (x, y in the table frame, counter-clockwise) of the
/// table's inliers. The hull's vertices are extreme points, so only the
/// extremes of 1-cm strips go into the hull (spatial/plane_hull.hpp): a few
/// hundred candidates instead of sorting every inlier of a VGA frame.
inline std::vector<Eigen::Vector2d> table_outline(const PointCloud& cloud, const std::vector<Index>& inliers, const Eigen::Matrix3f& r,
                                                  const Eigen::Vector3f& t) {
    std::vector<Eigen::Vector2d> outline;
    if (inliers.size() < 3) return outline;
    const auto& P = cloud.points();
    std::vector<float> xs(inliers.size()), ys(inliers.size());
    float x0 = std::numeric_limits<float>::max(), y0 = x0, x1 = -x0, y1 = -x0;
    for (std::size_t k = 0; k < inliers.size(); ++k) {
        const Eigen::Vector3f p = P.row(inliers[k]).transpose();
        xs[k] = r.row(0).dot(p) + t.x();
        ys[k] = r.row(1).dot(p) + t.y();
        x0 = std::min(x0, xs[k]), x1 = std::max(x1, xs[k]);
        y0 = std::min(y0, ys[k]), y1 = std::max(y1, ys[k]);
    }
    const float strip = std::max({0.01f, (x1 - x0) / 1000.f, (y1 - y0) / 1000.f});
    const std::size_t nx = std::size_t((x1 - x0) / strip) + 1, ny = std::size_t((y1 - y0) / strip) + 1;
    constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    constexpr float kInf = std::numeric_limits<float>::infinity();
    // Per x strip the lowest and highest y, per y strip the lowest and highest
    // x: the first point reaching each, its value kept beside its index (a
    // compare against ys[lo_y[bx]] would wait for a load through the index).
    struct Extreme {
        float value;
        std::size_t at;
    };
    std::vector<Extreme> lo_y(nx, {kInf, kNone}), hi_y(nx, {-kInf, kNone}), lo_x(ny, {kInf, kNone}), hi_x(ny, {-kInf, kNone});
    for (std::size_t k = 0; k < inliers.size(); ++k) {
        const float x = xs[k], y = ys[k];  // finite: the cloud's points are
        const std::size_t bx = std::min(nx - 1, std::size_t((x - x0) / strip));
        const std::size_t by = std::min(ny - 1, std::size_t((y - y0) / strip));
        if (y < lo_y[bx].value) lo_y[bx] = {y, k};
        if (y > hi_y[bx].value) hi_y[bx] = {y, k};
        if (x < lo_x[by].value) lo_x[by] = {x, k};
        if (x > hi_x[by].value) hi_x[by] = {x, k};
    }
    std::vector<Index> candidates;
    for (const auto* v : {&lo_y, &hi_y, &lo_x, &hi_x})
        for (const Extreme& e : *v)
            if (e.at != kNone) candidates.push_back(inliers[e.at]);
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    // The hull in the table plane z = 0 of the table frame: project the candidates there.
    PointMatrix flat(Eigen::Index(candidates.size()), 3);
    for (std::size_t k = 0; k < candidates.size(); ++k) {
        const Eigen::Vector3f p = P.row(candidates[k]).transpose();
        flat.row(Eigen::Index(k)) << r.row(0).dot(p) + t.x(), r.row(1).dot(p) + t.y(), 0.f;
    }
    const PointCloud flat_cloud(std::move(flat));
    const auto hull = spatial::plane_hull(flat_cloud, Eigen::Vector3f::UnitZ(), 0.f);
    for (const Eigen::Vector3f& v : hull.polygon_3d) outline.emplace_back(double(v.x()), double(v.y()));
    if (outline.size() >= 3) {  // counter-clockwise seen from +z
        double area2 = 0;
        for (std::size_t k = 0; k < outline.size(); ++k) {
            const auto& a = outline[k];
            const auto& b = outline[(k + 1) % outline.size()];
            area2 += a.x() * b.y() - b.x() * a.y();
        }
        if (area2 < 0) std::reverse(outline.begin(), outline.end());
    }
    return outline;
}

/// Points picked from a cloud, with their coordinates copied as they were
/// read (a later gather of a sparse subset of a VGA frame misses the cache
/// at every point).
struct PickedPoints {
    std::vector<Index> index;  ///< ascending indices into the cloud
    std::vector<float> x, y, z;
    void push(Index i, float px, float py, float pz) {
        index.push_back(i);
        x.push_back(px);
        y.push_back(py);
        z.push_back(pz);
    }
};

/// The picked points as a cloud. A depth frame's subset stays organized, as
/// an image cropped to the subset's pixel box: the clustering's pixel
/// neighbours are the same, and the pixel map covers the few objects instead
/// of the whole frame (a VGA frame's map is 1.2 MB to fill).
inline PointCloud picked_cloud(const PointCloud& cloud, const PickedPoints& picked) {
    const std::vector<Index>& indices = picked.index;
    const std::size_t n = indices.size();
    PointMatrix points(Eigen::Index(n), 3);
    std::copy(picked.x.begin(), picked.x.end(), points.col(0).data());
    std::copy(picked.y.begin(), picked.y.end(), points.col(1).data());
    std::copy(picked.z.begin(), picked.z.end(), points.col(2).data());
    if (!cloud.is_organized() || n == 0) return PointCloud(std::move(points));
    const std::int64_t w = cloud.width();
    // Rows and columns of the points, in pixel order (ascending indices, so
    // ascending pixels: the row advances without a division).
    std::vector<std::int32_t> rows(n), cols(n);
    int row0 = std::numeric_limits<int>::max(), row1 = -1, col0 = row0, col1 = -1;
    int row = 0;
    std::int64_t row_start = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const std::int64_t p = cloud.source_index(indices[k]);
        while (p >= row_start + w) {
            ++row;
            row_start += w;
        }
        rows[k] = row;
        cols[k] = std::int32_t(p - row_start);
        row0 = std::min(row0, row), row1 = std::max(row1, row);
        col0 = std::min(col0, cols[k]), col1 = std::max(col1, cols[k]);
    }
    const int cw = col1 - col0 + 1, ch = row1 - row0 + 1;
    std::vector<std::int32_t> pixel_to_point(std::size_t(cw) * std::size_t(ch), -1);
    std::vector<std::uint32_t> pixels(n);
    for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t q = std::uint32_t(rows[k] - row0) * std::uint32_t(cw) + std::uint32_t(cols[k] - col0);
        pixels[k] = q;
        pixel_to_point[q] = std::int32_t(k);
    }
    return shapesac::detail::OrganizedCloudAssembly::adopt(cw, ch, std::move(points), std::move(pixels), std::move(pixel_to_point));
}

/// Step 4: the points t < z < T above the outline (`r`, `t`: the table
/// frame from the sensor's; the band t grows with the depth noise). One pass
/// over the frame, four points a step: the height test first (most points
/// leave there: table, floor, walls below T), then for a step with a point
/// in the band the outline's box, and the outline itself for the points left.
inline PickedPoints pick_object_points(const PointCloud& cloud, const Eigen::Matrix3f& r, const Eigen::Vector3f& t,
                                       const ConvexRegion& on_table, const TabletopObjectsOptions& options) {
    const auto& P = cloud.points();
    const float* X = P.col(0).data();
    const float* Y = P.col(1).data();
    const float* Z = P.col(2).data();
    const float ceiling = float(options.object_height_max + options.height_slack);
    const float band_floor = float(options.table_band), band_gain = float(options.band_sigmas * options.depth_noise);
    const Eigen::Vector3f hz = r.row(2).transpose(), hx = r.row(0).transpose(), hy = r.row(1).transpose();
    tabletop::PickedPoints picked;
    const std::size_t n = std::size_t(cloud.size());
    std::size_t k = 0;
    // The kernel and the scalar tail do the same operations in the same order.
    const ConvexRegion::Box box = on_table.box();
    const kernels::HeightBand band{hx.x(), hx.y(), hx.z(), t.x(), hy.x(), hy.y(), hy.z(), t.y(), hz.x(), hz.y(), hz.z(), t.z(),
                                   ceiling, band_floor, band_gain, box.lo_x, box.hi_x, box.lo_y, box.hi_y};
    k = kernels::for_each_in_band4(X, Y, Z, n, band, [&](std::size_t i, float tx, float ty) {
        if (on_table.contains_within_box(tx, ty)) picked.push(Index(i), X[i], Y[i], Z[i]);
    });
    for (; k < n; ++k) {
        const float x = X[k], y = Y[k], z = Z[k];
        const float height = hz.x() * x + hz.y() * y + hz.z() * z + t.z();
        if (!((height < ceiling) & (height > band_floor) & (height > band_gain * z * z))) continue;
        const float tx = hx.x() * x + hx.y() * y + hx.z() * z + t.x(), ty = hy.x() * x + hy.y() * y + hy.z() * z + t.y();
        if (on_table.contains(tx, ty)) picked.push(Index(k), x, y, z);
    }
    return picked;
}

}  // namespace shapesac::pipelines::tabletop
