// shapesac/region/simplified_plane_detector.hpp — the simplified plane detector (SPD), paper 001 §III-A.
//
// At a reference point P three vectors v1, v2, v3 to neighbouring points are
// coplanar when the volume V = |v1 v2 v3| vanishes (Eq. 1); their plane's
// normal is the cross product (Eq. 2) and its Hough parameters (rho, theta,
// phi) follow (Eq. 3). No voting and no iteration: one determinant and one
// cross product per point.
//
// What we add to the paper, and why:
//  * Scale-aware coplanarity: V / (|v1| |v2| |v3|), a sine-like number in
//    [0, 1] that is the same for millimetre and metre stencils (an absolute
//    epsilon on V would reject small objects; docs/papers.md, "Coplanarity
//    without a scale (Eq. 1)").
//  * Eq. 2 says n = v1 x v2 ~ v2 x v3 ~ v3 x v1. We require the three cross
//    products to point the same way (the vectors then surround P: P lies
//    inside the triangle of the three neighbours) and use their sum, which is
//    (p2 - p1) x (p3 - p1), the least noisy of the four. A stencil that does
//    not surround P can look coplanar across a crease (two parallel lines on
//    two faces), one that surrounds P cannot.
//  * Orientation and angles: one convention inside (docs/papers.md, "Normal
//    angles: papers 001 and 002 differ"), the
//    Hough helper's n = (cos th sin ph, sin th sin ph, cos ph) with rho =
//    n . p >= 0; paper 001's elevation psi = asin(n_z) is converted at the
//    edge (hough::to_elevation).
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/hough/plane_parameters.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/region/detail/spd_row_kernel.hpp>
#include <shapesac/region/pixel_grid.hpp>
#include <shapesac/spatial/kd_tree.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::region {

struct SpdOptions {
    /// Grid stencil radius in pixels: the three vectors reach this far (1 = the
    /// immediate neighbours; larger steps average sensor noise, widen the band
    /// left to the boundary completion at creases).
    int step_px = 2;
    /// Eq. 1's "V ~ 0": the largest normalised volume |V| / (|v1||v2||v3|)
    /// (about the sine of the out-of-plane angle of one vector).
    double max_volume = 0.05;
    /// Every barycentric weight of P in the neighbours' triangle is at least
    /// this: the three vectors surround P with some margin.
    double min_barycentric = 0.02;
    /// Unorganized clouds: triplets are drawn from this many nearest neighbours.
    Index neighbours = 10;
    /// Organized frames: SPD on points averaged over a (2 r + 1)^2 window (0:
    /// off, the paper's SPD on raw points). Paper 001's SR-3000 smoothed its
    /// output on the sensor; raw ToF noise (about 1 cm) is larger than the
    /// stencil's vectors. Only neighbours within `smoothing_depth_jump` of the
    /// centre's depth (relative) are averaged, so occluding edges stay sharp.
    int smoothing_px = 0;
    double smoothing_depth_jump = 0.03;

    void validate() const {
        if (step_px < 1 || step_px > 64) shapesac::detail::require(false, "SpdOptions::step_px", "in [1, 64]", step_px);
        if (!(max_volume > 0.0 && max_volume < 1.0))
            shapesac::detail::require(false, "SpdOptions::max_volume", "in (0, 1)", max_volume);
        if (!(min_barycentric >= 0.0 && min_barycentric < 1.0 / 3.0))
            shapesac::detail::require(false, "SpdOptions::min_barycentric", "in [0, 1/3)", min_barycentric);
        if (neighbours < 3 || neighbours > 64) shapesac::detail::require(false, "SpdOptions::neighbours", "in [3, 64]", neighbours);
        if (smoothing_px < 0 || smoothing_px > 16) shapesac::detail::require(false, "SpdOptions::smoothing_px", "in [0, 16]", smoothing_px);
        if (!(smoothing_depth_jump > 0.0) || !std::isfinite(smoothing_depth_jump))
            shapesac::detail::require(false, "SpdOptions::smoothing_depth_jump", "finite and > 0", smoothing_depth_jump);
    }
};

/// The plane SPD found at a reference point: n . x = rho with rho >= 0.
struct SpdPlane {
    Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  ///< unit, oriented away from the origin
    float rho = 0.f;                                     ///< metres, >= 0
    double volume = 0.0;                                 ///< normalised |V| of Eq. 1

