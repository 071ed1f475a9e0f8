// shapesac/pipelines/ground/ground_subcloud.hpp — paper 002 Sec. IV-B: from a
// LiDAR frame to the sub-cloud that most likely holds the ground.
//
//   filter     none | geo (|p|^2 > r_fil^2, greedy) | kdtree (radius search
//              around the origin, then the complement); geo and kdtree also
//              voxel-down-sample at d_ds
//   sub-cloud  geo: Eq. 2's height-limited sphere around p_q (Eq. 1)
//              knn: the k nearest neighbours of p_q (a kd-tree on the filtered cloud)
//
// With the geometric sub-cloud all tests are point-wise, so by default they
// run in one fused pass over the raw frame and only the survivors (a few
// thousand of ~30k points) go through the voxel grid. The k-NN sub-cloud
// depends on the density, so there the paper's order is kept.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/pipelines/ground/box_voxel_grid.hpp>
#include <shapesac/pipelines/ground/ground_options.hpp>
#include <shapesac/spatial/kd_tree.hpp>
#include <shapesac/spatial/voxel_grid.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines {

/// Reusable buffers of the pre-processing (one per stream of frames).
class GroundSubCloudBuilder {
public:
    /// The sub-cloud of `cloud` for the ground normal `prior` (unit, sensor
    /// frame, pointing away from the ground). Empty when nothing survives.
    PointCloud build(const PointCloud& cloud, const GroundNormalOptions& o, const Eigen::Vector3d& prior) {
        if (cloud.empty()) return {};
        const Eigen::Vector3f n = prior.normalized().cast<float>();
        const Eigen::Vector3f p_q = float(-o.sphere_radius) * n;  // Eq. 1 (n points up here)
        const bool downsample = o.filter != GroundFilter::None;

        // Filter mask (kd-tree filter only; the geometric one is fused below).
        const std::vector<char>* inside = nullptr;
        if (o.filter == GroundFilter::KdTree) {
            const spatial::KdTree tree(cloud);
            drop_.assign(std::size_t(cloud.size()), 0);
            tree.for_each_in_radius(Eigen::Vector3f::Zero(), float(o.filter_radius), [this](Index i, float) { drop_[i] = 1; });
            inside = &drop_;
        }
        const float r_fil2 = o.filter == GroundFilter::Geometric ? float(o.filter_radius * o.filter_radius) : -1.0f;

        if (o.subcloud == GroundSubCloud::Geometric && (o.crop_before_downsampling || !downsample)) {
            crop(cloud, r_fil2, inside, true, p_q, n, o);
            if (!downsample) return gather(cloud);
            // The survivors lie in Eq. 2's sphere: a dense voxel table over its box.
            const Eigen::Vector3f half = Eigen::Vector3f::Constant(float(o.subcloud_radius));
            if (box_.begin(p_q - half, p_q + half, float(o.leaf_size))) {
                const auto& P = cloud.points();
                for (const Index i : keep_) box_.add(P(i, 0), P(i, 1), P(i, 2));
                return box_.finish();
            }
            PointCloud sub = gather(cloud);
            return sub.empty() ? sub : voxelize(sub, o);
        }
        // Paper order: filter (+ down-sample) the whole frame, then the sub-cloud.
        PointCloud filtered;
        const PointCloud* work = &cloud;
        if (downsample) {
            crop(cloud, r_fil2, inside, false, p_q, n, o);
            filtered = gather(cloud);
            if (filtered.empty()) return {};
            filtered = voxelize(filtered, o);
            work = &filtered;
        }
        if (o.subcloud == GroundSubCloud::Geometric) {
            crop(*work, -1.0f, nullptr, true, p_q, n, o);
            return gather(*work);
        }
        const spatial::KdTree tree(*work);
        auto nb = tree.knn(p_q, Index(std::min<std::size_t>(o.knn, work->size())));
        keep_ = std::move(nb.indices);
        std::sort(keep_.begin(), keep_.end());
        return gather(*work);
    }

private:
    /// One pass: the geometric filter (r_fil2 >= 0), the kd-tree mask, Eq. 2.
    /// Branch-free compaction of the kept indices into keep_.
    void crop(const PointCloud& cloud, float r_fil2, const std::vector<char>* dropped, bool eq2, const Eigen::Vector3f& p_q,
              const Eigen::Vector3f& n, const GroundNormalOptions& o) {
        const Index size = cloud.size();
        keep_.resize(size);
        const float* X = cloud.points().col(0).data();
        const float* Y = cloud.points().col(1).data();
        const float* Z = cloud.points().col(2).data();
        const float qx = p_q.x(), qy = p_q.y(), qz = p_q.z(), nx = n.x(), ny = n.y(), nz = n.z();
        const float r2 = eq2 ? float(o.subcloud_radius * o.subcloud_radius) : std::numeric_limits<float>::infinity();
        const float half_h = eq2 ? float(0.5 * o.subcloud_height) : std::numeric_limits<float>::infinity();
        const char* mask = dropped ? dropped->data() : nullptr;
        // Pass 1 has no data-dependent stores, so the compiler vectorises it.
        mask_.resize(size);
        std::uint8_t* ok = mask_.data();
        for (Index i = 0; i < size; ++i) {
            const float x = X[i], y = Y[i], z = Z[i];
            const float dx = x - qx, dy = y - qy, dz = z - qz;
            const float d2 = x * x + y * y + z * z;
            const float e2 = dx * dx + dy * dy + dz * dz;     // Eq. 2, first test
            const float along = dx * nx + dy * ny + dz * nz;  // Eq. 2, second test
            ok[i] = std::uint8_t((d2 > r_fil2) & (e2 <= r2) & (std::abs(along) <= half_h));
        }
        if (mask)
            for (Index i = 0; i < size; ++i) ok[i] = std::uint8_t(ok[i] & std::uint8_t(mask[i] == 0));
        // Pass 2: branch-free compaction of the kept indices.
        Index m = 0;
        for (Index i = 0; i < size; ++i) {
            keep_[m] = i;
            m += ok[i];
        }
        keep_.resize(m);
    }

    /// The points at keep_ as an unorganized cloud (no pixel map to rebuild).
    PointCloud gather(const PointCloud& cloud) const {
        PointMatrix pts(Eigen::Index(keep_.size()), 3);
        for (int c = 0; c < 3; ++c) {
            const float* src = cloud.points().col(c).data();
            float* dst = pts.col(c).data();
            for (std::size_t k = 0; k < keep_.size(); ++k) dst[k] = src[keep_[k]];
        }
        return PointCloud(std::move(pts));
    }

    PointCloud voxelize(const PointCloud& cloud, const GroundNormalOptions& o) {
        const float leaf = float(o.leaf_size);
        if (!grid_ || grid_->options().leaf_size.x() != leaf) grid_.emplace(leaf);
        return std::move(grid_->apply(cloud).cloud);
    }

    std::optional<spatial::VoxelGrid> grid_;
    BoxVoxelGrid box_;
    std::vector<Index> keep_;
    std::vector<std::uint8_t> mask_;
    std::vector<char> drop_;
};

}  // namespace shapesac::pipelines
