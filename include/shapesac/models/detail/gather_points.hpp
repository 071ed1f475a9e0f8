// shapesac/models/detail/gather_points.hpp — indexed rows of a view as N x 3
// double points (and normals), for the Levenberg-Marquardt refits of the
// sphere, cone and 3-D circle.
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/models/cylinder.hpp>  // Points3d

#include <vector>

namespace shapesac::detail {

template <class View>
Points3d gather_points(const View& view, const std::vector<Index>& indices) {
    Points3d p(Eigen::Index(indices.size()), 3);
    const auto& pts = view.points();
    for (std::size_t k = 0; k < indices.size(); ++k)
        for (int c = 0; c < 3; ++c) p(Eigen::Index(k), c) = double(pts(indices[k], c));
    return p;
}

template <class View>
Points3d gather_all_points(const View& view) {
    const auto& pts = view.points();
    Points3d p(Eigen::Index(pts.rows()), 3);
    for (Eigen::Index k = 0; k < pts.rows(); ++k)
        for (int c = 0; c < 3; ++c) p(k, c) = double(pts(k, c));
    return p;
}

/// sigma^2 (J^T J)^-1, or +inf everywhere when J^T J is singular (the
/// parameters are not determined by the points).
template <int P>
Eigen::Matrix<double, P, P> covariance_from_normal_equations(const Eigen::Matrix<double, P, P>& jtj, double sigma2) {
    const Eigen::LDLT<Eigen::Matrix<double, P, P>> ldlt(jtj);
    if (ldlt.info() == Eigen::Success && ldlt.isPositive() && ldlt.vectorD().minCoeff() > 1e-300)
        return sigma2 * ldlt.solve(Eigen::Matrix<double, P, P>::Identity());
    return Eigen::Matrix<double, P, P>::Constant(std::numeric_limits<double>::infinity());
}

}  // namespace shapesac::detail