    /// Paper 002's (rho, theta, phi), the library's convention.
    hough::SphericalPlane spherical() const {
        const auto [theta, phi] = hough::angles_from_normal(normal.cast<double>());
        return {double(rho), theta, phi};
    }
    /// Paper 001, Eq. 3: (rho, theta, psi = asin n_z).
    hough::ElevationPlane paper001() const { return hough::to_elevation(spherical()); }
    Plane<float> plane() const { return Plane<float>::from_raw(normal, -rho); }
};

/// Eq. 1: the volume of the parallelepiped spanned by v1, v2, v3 (signed).
inline double spd_volume(const Eigen::Vector3d& v1, const Eigen::Vector3d& v2, const Eigen::Vector3d& v3) noexcept {
    return v1.dot(v2.cross(v3));
}

/// Eq. 1, scale-free: |V| / (|v1| |v2| |v3|) in [0, 1]; 1 for a degenerate (zero) vector.
inline double spd_normalised_volume(const Eigen::Vector3d& v1, const Eigen::Vector3d& v2, const Eigen::Vector3d& v3) noexcept {
    const double scale = v1.norm() * v2.norm() * v3.norm();
    if (!(scale > 0.0) || !std::isfinite(scale)) return 1.0;
    return std::abs(spd_volume(v1, v2, v3)) / scale;
}

/// Eqs. 1-3 at reference point `p` with vectors v_i = q_i - p. Nothing when
/// the vectors are not coplanar, do not surround p, or are degenerate.
/// (Templated on the scalar: the grid path runs in float, whose relative
/// error, 1e-7, is far below any useful max_volume.)
template <class T>
inline std::optional<SpdPlane> spd_from_vectors(const Eigen::Matrix<T, 3, 1>& p, const Eigen::Matrix<T, 3, 1>& v1,
                                         const Eigen::Matrix<T, 3, 1>& v2, const Eigen::Matrix<T, 3, 1>& v3, const SpdOptions& options = {}) {
    using V = Eigen::Matrix<T, 3, 1>;
    // Eq. 2: the three cross products; their sum is twice the triangle's area vector.
    const V c1 = v1.cross(v2), c2 = v2.cross(v3), c3 = v3.cross(v1);
    // Eq. 1 without square roots: V^2 <= max^2 |v1|^2 |v2|^2 |v3|^2, with V = v1 . (v2 x v3).
    const T n1 = v1.squaredNorm(), n2 = v2.squaredNorm(), n3 = v3.squaredNorm();
    const T volume = v1.dot(c2), scale2 = n1 * n2 * n3;
    const T max_volume = T(options.max_volume);
    if (!(volume * volume <= max_volume * max_volume * scale2) || !(scale2 > T(0))) return std::nullopt;
    const V sum = c1 + c2 + c3;
    const T sum2 = sum.squaredNorm();
    const T longest2 = std::max({n1, n2, n3});
    if (!(sum2 > T(1e-12) * longest2 * longest2) || !std::isfinite(sum2)) return std::nullopt;  // collinear or coincident
    // c_i . sum / |sum|^2 are P's barycentric weights: all >= margin <=> the vectors surround P.
    const T floor = T(options.min_barycentric) * sum2;
    if (!(c1.dot(sum) >= floor && c2.dot(sum) >= floor && c3.dot(sum) >= floor)) return std::nullopt;
    const T inv = T(1) / std::sqrt(sum2);
    V n = sum * inv;
    T rho = n.dot(p);  // Eq. 3's rho = x cos th cos ph + y sin th cos ph + z sin ph = n . p
    if (rho < T(0)) {
        n = -n;
        rho = -rho;
    }
    SpdPlane out;
    out.normal = n.template cast<float>();
    out.rho = float(rho);
    out.volume = double(std::abs(volume)) / std::sqrt(double(scale2));
    return out;
}

inline std::optional<SpdPlane> spd_from_vectors(const Eigen::Vector3d& p, const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                                                const Eigen::Vector3d& v3, const SpdOptions& options = {}) {
    return spd_from_vectors<double>(p, v1, v2, v3, options);
}

/// The SPD result at every point of a cloud: (n_x, n_y, n_z, rho) packed per
/// point, so region growing reads one 16-byte record per candidate.
struct SpdField {
    std::vector<std::array<float, 4>> planes;  ///< (n_x, n_y, n_z, rho); zero where invalid
    std::vector<std::uint8_t> valid;           ///< 1 where SPD found a plane (Eq. 1 held)

