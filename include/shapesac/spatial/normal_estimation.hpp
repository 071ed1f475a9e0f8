// shapesac/spatial/normal_estimation.hpp — surface normals.
//
// Two estimators:
//  * k-nearest PCA (any cloud): the normal is the eigenvector of the smallest
//    eigenvalue of the neighbourhood covariance, curvature is
//    lambda0 / (lambda0 + lambda1 + lambda2) (the "surface variation" PCL calls
//    curvature). Neighbourhoods with fewer than 3 points or whose points are
//    (numerically) collinear or coincident get a NaN normal and curvature.
//  * organized depth frames: the "average 3-D gradient" scheme. The frame is
//    box-smoothed (separable running sums, O(1) per pixel whatever the window),
//    and the normal is the cross product of the smoothed horizontal and
//    vertical differences at +-half_window pixels. Pixels whose differences
//    straddle a depth jump (|dz| > max_depth_change_factor * z * pixels) get a
//    NaN normal. Paper 000 cites this family ([14]: normals from the up, down,
//    left and right neighbours) as the fast way to planes in depth images.
// Both orient normals toward a viewpoint (the sensor origin by default):
// n . (viewpoint - p) >= 0.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/kernels/exact_sqrt.hpp>
#include <shapesac/spatial/kd_tree.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#if defined(__GNUC__) || defined(__clang__)
#define SHAPESAC_RESTRICT __restrict
#define SHAPESAC_NOINLINE __attribute__((noinline))
#elif defined(_MSC_VER)
#define SHAPESAC_RESTRICT __restrict
#define SHAPESAC_NOINLINE __declspec(noinline)
#else
#define SHAPESAC_RESTRICT
#define SHAPESAC_NOINLINE
#endif

namespace shapesac::spatial {

struct NormalEstimate {
    PointMatrix normals;       ///< one row per point; NaN where the neighbourhood is degenerate
    Eigen::VectorXf curvature; ///< surface variation in [0, 1/3]; NaN where degenerate (empty for organized)
};

struct KnnNormalOptions {
    Index k = 16;  ///< neighbours including the point itself
    /// Normals are flipped to face this point; nullopt leaves the PCA sign.
    std::optional<Eigen::Vector3f> viewpoint = Eigen::Vector3f::Zero();
};

struct OrganizedNormalOptions {
    int half_window = 4;                  ///< gradient taken between pixels +-half_window apart
    int smoothing_radius = 2;             ///< box-smoothing radius in pixels (0: none)
    float max_depth_change_factor = 0.02f;///< allowed |dz| per pixel step, relative to depth
    Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();
};

/// Flips each finite normal so that it faces the viewpoint.
inline void orient_toward_viewpoint(const PointCloud& cloud, PointMatrix& normals, const Eigen::Vector3f& viewpoint) {
    if (normals.rows() != Eigen::Index(cloud.size()))
        shapesac::detail::throw_invalid("orient_toward_viewpoint: " + std::to_string(normals.rows()) + " normals for " +
                                        std::to_string(cloud.size()) + " points");
    if (!viewpoint.allFinite()) shapesac::detail::throw_invalid("orient_toward_viewpoint: viewpoint must be finite");
    const auto& P = cloud.points();
    for (Eigen::Index i = 0; i < normals.rows(); ++i) {
        const float dot = normals(i, 0) * (viewpoint.x() - P(i, 0)) + normals(i, 1) * (viewpoint.y() - P(i, 1)) +
                          normals(i, 2) * (viewpoint.z() - P(i, 2));
        if (dot < 0.f) normals.row(i) = -normals.row(i);
    }
}

namespace detail {

/// PCA normal of the points `idx`; false when degenerate.
inline bool pca_normal(const PointMatrix& P, const std::vector<Index>& idx, Eigen::Vector3f& normal, float& curvature) {
    const std::size_t m = idx.size();
    if (m < 3) return false;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (Index i : idx) mean += P.row(i).transpose().cast<double>();
    mean /= double(m);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (Index i : idx) {
        const Eigen::Vector3d d = P.row(i).transpose().cast<double>() - mean;
        cov.noalias() += d * d.transpose();
    }
    cov /= double(m);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov);
    const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);  // ascending
    // Coincident or collinear neighbourhoods: the smallest eigenvector is arbitrary.
    if (!(lambda[2] > 0.0) || lambda[1] <= 1e-8 * lambda[2]) return false;
    normal = eig.eigenvectors().col(0).cast<float>().normalized();
    curvature = float(lambda[0] / lambda.sum());
    return normal.allFinite();
}

}  // namespace detail

