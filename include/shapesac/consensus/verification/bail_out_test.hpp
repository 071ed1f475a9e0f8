// shapesac/consensus/verification/bail_out_test.hpp — rejecting a hypothesis on a random
// subset before it is scored on the whole cloud (Capel 2005, "An effective
// bail-out test for RANSAC consensus scoring"; Matas & Chum's T(d,d) test is
// the case of a tiny subset).
//
// A hypothesis whose true inlier share is q, counted on s points drawn
// uniformly with replacement, has c ~ Binomial(s, q). By Bernstein's
// inequality P(c <= s q - delta) <= exp(-delta^2 / (2 (v + delta / 3))) with
// v = s q (1 - q) <= s / 4; solving for a false-rejection probability alpha
// gives delta = L / 3 + sqrt(L^2 / 9 + L s / 2), L = ln(1 / alpha). So:
//  * against the best model so far (b inliers of n): a hypothesis with
//    c < s b / n - delta beats it with probability below alpha;
//  * against an earlier hypothesis of the same batch with count c_k (whose
//    true share is then >= (c_k - delta) / s, also with probability 1 -
//    alpha): c < c_k - 2 delta means it is worse than that one.
// The bound is distribution-free (no normal approximation), holds for every
// share including 0 and 1, and is conservative for sampling without
// replacement (Hoeffding 1963). It makes the result depend on the draw with
// probability below alpha per hypothesis; it never depends on threads.
#pragma once

#include <cmath>
#include <cstddef>

namespace shapesac::detail {

struct BailOutTest {
    /// Points in the subset: the margin is then 6 % of the share.
    static constexpr std::size_t kSubset = 2048;
    /// The cloud must be this much larger than the subset for the test to pay.
    static constexpr std::size_t kMinCloudFactor = 16;
    /// False-rejection probability per hypothesis.
    static constexpr double kAlpha = 1e-6;

    /// delta above for s points.
    static double margin(std::size_t s) {
        const double l = -std::log(kAlpha);
        return l / 3.0 + std::sqrt(l * l / 9.0 + l * double(s) / 2.0);
    }
};

}  // namespace shapesac::detail