    Index size() const noexcept { return Index(valid.size()); }
    Eigen::Vector3f normal(Index i) const { return {planes[i][0], planes[i][1], planes[i][2]}; }
    float rho(Index i) const { return planes[i][3]; }
    std::size_t valid_count() const noexcept {
        std::size_t c = 0;
        for (auto v : valid) c += v;
        return c;
    }
    void resize(Index n) {
        planes.assign(n, {0.f, 0.f, 0.f, 0.f});
        valid.assign(n, 0);
    }
    void set(Index i, const SpdPlane& s) {
        planes[i] = {s.normal.x(), s.normal.y(), s.normal.z(), s.rho};
        valid[i] = 1;
    }
    void clear(Index i) {
        planes[i] = {0.f, 0.f, 0.f, 0.f};
        valid[i] = 0;
    }
};

namespace detail {

/// The grid stencil: three pixel offsets (row, col) at about 0, 120 and 240
/// degrees, and its rotations by 90 degrees (tried in turn at image borders
/// and invalid pixels).
inline std::array<std::array<std::array<int, 2>, 3>, 4> spd_stencils(int step) {
    const int dr = std::max(1, int(std::lround(0.8660254037844386 * step)));
    const int dc = std::max(1, int(std::lround(0.5 * step)));
    std::array<std::array<int, 2>, 3> base{{{0, step}, {dr, -dc}, {-dr, -dc}}};
    std::array<std::array<std::array<int, 2>, 3>, 4> all{};
    for (int r = 0; r < 4; ++r) {
        all[std::size_t(r)] = base;
        for (auto& o : base) o = {o[1], -o[0]};  // rotate by 90 degrees
    }
    return all;
}

inline Eigen::Vector3d point_d(const PointMatrix& p, Index i) { return {double(p(i, 0)), double(p(i, 1)), double(p(i, 2))}; }
inline Eigen::Vector3f point_f(const PointMatrix& p, Index i) { return {p(i, 0), p(i, 1), p(i, 2)}; }

}  // namespace detail

/// SPD at one pixel of an organized frame (nothing where the pixel is invalid
/// or no stencil is coplanar).
namespace detail {
using SpdStencils = std::array<std::array<std::array<int, 2>, 3>, 4>;
inline std::optional<SpdPlane> spd_at_pixel(const PointMatrix& pts, const PixelGrid& grid, int row, int col, const SpdOptions& options,
                                            const SpdStencils& stencils, std::size_t first_stencil = 0) {
    const std::int32_t c = grid.at(row, col);
    if (c < 0) return std::nullopt;
    const Eigen::Vector3f p = detail::point_f(pts, Index(c));
    const bool inside = grid.interior(row, col, options.step_px);
    const auto w = std::ptrdiff_t(grid.width());
    const auto pixel = std::ptrdiff_t(row) * w + col;
    for (std::size_t r = first_stencil; r < stencils.size(); ++r) {
        const auto& stencil = stencils[r];
        std::array<std::int32_t, 3> q{};
        bool ok = true;
        for (std::size_t k = 0; k < 3 && ok; ++k) {
            q[k] = inside ? grid.at_unchecked(std::size_t(pixel + stencil[k][0] * w + stencil[k][1]))
                          : grid.at(row + stencil[k][0], col + stencil[k][1]);
            ok = q[k] >= 0;
        }
        if (!ok) continue;
        auto s = spd_from_vectors<float>(p, detail::point_f(pts, Index(q[0])) - p, detail::point_f(pts, Index(q[1])) - p,
                                         detail::point_f(pts, Index(q[2])) - p, options);
        if (s) return s;
    }
    return std::nullopt;
}
}  // namespace detail

inline std::optional<SpdPlane> spd_at_pixel(const PointCloud& cloud, const PixelGrid& grid, int row, int col,
                                            const SpdOptions& options = {}) {
    options.validate();
    if (grid.points() != cloud.size()) shapesac::detail::throw_invalid("spd_at_pixel: the pixel grid belongs to another cloud");
    return detail::spd_at_pixel(cloud.points(), grid, row, col, options, detail::spd_stencils(options.step_px));
}