/// k-nearest PCA normals with a tree built over the same cloud.
inline NormalEstimate estimate_normals(const PointCloud& cloud, const KdTree& tree, const KnnNormalOptions& options = {}) {
    if (cloud.empty()) shapesac::detail::throw_invalid("estimate_normals: the cloud is empty");
    if (options.k < 3) shapesac::detail::require(false, "k", ">= 3 (a plane needs three points)", options.k);
    if (tree.size() != cloud.size())
        shapesac::detail::throw_invalid("estimate_normals: the kd-tree indexes " + std::to_string(tree.size()) +
                                        " points but the cloud has " + std::to_string(cloud.size()));
    if (options.viewpoint && !options.viewpoint->allFinite())
        shapesac::detail::throw_invalid("estimate_normals: viewpoint must be finite");
    constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
    const Index n = cloud.size();
    NormalEstimate out;
    out.normals.resize(n, 3);
    out.curvature.resize(n);
    Neighbours nb;
    const auto& P = cloud.points();
    for (Index i = 0; i < n; ++i) {
        tree.knn(cloud.point(i), options.k, nb);
        Eigen::Vector3f nrm;
        float curv;
        if (detail::pca_normal(P, nb.indices, nrm, curv)) {
            if (options.viewpoint && nrm.dot(*options.viewpoint - cloud.point(i)) < 0.f) nrm = -nrm;
            out.normals.row(i) = nrm.transpose();
            out.curvature[i] = curv;
        } else {
            out.normals.row(i).setConstant(kNaN);
            out.curvature[i] = kNaN;
        }
    }
    return out;
}

/// k-nearest PCA normals (builds the kd-tree).
inline NormalEstimate estimate_normals(const PointCloud& cloud, const KnnNormalOptions& options = {}) {
    if (cloud.empty()) shapesac::detail::throw_invalid("estimate_normals: the cloud is empty");
    const KdTree tree(cloud);
    return estimate_normals(cloud, tree, options);
}

/// Fast normals of organized frames (see the file comment). Keeps its image
/// buffers between calls: a pipeline that estimates normals every frame
/// allocates only the output.
class OrganizedNormalEstimator {
public:
    explicit OrganizedNormalEstimator(const OrganizedNormalOptions& options = {}) : options_(options) { check(options); }

    const OrganizedNormalOptions& options() const noexcept { return options_; }

    /// New options for the next compute() (the buffers are kept).
    void set_options(const OrganizedNormalOptions& options) {
        check(options);
        options_ = options;
    }

    static void check(const OrganizedNormalOptions& options) {
        using shapesac::detail::require;
        require(options.half_window >= 1 && options.half_window <= 64, "half_window", "in [1, 64]", options.half_window);
        require(options.smoothing_radius >= 0 && options.smoothing_radius <= 64, "smoothing_radius", "in [0, 64]",
                options.smoothing_radius);
        require(options.max_depth_change_factor > 0.f && std::isfinite(options.max_depth_change_factor), "max_depth_change_factor",
                "> 0 and finite", options.max_depth_change_factor);
        if (!options.viewpoint.allFinite()) shapesac::detail::throw_invalid("estimate_normals_organized: viewpoint must be finite");
    }

    /// One row per point of the cloud, NaN where invalid.
    PointMatrix compute(const PointCloud& cloud) {
        PointMatrix out;
        compute(cloud, out);
        return out;
    }

