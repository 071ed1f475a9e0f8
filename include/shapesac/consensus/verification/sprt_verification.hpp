// shapesac/consensus/verification/sprt_verification.hpp — randomized verification by Wald's
// sequential probability ratio test (Matas & Chum, "Randomized RANSAC with
// sequential probability ratio test", ICCV 2005; Chum & Matas, "Optimal
// Randomized RANSAC", PAMI 30(8) 2008).
//
// Points are checked one at a time in random order; after j of them the
// likelihood ratio of "bad model" against "good model" is
//     lambda_j = prod_{i<=j} (delta / epsilon)            if point i is consistent,
//                            ((1 - delta) / (1 - epsilon)) otherwise     (PAMI Eq. 1-2)
// with epsilon the share of consistent points for a good model and delta for
// a bad one. The hypothesis is rejected as soon as lambda_j > A. Wald's bound
// gives a false rejection of a good model with probability alpha <= 1 / A.
// The optimal A solves A = K1 / K2 + 1 + ln A (PAMI Eq. 11), K1 / K2 = t_M C
// / m_S with C = (1 - delta) ln((1 - delta) / (1 - epsilon)) + delta
// ln(delta / epsilon), t_M the cost of one hypothesis in point checks and m_S
// the hypotheses per sample; iterated from A_0 = t_M C / m_S + 1.
//
// Adaptive epsilon and delta (PAMI §3.2): epsilon is the best model's inlier
// share, updated on each new best; delta is the mean share of consistent
// points among the checked points of rejected hypotheses, and a new test is
// designed when that estimate moves by more than 5 % of the delta in use.
// Each design i is used for k_i hypotheses; the stopping rule is corrected for
// the false rejections (PAMI Eq. 13): the loop may stop once
//     prod_i (1 - P_g (1 - 1 / A_i))^k_i <= 1 - confidence,   P_g = epsilon^m.
//
// The points are a random subset drawn with replacement from a generator of
// the fit's own (so each check is an independent Bernoulli trial with the
// model's true share, which is what Wald's bound assumes); a hypothesis that
// passes the whole subset is scored on the cloud as usual. Truncating the
// test can only lower the rejection probability. Before the first best model
// epsilon is unknown and nothing is rejected.
#pragma once

#include <shapesac/consensus/verification/verification.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace shapesac {

struct SprtVerification {
    static constexpr const char* kName = "sprt";
    static constexpr bool kMayBailOut = false;
    static constexpr bool kMaySprt = true;
    static constexpr VerificationKind kind() noexcept { return VerificationKind::Sprt; }

    /// delta before any rejection: the share of a cloud a wrong hypothesis's
    /// band covers by chance; 5 % as PROSAC's beta (prosac_stopping.hpp).
    double initial_delta = 0.05;
    /// t_M: one hypothesis (sample, solve, constraint checks) in units of one
    /// point's residual check. A plane's solve costs tens of residuals, a
    /// cylinder's or a cuboid's hundreds; 100 sits between.
    double model_cost = 100.0;
    /// m_S: hypotheses per minimal sample (1 for every model here; cubics give up to 3).
    double models_per_sample = 1.0;
    /// Points in the random subset the test walks (then the full scoring takes over).
    std::size_t subset = 4096;

    const SprtVerification& sprt() const noexcept { return *this; }
};

/// One of none / bailout / sprt chosen at run time.
struct AnyVerification {
    static constexpr const char* kName = "any";
    static constexpr bool kMayBailOut = true;
    static constexpr bool kMaySprt = true;
    VerificationKind mode = VerificationKind::BailOut;
    SprtVerification sprt_options;
    VerificationKind kind() const noexcept { return mode; }
    const SprtVerification& sprt() const noexcept { return sprt_options; }
};

namespace detail {

/// The sequential test's state over one fit (serial: the engine runs it in sample order).
class SprtState {
public:
    void start(const SprtVerification& o) {
        options_ = o;
        delta_ = std::clamp(o.initial_delta, 1e-6, 1.0 - 1e-6);
        epsilon_ = 0.0;
        designs_.clear();
        rejected_ = 0;
        consistent_share_sum_ = 0.0;
        design();
    }

    /// A in use; infinite (nothing rejected) until epsilon is known and exceeds delta.
    double threshold() const noexcept { return a_; }
    double epsilon() const noexcept { return epsilon_; }
    double delta() const noexcept { return delta_; }
    bool active() const noexcept { return std::isfinite(a_); }
    double log_consistent() const noexcept { return log_in_; }
    double log_inconsistent() const noexcept { return log_out_; }

