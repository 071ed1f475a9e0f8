// shapesac/constraints/inlier_support.hpp — how much of the scene a model must explain.
// Paper 000 requires the table plane to hold at least 10 % of the scene's points.
#pragma once

#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/error.hpp>

#include <cstddef>
#include <string>

namespace shapesac {

struct MinInliers : Constraint<MinInliers> {
    std::size_t count;
    explicit MinInliers(std::size_t count_) : count(count_) {}
    template <class M, class View>
    bool accept_consensus(const M&, const Consensus<View>& c) const { return c.inliers.size() >= count; }
};

/// At least `share` of the cloud (the points the engine was given; pass
/// `reference_size` to measure against a larger scene, as paper 000 does).
struct MinInlierShare : Constraint<MinInlierShare> {
    double share;
    std::size_t reference_size;
    explicit MinInlierShare(double share_, std::size_t reference_size_ = 0) : share(share_), reference_size(reference_size_) {
        if (!(share_ >= 0.0 && share_ <= 1.0)) detail::throw_invalid("MinInlierShare: share must be in [0, 1] (got " + std::to_string(share_) + ")");
    }
    template <class M, class View>
    bool accept_consensus(const M&, const Consensus<View>& c) const {
        const double total = reference_size ? double(reference_size) : double(c.cloud_size());
        return double(c.inliers.size()) >= share * total;
    }
};

}  // namespace shapesac