/// The edge-aware window mean of SpdOptions::smoothing_px (same points, same pixels).
inline PointMatrix smoothed_points(const PointCloud& cloud, const PixelGrid& grid, int radius, double depth_jump) {
    const auto& pts = cloud.points();
    PointMatrix out(pts.rows(), 3);
    // The window's pixel offsets, row by row: away from the borders every
    // neighbour is one unchecked lookup (same neighbours, same summation order).
    const auto w = std::ptrdiff_t(grid.width());
    std::vector<std::ptrdiff_t> window;
    for (int dr = -radius; dr <= radius; ++dr)
        for (int dc = -radius; dc <= radius; ++dc) window.push_back(dr * w + dc);
    for (Index i = 0; i < cloud.size(); ++i) {
        const int row = grid.row_of(i), col = grid.col_of(i);
        const double z = pts(i, 2), limit = depth_jump * std::abs(z);
        double sx = 0, sy = 0, sz = 0;
        int n = 0;
        const auto add = [&](std::int32_t j) {
            if (j < 0 || std::abs(double(pts(j, 2)) - z) > limit) return;
            sx += pts(j, 0);
            sy += pts(j, 1);
            sz += pts(j, 2);
            ++n;
        };
        if (grid.interior(row, col, radius)) {
            const auto pixel = std::ptrdiff_t(grid.pixel_of(i));
            for (const std::ptrdiff_t o : window) add(grid.at_unchecked(std::size_t(pixel + o)));
        } else {
            for (int dr = -radius; dr <= radius; ++dr)
                for (int dc = -radius; dc <= radius; ++dc) add(grid.at(row + dr, col + dc));
        }
        out.row(i) << float(sx / n), float(sy / n), float(sz / n);  // n >= 1: the centre itself
    }
    return out;
}