    /// A new best with this inlier share.
    void set_epsilon(double eps) {
        eps = std::clamp(eps, 0.0, 1.0 - 1e-9);
        if (eps == epsilon_) return;
        epsilon_ = eps;
        design();
    }

    /// One hypothesis verified under the current design (rejected or not).
    void count_hypothesis() { ++designs_.back().k; }

    /// A rejected hypothesis: `consistent` of `checked` points were consistent.
    void rejected(std::size_t consistent, std::size_t checked) {
        ++rejected_;
        consistent_share_sum_ += double(consistent) / double(std::max<std::size_t>(checked, 1));
        const double estimate = std::clamp(consistent_share_sum_ / double(rejected_), 1e-6, 1.0 - 1e-6);
        if (std::abs(estimate - delta_) > 0.05 * delta_) {
            delta_ = estimate;
            design();
        }
    }

    /// Samples in all after which the corrected rule is met (PAMI Eq. 13):
    /// the hypotheses verified so far (at least `done`, the engine's count)
    /// plus those still needed under the current design; max() when epsilon^m is 0.
    std::size_t required(std::size_t m, double confidence, std::size_t done) const {
        const double pg = std::pow(epsilon_, double(m));
        if (!(pg > 0.0)) return std::numeric_limits<std::size_t>::max();
        double log_eta = 0.0;
        std::size_t verified = 0;
        for (const auto& d : designs_) {
            log_eta += double(d.k) * std::log1p(-pg * (1.0 - d.alpha));
            verified += d.k;
        }
        done = std::max(done, verified);
        const double target = std::log1p(-confidence);
        if (log_eta <= target) return done;
        const double step = std::log1p(-pg * (1.0 - designs_.back().alpha));
        if (!(step < 0.0)) return std::numeric_limits<std::size_t>::max();
        const double more = std::ceil((target - log_eta) / step);
        if (!(more < 1e18)) return std::numeric_limits<std::size_t>::max();
        return done + std::size_t(more);
    }

    /// The optimal A for (epsilon, delta) (PAMI Eq. 11), infinite when epsilon <= delta.
    static double optimal_threshold(double epsilon, double delta, double model_cost, double models_per_sample) {
        if (!(epsilon > delta) || !(epsilon < 1.0)) return std::numeric_limits<double>::infinity();
        const double c = (1.0 - delta) * std::log((1.0 - delta) / (1.0 - epsilon)) + delta * std::log(delta / epsilon);
        const double a0 = model_cost * c / models_per_sample + 1.0;
        double a = a0;
        for (int i = 0; i < 100; ++i) {
            const double next = a0 + std::log(a);
            if (std::abs(next - a) < 1e-9 * a) return next;
            a = next;
        }
        return a;
    }

private:
    struct Design {
        double alpha;  ///< 1 / A: the bound on false rejections
        std::size_t k = 0;
    };

    void design() {
        a_ = optimal_threshold(epsilon_, delta_, options_.model_cost, options_.models_per_sample);
        if (active()) {
            log_in_ = std::log(delta_ / epsilon_);
            log_out_ = std::log((1.0 - delta_) / (1.0 - epsilon_));
            log_a_ = std::log(a_);
        }
        designs_.push_back(Design{active() ? 1.0 / a_ : 0.0, 0});
    }

public:
    double log_a() const noexcept { return log_a_; }

private:
    SprtVerification options_;
    double delta_ = 0.05, epsilon_ = 0.0, a_ = std::numeric_limits<double>::infinity();
    double log_in_ = 0.0, log_out_ = 0.0, log_a_ = 0.0;
    std::vector<Design> designs_;
    std::size_t rejected_ = 0;
    double consistent_share_sum_ = 0.0;
};

/// The test on a sequence of residuals: rejected, and how far it read.
struct SprtOutcome {
    bool rejected = false;
    std::size_t checked = 0, consistent = 0;
};

/// Walks residuals r[0..n) (|r| < band: consistent) until lambda exceeds A.
inline SprtOutcome sprt_walk(const SprtState& s, const float* r, std::size_t n, float band, double& log_lambda) {
    SprtOutcome o;
    for (std::size_t i = 0; i < n; ++i) {
        const bool in = r[i] < band;
        o.consistent += in;
        log_lambda += in ? s.log_consistent() : s.log_inconsistent();
        if (log_lambda > s.log_a()) {
            o.checked = i + 1;
            o.rejected = true;
            return o;
        }
    }
    o.checked = n;
    return o;
}

}  // namespace detail

}  // namespace shapesac
