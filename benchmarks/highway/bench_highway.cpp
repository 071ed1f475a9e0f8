// The plane count kernel (kernels/plane_distance.hpp's count_near_plane) in
// Highway (libhwy-dev), for the portable-SIMD comparison of
// docs/performance.md: once with Highway's dynamic dispatch (this file is
// compiled once per target through foreach_target.h, and the best target the
// CPU has is chosen at run time through libhwy's CPU detection), and once
// with its static dispatch (the including build's baseline target only).
// Items are point evaluations in blocks of 2048 over 16 384 and 1 M points,
// as in bench_kernels.cpp, so the rows compare with BM_KernelPlaneCount.
//
// Built only where Highway's CMake package is found: the library itself does
// not use Highway (dynamic dispatch needs every including translation unit to
// re-include itself per target and to link libhwy).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "highway/bench_highway.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include <cmath>
#include <cstddef>
#include <cstdint>

HWY_BEFORE_NAMESPACE();
namespace shapesac_bench {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// Points i with |nx x + ny y + nz z + d| < t; the products and sums in the
/// scalar reference's order, counted per lane in floats (exact below 2^24).
std::size_t CountNearPlane(const float* HWY_RESTRICT x, const float* HWY_RESTRICT y, const float* HWY_RESTRICT z, std::size_t count,
                           float nx, float ny, float nz, float d, float t) {
    const hn::ScalableTag<float> df;
    const std::size_t lanes = hn::Lanes(df);
    const auto vx = hn::Set(df, nx), vy = hn::Set(df, ny), vz = hn::Set(df, nz), vd = hn::Set(df, d), vt = hn::Set(df, t);
    const auto one = hn::Set(df, 1.f);
    auto inside = hn::Zero(df);
    std::size_t i = 0;
    for (; i + lanes <= count; i += lanes) {
        const auto s = hn::Add(hn::Add(hn::Add(hn::Mul(hn::LoadU(df, x + i), vx), hn::Mul(hn::LoadU(df, y + i), vy)),
                                       hn::Mul(hn::LoadU(df, z + i), vz)),
                               vd);
        inside = hn::Add(inside, hn::IfThenElseZero(hn::Lt(hn::Abs(s), vt), one));
    }
    std::size_t total = std::size_t(hn::GetLane(hn::SumOfLanes(df, inside)));
    for (; i < count; ++i) total += std::abs(x[i] * nx + y[i] * ny + z[i] * nz + d) < t ? 1 : 0;
    return total;
}

}  // namespace HWY_NAMESPACE
}  // namespace shapesac_bench
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <benchmark/benchmark.h>

#include "kernel_columns.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace shapesac_bench {
HWY_EXPORT(CountNearPlane);

namespace {

constexpr std::size_t kBlock = kKernelBlock;

template <class Count>
void run_count(benchmark::State& state, Count count) {
    const Columns& c = kernel_columns();
    const std::size_t n = std::size_t(state.range(0));
    for (auto _ : state) {
        std::size_t total = 0;
        for (std::size_t b = 0; b < n; b += kBlock) {
            const std::size_t m = std::min(kBlock, n - b);
            total += count(c.x.data() + b, c.y.data() + b, c.z.data() + b, m, kNx, kNy, kNz, kD, kT);
        }
        benchmark::DoNotOptimize(total);
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
}

/// The target dynamic dispatch picks: the best (lowest bit) of those compiled and supported.
std::string dispatched_target() {
    const std::int64_t usable = hwy::SupportedTargets() & HWY_TARGETS;
    return hwy::TargetName(usable & -usable);
}

void BM_KernelPlaneCountHighwayDynamic(benchmark::State& state) {
    state.SetLabel(dispatched_target());
    run_count(state, [](auto... a) { return HWY_DYNAMIC_DISPATCH(CountNearPlane)(a...); });
}
BENCHMARK(BM_KernelPlaneCountHighwayDynamic)->Arg(16384)->Arg(1000000);

void BM_KernelPlaneCountHighwayStatic(benchmark::State& state) {
    state.SetLabel(hwy::TargetName(HWY_STATIC_TARGET));
    run_count(state, [](auto... a) { return HWY_STATIC_DISPATCH(CountNearPlane)(a...); });
}
BENCHMARK(BM_KernelPlaneCountHighwayStatic)->Arg(16384)->Arg(1000000);

}  // namespace
}  // namespace shapesac_bench
#endif  // HWY_ONCE
