// shapesac/spatial/kd_tree.hpp — a 3-D kd-tree over a cloud, without copying it.
//
// nanoflann indexes any container through a "dataset adaptor"; ours reads the
// x, y, z columns of a CloudView in place, so building the tree allocates only
// nanoflann's index permutation and nodes. Written against Debian's nanoflann
// 1.4.3; 1.5+ renamed SearchParams to SearchParameters, which the version
// check below absorbs. We bring our own result sets so that results do not
// depend on nanoflann's (changed in 1.5 and 1.7): k-nearest ties are broken by
// the smaller index, and a radius query is inclusive (d^2 <= r^2), so every
// answer equals brute force exactly.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace shapesac::spatial {

/// Neighbours of one query: indices into the indexed cloud and squared
/// Euclidean distances, sorted by (distance, index).
struct Neighbours {
    std::vector<Index> indices;
    std::vector<float> squared_distances;

    std::size_t size() const noexcept { return indices.size(); }
    bool empty() const noexcept { return indices.empty(); }
    void clear() noexcept {
        indices.clear();
        squared_distances.clear();
    }
};

/// The earlier spelling, kept for existing code.
using Neighbors [[deprecated("use spatial::Neighbours")]] = Neighbours;

namespace detail {

/// nanoflann dataset adaptor over three contiguous float columns.
struct ColumnsAdaptor {
    const float* col[3] = {nullptr, nullptr, nullptr};  // x, y, z
    std::size_t count = 0;
    Eigen::Vector3f lo = Eigen::Vector3f::Zero();
    Eigen::Vector3f hi = Eigen::Vector3f::Zero();

    std::size_t kdtree_get_point_count() const noexcept { return count; }
    float kdtree_get_pt(std::size_t i, std::size_t d) const noexcept { return col[d][i]; }
    // The bounding box is known from the finiteness pass; handing it over
    // saves nanoflann one sweep over the points.
    template <class BBox>
    bool kdtree_get_bbox(BBox& bb) const {
        for (int d = 0; d < 3; ++d) {
            bb[std::size_t(d)].low = lo[d];
            bb[std::size_t(d)].high = hi[d];
        }
        return true;
    }
};

/// Squared distance computed exactly as nanoflann's L2_Simple_Adaptor does
/// (float, x then y then z), so brute force and tree agree to the bit.
inline float squared_distance(const float* q, float x, float y, float z) noexcept {
    float r = 0.f;
    const float dx = q[0] - x;
    r += dx * dx;
    const float dy = q[1] - y;
    r += dy * dy;
    const float dz = q[2] - z;
    r += dz * dz;
    return r;
}

inline float next_up(float v) noexcept { return std::nextafter(v, std::numeric_limits<float>::infinity()); }

/// k nearest, ordered by (distance, index): a bounded sorted array (k is
/// small in every use here, so insertion beats a heap).
class KnnSet {
public:
    using DistanceType = float;
    using IndexType = Index;

    KnnSet(std::size_t k, Neighbours& out) : k_(k), out_(out) { out_.clear(); }

    std::size_t size() const noexcept { return out_.indices.size(); }
    bool full() const noexcept { return out_.indices.size() == k_; }
    // nanoflann only offers points with dist < worstDist(); one ulp above the
    // current k-th distance keeps equal-distance points with a smaller index.
    float worstDist() const noexcept { return bound_; }
    bool addPoint(float dist, Index index) {
        auto& d = out_.squared_distances;
        auto& ix = out_.indices;
        if (full() && !less(dist, index, d.back(), ix.back())) return true;
        std::size_t pos = d.size();
        if (full()) {
            --pos;
        } else {
            d.push_back(dist);
            ix.push_back(index);
        }
        while (pos > 0 && less(dist, index, d[pos - 1], ix[pos - 1])) {
            d[pos] = d[pos - 1];
            ix[pos] = ix[pos - 1];
            --pos;
        }
        d[pos] = dist;
        ix[pos] = index;
        if (full()) bound_ = next_up(d.back());
        return true;
    }
    void sort() noexcept {}

private:
    static bool less(float d1, Index i1, float d2, Index i2) noexcept { return d1 < d2 || (d1 == d2 && i1 < i2); }
    std::size_t k_;
    Neighbours& out_;
    float bound_ = std::numeric_limits<float>::max();
};

/// Calls f(index, squared_distance) for every point with d^2 <= r^2.
template <class F>
class RadiusVisitor {
public:
    using DistanceType = float;
    using IndexType = Index;

    RadiusVisitor(float r2, F& f) : r2_(r2), bound_(next_up(r2)), f_(f) {}
    std::size_t size() const noexcept { return found_; }
    bool full() const noexcept { return true; }
    float worstDist() const noexcept { return bound_; }
    bool addPoint(float dist, Index index) {
        if (dist <= r2_) {
            ++found_;
            f_(index, dist);
        }
        return true;
    }
    void sort() noexcept {}

private:
    float r2_;
    float bound_;
    F& f_;
    std::size_t found_ = 0;
};

inline void require_finite_query(const Eigen::Vector3f& q) {
    if (!q.allFinite()) shapesac::detail::throw_invalid("kd-tree query point must be finite");
}

}  // namespace detail