    void compute(const PointCloud& cloud, PointMatrix& normals) {
        if (cloud.empty()) shapesac::detail::throw_invalid("estimate_normals_organized: the cloud is empty");
        if (!cloud.is_organized()) shapesac::detail::throw_invalid("estimate_normals_organized: the cloud is not organized");
        const int W = cloud.width(), H = cloud.height();
        const std::size_t npix = std::size_t(W) * std::size_t(H);
        const Index n = cloud.size();
        const auto& P = cloud.points();
        const float* PX = P.data();
        const float* PY = PX + P.rows();
        const float* PZ = PY + P.rows();

        // Raw images x, y, z, valid (0 where invalid), then box means.
        raw_.assign(4 * npix, 0.f);
        float* rx = raw_.data();
        float* ry = rx + npix;
        float* rz = ry + npix;
        float* rv = rz + npix;
        pixel_of_.resize(n);
        bool pixel_order = true;  // PointCloud::organized stores points by ascending pixel
        for (Index i = 0; i < n; ++i) {
            const std::size_t p = std::size_t(cloud.source_index(i));
            pixel_of_[i] = std::uint32_t(p);
            pixel_order = pixel_order && (i == 0 || pixel_of_[i - 1] < p);
            rx[p] = PX[i];
            ry[p] = PY[i];
            rz[p] = PZ[i];
            rv[p] = 1.f;
        }
        normals.resize(n, 3);
        float* NX = normals.data();
        float* NY = NX + n;
        float* NZ = NY + n;
        box_means(W, H);
        const float* mx = box_.data();
        const float* my = mx + npix;
        const float* mz = my + npix;
        const float* mc = mz + npix;

        // Normals per pixel, row by row; the interior columns form a
        // branch-free loop over contiguous memory that the compiler vectorises.
        // Points in pixel order (the usual case) take their normals straight
        // from the row; otherwise a normal image is gathered at the end.
        if (!pixel_order) nimg_.resize(3 * npix);
        tmp_.resize(4 * std::size_t(W));
        float* nx = pixel_order ? nullptr : nimg_.data();
        float* ny = pixel_order ? nullptr : nx + npix;
        float* nz = pixel_order ? nullptr : ny + npix;
        Index next = 0;  // pixel order: first point not yet given a normal
        const int s = options_.half_window;
        const float f = options_.max_depth_change_factor;
        const Eigen::Vector3f vp = options_.viewpoint;
        for (int r = 0; r < H; ++r) {
            const int ru = std::max(r - s, 0), rd = std::min(r + s, H - 1);
            const std::size_t row = std::size_t(r) * W, up = std::size_t(ru) * W, down = std::size_t(rd) * W;
            const float vspan = float(rd - ru);
            const Rows rows{rx + row, ry + row, rz + row, rv + row, mx + row, my + row, mz + row, mc + row,
                            mx + up, my + up, mz + up, mc + up, mx + down, my + down, mz + down, mc + down,
                            pixel_order ? nullptr : nx + row, pixel_order ? nullptr : ny + row,
                            pixel_order ? nullptr : nz + row};
            const int c0 = std::min(s, W), c1 = std::max(c0, W - s);
            const std::size_t w = std::size_t(W);
            float* t = tmp_.data();
            for (int c = 0; c < c0; ++c) normal_kernel(rows, t, w, c, std::max(c - s, 0), std::min(c + s, W - 1), f, vspan, vp);
            normals_interior(rows, t, w, c0, c1, s, f, vspan, vp);
            for (int c = c1; c < W; ++c) normal_kernel(rows, t, w, c, std::max(c - s, 0), std::min(c + s, W - 1), f, vspan, vp);
            // 1 / |n| for the whole row (exact square roots: the same bits on
            // every CPU, kernels/exact_sqrt.hpp), then scale.
            kernels::sqrt_in_place(t + 3 * w, W);
            Eigen::Map<Eigen::ArrayXf> inv_len(t + 3 * w, W);
            inv_len = inv_len.inverse();
            if (pixel_order) {
                const std::uint32_t end = std::uint32_t(row + w);
                for (; next < n && pixel_of_[next] < end; ++next) {
                    const std::size_t c = pixel_of_[next] - row;
                    const float k = t[3 * w + c];
                    NX[next] = t[c] * k;
                    NY[next] = t[w + c] * k;
                    NZ[next] = t[2 * w + c] * k;
                }
                continue;
            }
            for (int c = 0; c < W; ++c) {
                const float k = t[3 * w + std::size_t(c)];
                rows.nx[c] = t[c] * k;
                rows.ny[c] = t[w + std::size_t(c)] * k;
                rows.nz[c] = t[2 * w + std::size_t(c)] * k;
            }
        }
        if (pixel_order) return;
        for (Index i = 0; i < n; ++i) {
            const std::size_t p = pixel_of_[i];
            NX[i] = nx[p];
            NY[i] = ny[p];
            NZ[i] = nz[p];
        }
    }

private:
    /// Row pointers of one image row r: raw, means, means at r -+ s, output.
    struct Rows {
        const float *rx, *ry, *rz, *rv;
        const float *mx, *my, *mz, *mc;
        const float *ux, *uy, *uz, *uc;
        const float *dx, *dy, *dz, *dc;
        float *nx, *ny, *nz;
    };