namespace detail {

/// Dense coordinate images of the frame's points. A frame with a point at
/// every pixel, in pixel order, already is one (its x, y and z columns);
/// otherwise the points are scattered into NaN images, padded so that a
/// chunk's reads past the last interior pixel stay inside the buffer (they
/// read NaN, and are ignored).
inline void dense_xyz_images(const PointMatrix& pts, const PixelGrid& grid, int m, DenseXyz& img) {
    const int w = grid.width();
    if (grid.dense()) {
        // Reads past a column's end fall in the next column (ignored values);
        // past the z column's end they would leave the matrix: such chunks
        // run on a padded copy of their window (spd_chunk_on_copy).
        img.x = pts.col(0).data();
        img.y = pts.col(1).data();
        img.z = pts.col(2).data();
        img.readable = grid.pixels();
        return;
    }
    const std::size_t pad = std::size_t(kSpdChunk) + std::size_t(m) * std::size_t(w) + std::size_t(m) + 1;
    const std::size_t size = grid.pixels() + pad;
    img.storage.assign(3 * size, std::numeric_limits<float>::quiet_NaN());
    float* x = img.storage.data();
    float* y = x + size;
    float* z = y + size;
    for (Index i = 0; i < Index(pts.rows()); ++i) {
        const std::uint32_t px = grid.pixel_of(i);
        x[px] = pts(i, 0);
        y[px] = pts(i, 1);
        z[px] = pts(i, 2);
    }
    img.x = x;
    img.y = y;
    img.z = z;
    img.readable = size;
}

/// spd_chunk for a chunk starting at pixel `first` whose reads, from
/// first + lowest to first + kSpdChunk + reach, would pass the images' end:
/// on a NaN-padded copy of that window (`tail`).
inline void spd_chunk_on_copy(const DenseXyz& img, std::size_t pixels, std::ptrdiff_t first, int count, const std::ptrdiff_t (&offsets)[3],
                              std::ptrdiff_t lowest, std::ptrdiff_t reach, float max_volume, float min_barycentric, DenseXyz& tail,
                              SpdChunkOut& chunk) {
    const std::ptrdiff_t lo = first + lowest, hi = first + kSpdChunk + reach;
    tail.storage.assign(3 * std::size_t(hi - lo), std::numeric_limits<float>::quiet_NaN());
    float* x = tail.storage.data();
    float* y = x + (hi - lo);
    float* z = y + (hi - lo);
    for (std::ptrdiff_t k = lo; k < std::min(hi, std::ptrdiff_t(pixels)); ++k) {
        x[k - lo] = img.x[k];
        y[k - lo] = img.y[k];
        z[k - lo] = img.z[k];
    }
    tail.x = x;
    tail.y = y;
    tail.z = z;
    tail.readable = std::size_t(hi - lo);
    spd_chunk(tail, -lowest, count, offsets, max_volume, min_barycentric, chunk);
}

/// A chunk's records (pixels col0 .. col0 + count - 1 of `row`) into `field`;
/// a pixel whose first stencil failed goes to scalar(i, row, col, 1), which
/// tries the rotated stencils.
template <class Scalar>
void store_spd_chunk(const PixelGrid& grid, const SpdChunkOut& chunk, std::ptrdiff_t row_start, int row, int col0, int count, SpdField& field,
                     const Scalar& scalar) {
    const auto first = std::size_t(row_start + col0);
    const std::int32_t i0 = grid.at_unchecked(first);
    // Points in pixel order: every pixel of the chunk holds a point
    // exactly when the last one is count - 1 points after the first;
    // the records are then consecutive and written as one block.
    if (grid.ascending() && i0 >= 0 && grid.at_unchecked(first + std::size_t(count - 1)) == i0 + count - 1) {
        std::array<float, 4>* planes = field.planes.data() + i0;
        std::uint8_t* valid = field.valid.data() + i0;
        bool all_ok = true;
        for (int t = 0; t < count; ++t) {
            const bool ok = chunk.ok(t);
            all_ok &= ok;
            // A failed pixel keeps the zero record (its values may be NaN).
            planes[t] = {ok ? chunk.nx(t) : 0.f, ok ? chunk.ny(t) : 0.f, ok ? chunk.nz(t) : 0.f, ok ? chunk.rho(t) : 0.f};
            valid[t] = std::uint8_t(ok);
        }
        if (all_ok) return;
        for (int t = 0; t < count; ++t)
            if (!chunk.ok(t)) scalar(Index(i0 + t), row, col0 + t, 1);  // the rotated stencils
        return;
    }
    for (int t = 0; t < count; ++t) {
        const std::int32_t i = grid.at_unchecked(std::size_t(row_start + col0 + t));
        if (i < 0) continue;
        if (chunk.ok(t)) {
            field.planes[std::size_t(i)] = {chunk.nx(t), chunk.ny(t), chunk.nz(t), chunk.rho(t)};
            field.valid[std::size_t(i)] = 1;
        } else {
            scalar(Index(i), row, col0 + t, 1);  // the first stencil just failed: the rotated ones
        }
    }
}

/// SPD at every point of an organized frame: interior pixels a chunk at a
/// time through the vectorised first stencil (detail/spd_row_kernel.hpp),
/// the rest — border pixels and pixels whose first stencil fails — through
/// spd_at_pixel, which tries every stencil in turn. Same field as calling
/// spd_at_pixel at every point.
inline void spd_field_on_grid(const PointMatrix& pts, const PixelGrid& grid, const SpdOptions& options, const SpdStencils& stencils,
                              SpdField& field) {
    const int w = grid.width(), h = grid.height(), m = options.step_px;
    // Every point's record is written exactly once (the zero record where no
    // stencil is coplanar), so `field` may hold a previous frame's values.
    const auto scalar = [&](Index i, int row, int col, std::size_t first_stencil = 0) {
        if (auto s = spd_at_pixel(pts, grid, row, col, options, stencils, first_stencil))
            field.set(i, *s);
        else
            field.clear(i);
    };
    const auto scalar_pixel = [&](std::ptrdiff_t row_start, int row, int col) {
        const std::int32_t i = grid.at_unchecked(std::size_t(row_start + col));
        if (i >= 0) scalar(Index(i), row, col);
    };
    if (w <= 2 * m || h <= 2 * m) {  // no interior: every pixel is a border pixel
        for (Index i = 0; i < Index(pts.rows()); ++i) scalar(i, grid.row_of(i), grid.col_of(i));
        return;
    }
    DenseXyz img;
    dense_xyz_images(pts, grid, m, img);
    std::ptrdiff_t offsets[3];
    std::ptrdiff_t reach = 0, lowest = 0;  // the farthest reads after and before a chunk's pixels
    for (std::size_t k = 0; k < 3; ++k) {
        offsets[k] = std::ptrdiff_t(stencils[0][k][0]) * w + stencils[0][k][1];
        reach = std::max(reach, offsets[k]);
        lowest = std::min(lowest, offsets[k]);
    }
    DenseXyz tail;  // a chunk's window near the end of unpadded images
    const float max_volume = float(options.max_volume), min_barycentric = float(options.min_barycentric);
    SpdChunkOut chunk;
    for (int row = 0; row < h; ++row) {
        const bool interior_row = row >= m && row < h - m;
        const std::ptrdiff_t row_start = std::ptrdiff_t(row) * w;
        if (!interior_row) {
            for (int col = 0; col < w; ++col) scalar_pixel(row_start, row, col);
            continue;
        }
        for (int col = 0; col < m; ++col) scalar_pixel(row_start, row, col);
        for (int col0 = m; col0 < w - m; col0 += kSpdChunk) {
            const int count = std::min(kSpdChunk, w - m - col0);
            if (std::size_t(row_start + col0 + kSpdChunk + reach) <= img.readable)
                spd_chunk(img, row_start + col0, count, offsets, max_volume, min_barycentric, chunk);
            else
                spd_chunk_on_copy(img, grid.pixels(), row_start + col0, count, offsets, lowest, reach, max_volume, min_barycentric, tail, chunk);
            store_spd_chunk(grid, chunk, row_start, row, col0, count, field, scalar);
        }
        for (int col = w - m; col < w; ++col) scalar_pixel(row_start, row, col);
    }
}

}  // namespace detail