/// Exact 3-D kd-tree (nanoflann) over the points of a cloud or view. The
/// tree reads the points in place: the cloud (or the memory under the view)
/// must outlive the tree and stay unchanged. Movable, not copyable; a
/// moved-from tree may only be assigned to or destroyed.
class KdTree {
public:
    /// `leaf_size`: points per leaf (nanoflann's default is 10). On a VGA
    /// frame 24 builds ~13 % faster than 10 and answers k = 16 queries no
    /// slower (bench_spatial.cpp).
    explicit KdTree(const PointCloud& cloud, int leaf_size = 24) : KdTree(cloud.view(), leaf_size) {}
    KdTree(PointCloud&&, int = 24) = delete;  // the tree would dangle

    explicit KdTree(const CloudView& view, int leaf_size = 24) {
        if (leaf_size <= 0) shapesac::detail::require(false, "leaf_size", "> 0", leaf_size);
        if (view.empty()) shapesac::detail::throw_invalid("KdTree: the cloud is empty");
        const auto& p = view.points();
        const std::size_t n = std::size_t(p.rows());
        auto impl = std::make_unique<Impl>();
        for (int d = 0; d < 3; ++d) impl->adaptor.col[d] = p.data() + d * p.outerStride();
        impl->adaptor.count = n;
        // A NaN would corrupt the splits: check unless the producer vouches.
        if (!view.known_finite()) {
            const auto [bad, first] = count_non_finite(p);
            if (bad)
                shapesac::detail::throw_invalid("KdTree: " + std::to_string(bad) + " points are not finite (first at index " +
                                                std::to_string(first) + "); build a PointCloud, which drops them");
        }
        const Eigen::Vector3f lo = p.colwise().minCoeff().transpose(), hi = p.colwise().maxCoeff().transpose();
        impl->adaptor.lo = lo;
        impl->adaptor.hi = hi;
        impl->tree = std::make_unique<Tree>(3, impl->adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(std::size_t(leaf_size)));
        impl_ = std::move(impl);
    }

    Index size() const noexcept { return Index(impl_->adaptor.count); }
    Eigen::Vector3f point(Index i) const {
        const auto& a = impl_->adaptor;
        return {a.col[0][i], a.col[1][i], a.col[2][i]};
    }

    /// The min(k, size()) nearest points to q, sorted by (distance, index).
    void knn(const Eigen::Vector3f& q, Index k, Neighbours& out) const {
        if (k == 0) shapesac::detail::throw_invalid("KdTree::knn: k must be >= 1 (got 0)");
        detail::require_finite_query(q);
        detail::KnnSet set(std::min<std::size_t>(k, impl_->adaptor.count), out);
        search(set, q);
    }
    Neighbours knn(const Eigen::Vector3f& q, Index k) const {
        Neighbours out;
        knn(q, k, out);
        return out;
    }

    /// All points with |p - q|^2 <= radius^2, sorted by (distance, index).
    void radius(const Eigen::Vector3f& q, float radius, Neighbours& out) const {
        out.clear();
        auto collect = [&out](Index i, float d) {
            out.indices.push_back(i);
            out.squared_distances.push_back(d);
        };
        for_each_in_radius(q, radius, collect);
        sort_neighbours(out);
    }
    Neighbours radius(const Eigen::Vector3f& q, float r) const {
        Neighbours out;
        radius(q, r, out);
        return out;
    }

    /// Calls f(index, squared_distance) for every point with d^2 <= radius^2,
    /// in tree order (no allocation, no sort): the clustering inner loop.
    template <class F>
    std::size_t for_each_in_radius(const Eigen::Vector3f& q, float radius, F&& f) const {
        if (!(radius > 0.f) || !std::isfinite(radius)) shapesac::detail::require(false, "radius", "> 0 and finite", radius);
        detail::require_finite_query(q);
        auto& fn = f;
        detail::RadiusVisitor<std::remove_reference_t<F>> visitor(radius * radius, fn);
        search(visitor, q);
        return visitor.size();
    }

private:
    using Metric = nanoflann::L2_Simple_Adaptor<float, detail::ColumnsAdaptor, float, Index>;
    using Tree = nanoflann::KDTreeSingleIndexAdaptor<Metric, detail::ColumnsAdaptor, 3, Index>;
    // Heap-held so that the tree's reference to the adaptor survives moves.
    struct Impl {
        detail::ColumnsAdaptor adaptor;
        std::unique_ptr<Tree> tree;
    };

    template <class Set>
    void search(Set& set, const Eigen::Vector3f& q) const {
        const float query[3] = {q.x(), q.y(), q.z()};
#if NANOFLANN_VERSION >= 0x150
        impl_->tree->findNeighbors(set, query, nanoflann::SearchParameters(0.f, false));
#else
        impl_->tree->findNeighbors(set, query, nanoflann::SearchParams(32, 0.f, false));
#endif
    }

    static void sort_neighbours(Neighbours& out) {
        const std::size_t n = out.indices.size();
        std::vector<std::pair<float, Index>> tmp(n);
        for (std::size_t i = 0; i < n; ++i) tmp[i] = {out.squared_distances[i], out.indices[i]};
        std::sort(tmp.begin(), tmp.end());
        for (std::size_t i = 0; i < n; ++i) {
            out.squared_distances[i] = tmp[i].first;
            out.indices[i] = tmp[i].second;
        }
    }

    std::unique_ptr<Impl> impl_;
};

}  // namespace shapesac::spatial
