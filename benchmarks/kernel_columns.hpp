// The point columns the kernel benchmarks score (bench_kernels.cpp and the
// Highway comparison, highway/bench_highway.cpp), so that their rows are over
// the same points: 1 M points, half on the plane z = 0.1 x + 1 (±5 cm),
// half spread over the 4 m cube, and that plane as the hypothesis.
#pragma once

#include <cstddef>
#include <random>
#include <vector>

namespace shapesac_bench {

struct Columns {
    std::vector<float> x, y, z;
};

inline const Columns& kernel_columns() {
    static const Columns c = [] {
        const std::size_t n = 1000000;
        std::mt19937 rng(1);
        std::uniform_real_distribution<float> u(-2.f, 2.f), noise(-0.05f, 0.05f);
        Columns out;
        for (std::size_t i = 0; i < n; ++i) {
            const float x = u(rng), y = u(rng);
            out.x.push_back(x);
            out.y.push_back(y);
            out.z.push_back(i % 2 ? 0.1f * x + 1.f + noise(rng) : u(rng));
        }
        return out;
    }();
    return c;
}

/// Points per block, as the consensus engine scores them.
constexpr std::size_t kKernelBlock = 2048;
/// The plane 0.1 x - z + 1 = 0 normalised, and the inlier threshold.
constexpr float kNx = 0.0995037f, kNy = 0.f, kNz = -0.995037f, kD = 0.995037f, kT = 0.02f;

}  // namespace shapesac_bench
