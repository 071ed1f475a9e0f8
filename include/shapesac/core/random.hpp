// shapesac/core/random.hpp — the library's own seeded random generator.
//
// Why not <random>: the standard engines are portable but the distributions
// (uniform_int_distribution, normal_distribution) are not, so the same seed
// gives different samples on libstdc++, libc++ and MSVC. Everything here is
// specified bit for bit: PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast
// Space-Efficient Statistically Good Algorithms"), Lemire's unbiased bounded
// integers (Lemire 2019), and Box-Muller normals.
#pragma once

#include <cmath>
#include <cstdint>

namespace shapesac {

/// PCG-XSH-RR 64/32. Cheap to copy; one per thread or per estimator call.
class Random {
public:
    using result_type = std::uint32_t;

    explicit Random(std::uint64_t seed = 0x853c49e6748fea9bULL, std::uint64_t stream = 0xda3e39cb94b95bdbULL) noexcept {
        reseed(seed, stream);
    }

    void reseed(std::uint64_t seed, std::uint64_t stream = 0xda3e39cb94b95bdbULL) noexcept {
        state_ = 0;
        increment_ = (stream << 1u) | 1u;
        next_u32();
        state_ += seed;
        next_u32();
        has_spare_normal_ = false;
    }

    static constexpr result_type min() noexcept { return 0; }
    static constexpr result_type max() noexcept { return 0xffffffffu; }
    result_type operator()() noexcept { return next_u32(); }

    std::uint32_t next_u32() noexcept {
        const std::uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + increment_;
        const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
        const auto rot = static_cast<std::uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
    }

    std::uint64_t next_u64() noexcept {
        const std::uint64_t hi = next_u32();
        return (hi << 32u) | next_u32();
    }

    /// Uniform integer in [0, bound), unbiased (Lemire's multiply-shift with rejection).
    std::uint32_t uniform_index(std::uint32_t bound) noexcept {
        if (bound <= 1) return 0;
        std::uint64_t m = std::uint64_t(next_u32()) * bound;
        auto low = static_cast<std::uint32_t>(m);
        if (low < bound) {
            const std::uint32_t threshold = (0u - bound) % bound;
            while (low < threshold) {
                m = std::uint64_t(next_u32()) * bound;
                low = static_cast<std::uint32_t>(m);
            }
        }
        return static_cast<std::uint32_t>(m >> 32u);
    }

    /// Uniform double in [0, 1) with 53 random bits.
    double uniform01() noexcept { return double(next_u64() >> 11u) * 0x1.0p-53; }

    /// Uniform double in [lo, hi).
    double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform01(); }

    /// Standard normal by the Box-Muller transform (both outputs are used).
    double normal() noexcept {
        if (has_spare_normal_) {
            has_spare_normal_ = false;
            return spare_normal_;
        }
        double u1 = uniform01();
        while (u1 <= 0.0) u1 = uniform01();
        const double u2 = uniform01();
        const double radius = std::sqrt(-2.0 * std::log(u1));
        const double angle = 6.283185307179586476925 * u2;
        spare_normal_ = radius * std::sin(angle);
        has_spare_normal_ = true;
        return radius * std::cos(angle);
    }

    double normal(double mean, double sigma) noexcept { return mean + sigma * normal(); }

    /// An independent generator for sub-task `index` (thread, block, frame):
    /// the same (seed, index) always gives the same stream.
    [[nodiscard]] Random split(std::uint64_t index) const noexcept {
        return Random(state_ ^ (0x9e3779b97f4a7c15ULL * (index + 1)), (increment_ >> 1u) + index + 1);
    }

private:
    std::uint64_t state_ = 0;
    std::uint64_t increment_ = 1;
    double spare_normal_ = 0.0;
    bool has_spare_normal_ = false;
};

}  // namespace shapesac