    // One pixel: column c, horizontal samples cl, cr (vertical samples are the
    // rows up and down). Writes the oriented, unnormalised normal (NaN when
    // invalid) and its squared length (NaN when invalid) to the row temps.
    // Branch-free (& not &&, one ?: select) and without sqrt (errno would
    // stop the vectoriser), so the interior loop below vectorises (GCC 12,
    // SSE2, checked with -fopt-info-vec).
    static inline void normal_kernel(const Rows& R, float* t, std::size_t W, int c, int cl, int cr, float f, float vspan,
                                     const Eigen::Vector3f& vp) {
        const float z = R.rz[c];
        const float lim_h = f * z * float(cr - cl), lim_v = f * z * vspan;
        const float hx = R.mx[cr] - R.mx[cl], hy = R.my[cr] - R.my[cl], hz = R.mz[cr] - R.mz[cl];
        const float vx = R.dx[c] - R.ux[c], vy = R.dy[c] - R.uy[c], vz = R.dz[c] - R.uz[c];
        const float cx = hy * vz - hz * vy, cy = hz * vx - hx * vz, cz = hx * vy - hy * vx;
        const float len2 = cx * cx + cy * cy + cz * cz;
        // & of bools, not &&: no branches. (int masks would silence clang's
        // -Wbitwise-instead-of-logical but stop GCC 12 vectorising.)
#if defined(__clang__) && defined(__has_warning)
#if __has_warning("-Wbitwise-instead-of-logical")
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wbitwise-instead-of-logical"
#define SHAPESAC_POP_BITWISE
#endif
#endif
        const bool ok = (R.rv[c] > 0.f) & (R.mc[cl] > 0.f) & (R.mc[cr] > 0.f) & (R.uc[c] > 0.f) & (R.dc[c] > 0.f) &
                        (std::abs(hz) <= lim_h) & (std::abs(vz) <= lim_v) & (std::abs(R.mz[cr] - z) <= lim_h) &
                        (std::abs(R.mz[cl] - z) <= lim_h) & (std::abs(R.dz[c] - z) <= lim_v) &
                        (std::abs(R.uz[c] - z) <= lim_v) & (len2 > 0.f) & (len2 < std::numeric_limits<float>::infinity());
#ifdef SHAPESAC_POP_BITWISE
#pragma clang diagnostic pop
#undef SHAPESAC_POP_BITWISE
#endif
        const float dot = cx * (vp.x() - R.rx[c]) + cy * (vp.y() - R.ry[c]) + cz * (vp.z() - z);
        const float sign = dot < 0.f ? -1.f : 1.f;
        constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
        t[c] = sign * cx;
        t[W + std::size_t(c)] = sign * cy;
        t[2 * W + std::size_t(c)] = sign * cz;
        t[3 * W + std::size_t(c)] = ok ? len2 : kNaN;  // NaN propagates through 1/sqrt to the normal
    }

    // Not inlined: GCC drops the restrict promise when it inlines this into
    // compute(), and then does not vectorise.
    SHAPESAC_NOINLINE static void normals_interior(const Rows R, float* SHAPESAC_RESTRICT t, std::size_t W, int c0, int c1, int s, float f, float vspan,
                                 const Eigen::Vector3f& vp) {
        for (int c = c0; c < c1; ++c) normal_kernel(R, t, W, c, c - s, c + s, f, vspan, vp);
    }

