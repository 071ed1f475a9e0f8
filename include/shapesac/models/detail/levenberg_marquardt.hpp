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
///
/// The last step is taken unevaluated when the quadratic model predicts it
/// will lower the cost by at most `min_relative_decrease` and the model has
/// just been confirmed (the accepted step's actual decrease within 20 % of its
/// prediction): near the minimum Gauss-Newton's model is accurate to higher
/// order, and evaluating that step, the whole point set again, would only
/// confirm convergence (a quarter of the cylinder refit's evaluations).
/// `at_solution` then holds the normal equations at the state before that
/// step, which differs from the returned one by the predicted (negligible)
/// change.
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
    // The damped step from `ne` and the decrease the quadratic model
    // predicts for it: cost(delta) ~ cost + 2 delta.J^T r + delta.J^T J delta.
    const auto step = [&](const NormalEquations<P>& ne, Eigen::Matrix<double, P, 1>& delta, double& predicted) {
        Eigen::Matrix<double, P, P> a = ne.jtj;
        const double scale = std::max(a.diagonal().maxCoeff(), 1e-300);
        for (int k = 0; k < P; ++k) a(k, k) += lambda * std::max(a(k, k), 1e-12 * scale);
        const Eigen::LDLT<Eigen::Matrix<double, P, P>> ldlt(a);
        delta = -ldlt.solve(ne.jtr);
        predicted = -(2.0 * delta.dot(ne.jtr) + delta.dot(ne.jtj * delta));
        return ldlt.info() == Eigen::Success && delta.allFinite();
    };
    for (int it = 0; it < max_iterations; ++it) {
        out.iterations = it + 1;
        const auto& ne = out.at_solution;
        bool accepted = false;
        while (lambda < 1e12) {
            Eigen::Matrix<double, P, 1> delta;
            double predicted = 0.0;
            if (!step(ne, delta, predicted)) {
                lambda *= 10.0;
                continue;
            }
            State next = retract(out.state, delta);
            NormalEquations<P> trial = evaluate(next);
            if (std::isfinite(trial.cost) && trial.cost <= ne.cost) {
                const double decrease = ne.cost - trial.cost;
                const double tolerance = min_relative_decrease * std::max(ne.cost, 1e-300);
                const bool small = decrease <= tolerance || delta.norm() < 1e-12;
                const bool model_holds = std::abs(decrease - predicted) <= 0.2 * predicted;
                out.state = next;
                out.at_solution = trial;
                lambda = std::max(lambda * 0.25, 1e-9);
                accepted = true;
                if (small) {
                    out.converged = true;
                    return out;
                }
                Eigen::Matrix<double, P, 1> last;
                double last_predicted = 0.0;
                if (model_holds && step(out.at_solution, last, last_predicted) && last_predicted >= 0.0 &&
                    last_predicted <= min_relative_decrease * std::max(out.at_solution.cost, 1e-300)) {
                    out.state = retract(out.state, last);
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