/// SPD at every point of an organized frame over the pixel grid, into
/// `field`, whose storage is reused (a frame loop keeps one field: no
/// allocation and no clearing pass per frame).
inline void spd_field(const PointCloud& cloud, const PixelGrid& grid, const SpdOptions& options, SpdField& field) {
    options.validate();
    if (cloud.empty()) shapesac::detail::throw_invalid("spd_field: the cloud is empty");
    if (grid.points() != cloud.size()) shapesac::detail::throw_invalid("spd_field: the pixel grid belongs to another cloud");
    // Resized, not cleared: spd_field_on_grid writes every record.
    field.planes.resize(std::size_t(cloud.size()));
    field.valid.resize(std::size_t(cloud.size()));
    const auto stencils = detail::spd_stencils(options.step_px);
    if (options.smoothing_px > 0) {
        // The same frame with smoothed coordinates: point i stays point i, so
        // the grid's maps hold whatever the cloud's point order is.
        const PointMatrix smooth = smoothed_points(cloud, grid, options.smoothing_px, options.smoothing_depth_jump);
        detail::spd_field_on_grid(smooth, grid, options, stencils, field);
        return;
    }
    detail::spd_field_on_grid(cloud.points(), grid, options, stencils, field);
}

/// SPD at every point of an organized frame over the pixel grid.
inline SpdField spd_field(const PointCloud& cloud, const PixelGrid& grid, const SpdOptions& options = {}) {
    SpdField field;
    spd_field(cloud, grid, options, field);
    return field;
}

/// SPD at every point of an unorganized cloud: the first triplet (in order of
/// neighbour distance) of the k nearest neighbours that surrounds the point and
/// is coplanar. `tree` must index `cloud`.
inline SpdField spd_field(const PointCloud& cloud, const spatial::KdTree& tree, const SpdOptions& options = {}) {
    options.validate();
    if (cloud.empty()) shapesac::detail::throw_invalid("spd_field: the cloud is empty");
    if (tree.size() != cloud.size()) shapesac::detail::throw_invalid("spd_field: the kd-tree indexes another cloud");
    SpdField field;
    field.resize(cloud.size());
    const auto& pts = cloud.points();
    spatial::Neighbours nb;
    std::vector<Eigen::Vector3d> v;
    for (Index i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d p = detail::point_d(pts, i);
        tree.knn(cloud.point(i), options.neighbours + 1, nb);
        v.clear();
        for (std::size_t k = 0; k < nb.size(); ++k)
            if (nb.indices[k] != i && nb.squared_distances[k] > 0.f) v.push_back(detail::point_d(pts, nb.indices[k]) - p);
        const std::size_t m = v.size();
        bool done = false;
        for (std::size_t a = 0; a < m && !done; ++a)
            for (std::size_t b = a + 1; b < m && !done; ++b)
                for (std::size_t c = b + 1; c < m && !done; ++c)
                    if (auto s = spd_from_vectors<double>(p, v[a], v[b], v[c], options)) {
                        field.set(i, *s);
                        done = true;
                    }
    }
    return field;
}

}  // namespace shapesac::region