    /// Box means of raw x, y, z over (2b+1)^2 valid pixels, and the valid
    /// count: vertical running sums (vectorised across a row), then
    /// horizontal sums of 2b+1 shifted columns. Float sums are exact enough:
    /// the running error stays near eps * window sum, micrometres.
    void box_means(int W, int H) {
        const std::size_t npix = std::size_t(W) * std::size_t(H);
        const int b = options_.smoothing_radius;
        box_.resize(4 * npix);
        if (b == 0) {
            std::copy(raw_.begin(), raw_.end(), box_.begin());
            return;
        }
        row_.assign(std::size_t(W), 0.f);
        for (int ch = 0; ch < 4; ++ch) {
            const float* src = raw_.data() + std::size_t(ch) * npix;
            float* dst = box_.data() + std::size_t(ch) * npix;
            float* acc = row_.data();
            std::fill(acc, acc + W, 0.f);
            for (int r = 0; r < std::min(b, H); ++r)
                for (int c = 0; c < W; ++c) acc[c] += src[std::size_t(r) * W + c];
            for (int r = 0; r < H; ++r) {
                if (r + b < H) {
                    const float* add = src + std::size_t(r + b) * W;
                    for (int c = 0; c < W; ++c) acc[c] += add[c];
                }
                if (r - b - 1 >= 0) {
                    const float* sub = src + std::size_t(r - b - 1) * W;
                    for (int c = 0; c < W; ++c) acc[c] -= sub[c];
                }
                std::copy(acc, acc + W, dst + std::size_t(r) * W);
            }
        }
        // Horizontal: out[c] = sum of in[c - b .. c + b] (zero-padded), in
        // place through a padded copy of the row; then sums -> means.
        pad_.assign(std::size_t(W + 2 * b), 0.f);
        inv_count_.resize(std::size_t(W));
        float* cnt = box_.data() + 3 * npix;
        for (int r = 0; r < H; ++r) {
            for (int ch = 3; ch >= 0; --ch) {  // count first: the means need it
                float* line = box_.data() + std::size_t(ch) * npix + std::size_t(r) * W;
                std::copy(line, line + W, pad_.begin() + b);
                switch (b) {  // the common radii in one pass each
                    case 1: taps<1>(pad_.data(), line, W); break;
                    case 2: taps<2>(pad_.data(), line, W); break;
                    case 3: taps<3>(pad_.data(), line, W); break;
                    default: {
                        std::fill(line, line + W, 0.f);
                        for (int k = 0; k <= 2 * b; ++k)
                            for (int c = 0; c < W; ++c) line[c] += pad_[std::size_t(c + k)];
                    }
                }
                if (ch == 3) {
                    const float* cl = cnt + std::size_t(r) * W;
                    for (int c = 0; c < W; ++c) inv_count_[std::size_t(c)] = 1.f / std::max(cl[c], 1.f);
                } else {
                    for (int c = 0; c < W; ++c) line[c] *= inv_count_[std::size_t(c)];
                }
            }
        }
    }

    template <int B>
    static void taps(const float* SHAPESAC_RESTRICT q, float* SHAPESAC_RESTRICT out, int W) {
        for (int c = 0; c < W; ++c) {
            float sum = q[c];
            for (int k = 1; k <= 2 * B; ++k) sum += q[c + k];
            out[c] = sum;
        }
    }

    OrganizedNormalOptions options_;
    std::vector<float> raw_, box_, nimg_, row_, pad_, tmp_, inv_count_;
    std::vector<std::uint32_t> pixel_of_;
};

/// One-shot organized normals. The buffers belong to one estimator per
/// thread, kept between calls (fresh buffers page-fault on every call, and
/// the faults cost many times the work itself); only the returned matrix is
/// new. Keep an OrganizedNormalEstimator and compute(cloud, normals) to reuse
/// that too. The buffers are kept after frames of up to 2^21 pixels (1920 x 1080);
/// a larger frame's are freed on return.
inline PointMatrix estimate_normals_organized(const PointCloud& cloud, const OrganizedNormalOptions& options = {}) {
    thread_local OrganizedNormalEstimator estimator;
    estimator.set_options(options);
    PointMatrix normals = estimator.compute(cloud);
    constexpr std::size_t kKeptPixels = std::size_t(1) << 21;
    if (std::size_t(cloud.width()) * std::size_t(cloud.height()) > kKeptPixels) estimator = OrganizedNormalEstimator(options);
    return normals;
}

}  // namespace shapesac::spatial
