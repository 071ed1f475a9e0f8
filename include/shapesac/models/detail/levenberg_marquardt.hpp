// shapesac/models/detail/levenberg_marquardt.hpp — a small dense
// Levenberg-Marquardt loop for the models' non-minimal refits.
//
// The caller supplies the cost as a sum of squared residuals together with the
// Gauss-Newton normal equations (J^T J, J^T r) accumulated point by point, so
// no N x P Jacobian is stored, and a retraction that applies a step in local
// coordinates (which is how the cylinder keeps its axis unit and its radius
// positive: the step lives in a tangent space and log r). Marquardt's scaled
// damping (Marquardt 1963): (J^T J + lambda diag(J^T J)) delta = -J^T r.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace shapesac::detail {

template <int P>
struct NormalEquations {
    Eigen::Matrix<double, P, P> jtj = Eigen::Matrix<double, P, P>::Zero();
    Eigen::Matrix<double, P, 1> jtr = Eigen::Matrix<double, P, 1>::Zero();
    double cost = 0.0;  ///< sum of squared residuals
    std::size_t count = 0;
    /// Accumulates the upper triangle of J^T J only (P (P + 1) / 2 products
    /// instead of P^2); levenberg_marquardt mirrors it (symmetrize) after
    /// every evaluation, so callers of the loop always see the full matrix.
    void add(const Eigen::Matrix<double, P, 1>& j, double r) {
        for (int b = 0; b < P; ++b)
            for (int a = 0; a <= b; ++a) jtj(a, b) += j(a) * j(b);
        jtr.noalias() += j * r;
        cost += r * r;
        ++count;
    }
    /// The lower triangle from the upper (each entry is the same product sum).
    void symmetrize() {
        for (int b = 0; b < P; ++b)
            for (int a = b + 1; a < P; ++a) jtj(a, b) = jtj(b, a);
    }
};

template <int P, class State>
struct LmResult {
    State state;
    NormalEquations<P> at_solution;  ///< J^T J and cost at the returned state (undamped)
    int iterations = 0;
    bool converged = false;
};

/// `evaluate(state) -> NormalEquations<P>`; `retract(state, delta) -> State`.
/// Stops after an accepted step whose relative cost decrease is at most
/// `min_relative_decrease` (or whose length is below 1e-12), or after
/// `max_iterations`. Never returns a state worse than the start.
template <int P, class State, class Evaluate, class Retract>
LmResult<P, State> levenberg_marquardt(State start, Evaluate&& evaluate_upper, Retract&& retract, int max_iterations = 30,
                                       double min_relative_decrease = 1e-12) {
    const auto evaluate = [&](const State& s) {
        NormalEquations<P> ne = evaluate_upper(s);
        ne.symmetrize();
        return ne;
    };
    LmResult<P, State> out{start, evaluate(start), 0, false};
    if (!std::isfinite(out.at_solution.cost)) return out;
    double lambda = 1e-4;
    for (int it = 0; it < max_iterations; ++it) {
        out.iterations = it + 1;
        const auto& ne = out.at_solution;
        bool accepted = false;
        while (lambda < 1e12) {
            Eigen::Matrix<double, P, P> a = ne.jtj;
            const double scale = std::max(a.diagonal().maxCoeff(), 1e-300);
            for (int k = 0; k < P; ++k) a(k, k) += lambda * std::max(a(k, k), 1e-12 * scale);
            const Eigen::LDLT<Eigen::Matrix<double, P, P>> ldlt(a);
            const Eigen::Matrix<double, P, 1> delta = -ldlt.solve(ne.jtr);
            if (ldlt.info() != Eigen::Success || !delta.allFinite()) {
                lambda *= 10.0;
                continue;
            }
            State next = retract(out.state, delta);
            NormalEquations<P> trial = evaluate(next);
            if (std::isfinite(trial.cost) && trial.cost <= ne.cost) {
                const double decrease = ne.cost - trial.cost;
                const bool small = decrease <= min_relative_decrease * std::max(ne.cost, 1e-300) || delta.norm() < 1e-12;
                out.state = next;
                out.at_solution = trial;
                lambda = std::max(lambda * 0.25, 1e-9);
                accepted = true;
                if (small) {
                    out.converged = true;
                    return out;
                }
                break;
            }
            lambda *= 8.0;
        }
        if (!accepted) {
            // No step decreases the cost: a (numerical) minimum.
            out.converged = true;
            return out;
        }
    }
    return out;
}

}  // namespace shapesac::detail
