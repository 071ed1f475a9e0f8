// The SIMD kernels (include/shapesac/kernels/) per target, beside the plain
// loop they replace, compiled as this build compiles it and as an AVX-512 +
// FMA build (-march=native on this machine) compiles it, and the compiler's
// own multi-versioning (target_clones) of that loop, and the same count in
// Eigen's packet math and in xsimd (where its header is found). Items are point
// evaluations, in blocks of 2048 as the consensus engine scores them, over
// 16 384 points (in L2, as when a block is scored against a batch of
// hypotheses) and 1 M points (from memory).
#include <benchmark/benchmark.h>

#include "kernel_columns.hpp"

#include <Eigen/Core>

#include <shapesac/kernels/cylinder_distance.hpp>
#include <shapesac/kernels/height_band.hpp>
#include <shapesac/kernels/plane_band.hpp>
#include <shapesac/kernels/plane_batch.hpp>
#include <shapesac/kernels/plane_distance.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#if __has_include(<xsimd/xsimd.hpp>)
#include <xsimd/xsimd.hpp>
#define SHAPESAC_BENCH_XSIMD 1
#endif

namespace {

using shapesac::Index;
namespace k = shapesac::kernels;

using shapesac_bench::Columns;
using shapesac_bench::kD;
using shapesac_bench::kNx;
using shapesac_bench::kNy;
using shapesac_bench::kNz;
using shapesac_bench::kT;

const Columns& columns() { return shapesac_bench::kernel_columns(); }

constexpr Index kBlock = Index(shapesac_bench::kKernelBlock);

/// The loop the count kernel replaced, as the including build compiles it.
std::size_t plain_count(const float* x, const float* y, const float* z, Index count, float nx, float ny, float nz, float d, float t) {
    std::uint32_t inside = 0;
    for (Index i = 0; i < count; ++i) inside += std::abs(x[i] * nx + y[i] * ny + z[i] * nz + d) < t ? 1u : 0u;
    return inside;
}

#if SHAPESAC_KERNELS_X86
/// The same loop for AVX-512 with FMA contraction (what -march=native gives here).
__attribute__((target("avx512f,avx512bw,avx512vl,avx512dq,fma"), noinline)) std::size_t native_count(
    const float* x, const float* y, const float* z, Index count, float nx, float ny, float nz, float d, float t) {
    std::uint32_t inside = 0;
    for (Index i = 0; i < count; ++i) inside += std::abs(x[i] * nx + y[i] * ny + z[i] * nz + d) < t ? 1u : 0u;
    return inside;
}

/// The same loop multi-versioned by the compiler (ifunc resolution).
__attribute__((target_clones("avx512f", "avx2", "default"))) std::size_t cloned_count(
    const float* x, const float* y, const float* z, Index count, float nx, float ny, float nz, float d, float t) {
    std::uint32_t inside = 0;
    for (Index i = 0; i < count; ++i) inside += std::abs(x[i] * nx + y[i] * ny + z[i] * nz + d) < t ? 1u : 0u;
    return inside;
}
#endif

/// The count in Eigen's packet math (Eigen/src/Core/arch): the packet width
/// is the including build's (SSE2 at default flags), fixed at compile time.
std::size_t eigen_packet_count(const float* x, const float* y, const float* z, Index count, float nx, float ny, float nz, float d,
                               float t) {
    namespace ei = Eigen::internal;
    using P = ei::packet_traits<float>::type;
    constexpr Index kLanes = Index(ei::packet_traits<float>::size);
    const P vx = ei::pset1<P>(nx), vy = ei::pset1<P>(ny), vz = ei::pset1<P>(nz), vd = ei::pset1<P>(d), vt = ei::pset1<P>(t);
    const P one = ei::pset1<P>(1.f);
    P inside = ei::pset1<P>(0.f);  // lane counts as floats: exact below 2^24 per lane
    Index i = 0;
    for (; i + kLanes <= count; i += kLanes) {
        const P s = ei::padd(ei::padd(ei::padd(ei::pmul(ei::ploadu<P>(x + i), vx), ei::pmul(ei::ploadu<P>(y + i), vy)),
                                      ei::pmul(ei::ploadu<P>(z + i), vz)),
                             vd);
        inside = ei::padd(inside, ei::pand(ei::pcmp_lt(ei::pabs(s), vt), one));
    }
    return std::size_t(ei::predux(inside)) + k::scalar::count_near_plane(x + i, y + i, z + i, count - i, nx, ny, nz, d, t);
}

#if SHAPESAC_BENCH_XSIMD
/// The count in xsimd (libxsimd-dev): batch<float> of the including build's
/// architecture (its run-time dispatch needs one translation unit per
/// architecture, compiled with that architecture's flags).
std::size_t xsimd_count(const float* x, const float* y, const float* z, Index count, float nx, float ny, float nz, float d, float t) {
    using B = xsimd::batch<float>;
    constexpr Index kLanes = Index(B::size);
    const B vx(nx), vy(ny), vz(nz), vd(d), vt(t), one(1.f), zero(0.f);
    B inside(0.f);
    Index i = 0;
    for (; i + kLanes <= count; i += kLanes) {
        const B s = ((B::load_unaligned(x + i) * vx + B::load_unaligned(y + i) * vy) + B::load_unaligned(z + i) * vz) + vd;
        inside += xsimd::select(xsimd::abs(s) < vt, one, zero);
    }
    return std::size_t(xsimd::hadd(inside)) + k::scalar::count_near_plane(x + i, y + i, z + i, count - i, nx, ny, nz, d, t);
}
#endif

template <class Count>
void run_count(benchmark::State& state, Count count) {
    const Columns& c = columns();
    const Index n = Index(state.range(0));
    for (auto _ : state) {
        std::size_t total = 0;
        for (Index b = 0; b < n; b += kBlock) {
            const Index m = std::min(kBlock, n - b);
            total += count(c.x.data() + b, c.y.data() + b, c.z.data() + b, m, kNx, kNy, kNz, kD, kT);
        }
        benchmark::DoNotOptimize(total);
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
}

template <class Count>
void run_count_on(benchmark::State& state, Count count) {
    const Columns& c = columns();
    const Index n = Index(state.range(1));
    for (auto _ : state) {
        std::size_t total = 0;
        for (Index b = 0; b < n; b += kBlock) {
            const Index m = std::min(kBlock, n - b);
            total += count(c.x.data() + b, c.y.data() + b, c.z.data() + b, m, kNx, kNy, kNz, kD, kT);
        }
        benchmark::DoNotOptimize(total);
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
}

/// Args: target (0 scalar, 1 sse2, 2 avx2, 3 avx512), points.
void target_args(benchmark::internal::Benchmark* b) {
    for (const int n : {16384, 1000000})
        for (int t = 0; t <= 3; ++t) b->Args({t, n});
}

void BM_KernelPlaneCount(benchmark::State& state) {
    const k::Target saved = k::active_target();
    if (!k::force_target(k::Target(state.range(0)))) {
        state.SkipWithError("target not supported by this CPU");
        return;
    }
    state.SetLabel(k::name(k::active_target()));
    run_count_on(state, [](auto... a) { return k::count_near_plane(a...); });
    k::force_target(saved);
}
BENCHMARK(BM_KernelPlaneCount)->Apply(target_args);

void BM_KernelPlaneCountPlainLoop(benchmark::State& state) { run_count(state, plain_count); }
BENCHMARK(BM_KernelPlaneCountPlainLoop)->Arg(16384)->Arg(1000000);

void BM_KernelPlaneCountEigenPacket(benchmark::State& state) { run_count(state, eigen_packet_count); }
BENCHMARK(BM_KernelPlaneCountEigenPacket)->Arg(16384)->Arg(1000000);

#if SHAPESAC_BENCH_XSIMD
void BM_KernelPlaneCountXsimd(benchmark::State& state) { run_count(state, xsimd_count); }
BENCHMARK(BM_KernelPlaneCountXsimd)->Arg(16384)->Arg(1000000);
#endif

#if SHAPESAC_KERNELS_X86
void BM_KernelPlaneCountNativeLoop(benchmark::State& state) {
    if (!k::supported(k::Target::Avx512) || !__builtin_cpu_supports("fma")) {
        state.SkipWithError("no AVX-512 + FMA");
        return;
    }
    run_count(state, native_count);
}
BENCHMARK(BM_KernelPlaneCountNativeLoop)->Arg(16384)->Arg(1000000);

void BM_KernelPlaneCountTargetClones(benchmark::State& state) { run_count(state, cloned_count); }
BENCHMARK(BM_KernelPlaneCountTargetClones)->Arg(16384)->Arg(1000000);
#endif

void BM_KernelPlaneResiduals(benchmark::State& state) {
    const k::Target saved = k::active_target();
    if (!k::force_target(k::Target(state.range(0)))) {
        state.SkipWithError("target not supported by this CPU");
        return;
    }
    state.SetLabel(k::name(k::active_target()));
    const Columns& c = columns();
    const Index n = Index(state.range(1));
    std::vector<float> out(kBlock);
    for (auto _ : state) {
        for (Index b = 0; b < n; b += kBlock)
            k::plane_residuals(c.x.data() + b, c.y.data() + b, c.z.data() + b, std::min(kBlock, n - b), kNx, kNy, kNz, kD, out.data());
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
    k::force_target(saved);
}
BENCHMARK(BM_KernelPlaneResiduals)->Apply(target_args);

// ---- batch scoring: 16 hypotheses (the engine's batch) against each block ----
// Items are point evaluations (points x planes).

constexpr std::size_t kBatch = 16;

const std::array<k::PlaneCoefficients, kBatch>& batch_planes() {
    static const std::array<k::PlaneCoefficients, kBatch> planes = [] {
        std::array<k::PlaneCoefficients, kBatch> p{};
        for (std::size_t j = 0; j < kBatch; ++j) p[j] = {kNx, kNy, kNz, kD + 0.01f * float(j)};
        return p;
    }();
    return planes;
}

template <class CountBlock>
void run_batch(benchmark::State& state, Index n, CountBlock count_block) {
    const Columns& c = columns();
    std::array<std::size_t, kBatch> counts{};
    for (auto _ : state) {
        counts.fill(0);
        for (Index b = 0; b < n; b += kBlock) count_block(c.x.data() + b, c.y.data() + b, c.z.data() + b, std::min(kBlock, n - b), counts);
        benchmark::DoNotOptimize(counts.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n) * std::int64_t(kBatch));
}

template <class Body>
void on_target(benchmark::State& state, Body body) {
    const k::Target saved = k::active_target();
    if (!k::force_target(k::Target(state.range(0)))) {
        state.SkipWithError("target not supported by this CPU");
        return;
    }
    state.SetLabel(k::name(k::active_target()));
    body();
    k::force_target(saved);
}

/// The batch kernel: four planes per pass over each block.
void BM_KernelPlaneBatchCount(benchmark::State& state) {
    on_target(state, [&] {
        run_batch(state, Index(state.range(1)), [](const float* x, const float* y, const float* z, Index m, auto& counts) {
            std::array<std::size_t, kBatch> block{};
            k::count_near_planes(x, y, z, m, batch_planes().data(), kBatch, kT, block.data());
            for (std::size_t j = 0; j < kBatch; ++j) counts[j] += block[j];
        });
    });
}
BENCHMARK(BM_KernelPlaneBatchCount)->Apply(target_args);

/// The same batch, one plane per pass (count_near_plane per hypothesis).
void BM_KernelPlaneBatchOneByOne(benchmark::State& state) {
    on_target(state, [&] {
        run_batch(state, Index(state.range(1)), [](const float* x, const float* y, const float* z, Index m, auto& counts) {
            for (std::size_t j = 0; j < kBatch; ++j) {
                const k::PlaneCoefficients& p = batch_planes()[j];
                counts[j] += k::count_near_plane(x, y, z, m, p.nx, p.ny, p.nz, p.d, kT);
            }
        });
    });
}
BENCHMARK(BM_KernelPlaneBatchOneByOne)->Apply(target_args);

#if SHAPESAC_KERNELS_X86
/// A plain four-planes-per-pass loop built for AVX-512 with FMA (-march=native here).
__attribute__((target("avx512f,avx512bw,avx512vl,avx512dq,fma"), noinline)) void native_count4(const float* x, const float* y,
                                                                                              const float* z, Index count,
                                                                                              const k::PlaneCoefficients* p,
                                                                                              float t, std::size_t* out) {
    std::uint32_t c0 = 0, c1 = 0, c2 = 0, c3 = 0;
    for (Index i = 0; i < count; ++i) {
        c0 += std::abs(x[i] * p[0].nx + y[i] * p[0].ny + z[i] * p[0].nz + p[0].d) < t ? 1u : 0u;
        c1 += std::abs(x[i] * p[1].nx + y[i] * p[1].ny + z[i] * p[1].nz + p[1].d) < t ? 1u : 0u;
        c2 += std::abs(x[i] * p[2].nx + y[i] * p[2].ny + z[i] * p[2].nz + p[2].d) < t ? 1u : 0u;
        c3 += std::abs(x[i] * p[3].nx + y[i] * p[3].ny + z[i] * p[3].nz + p[3].d) < t ? 1u : 0u;
    }
    out[0] = c0;
    out[1] = c1;
    out[2] = c2;
    out[3] = c3;
}

void BM_KernelPlaneBatchNativeLoop(benchmark::State& state) {
    if (!k::supported(k::Target::Avx512) || !__builtin_cpu_supports("fma")) {
        state.SkipWithError("no AVX-512 + FMA");
        return;
    }
    run_batch(state, Index(state.range(0)), [](const float* x, const float* y, const float* z, Index m, auto& counts) {
        std::size_t block[4];
        for (std::size_t j = 0; j < kBatch; j += 4) {
            native_count4(x, y, z, m, batch_planes().data() + j, kT, block);
            for (std::size_t q = 0; q < 4; ++q) counts[j + q] += block[q];
        }
    });
}
BENCHMARK(BM_KernelPlaneBatchNativeLoop)->Arg(16384)->Arg(1000000);
#endif

// ---- the tabletop height band: points above a plane, in a box of its frame ----

/// Args: target, points. Items are points; about a quarter are kept.
void BM_KernelHeightBand(benchmark::State& state) {
    on_target(state, [&] {
        const Columns& c = columns();
        const std::size_t n = std::size_t(state.range(1));
        // The table z = 1 (rows of the identity), the band 1 cm to 30 cm above it, the box 2 m x 2 m.
        const k::HeightBand band{1.f, 0.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 0.f, 1.f, -1.f, 0.3f, 0.01f, 0.002f, -1.f, 1.f, -1.f, 1.f};
        for (auto _ : state) {
            float sum = 0.f;
            std::size_t kept = 0;
            k::for_each_in_band4(c.x.data(), c.y.data(), c.z.data(), n, band, [&](std::size_t, float tx, float ty) {
                sum += tx + ty;
                ++kept;
            });
            benchmark::DoNotOptimize(sum);
            benchmark::DoNotOptimize(kept);
        }
        state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
    });
}
BENCHMARK(BM_KernelHeightBand)->Apply(target_args);

// ---- cylinder residuals: the distance to a cylinder's surface, with and without the normal test ----

/// Unit normals for columns(), random directions.
const Columns& normal_columns() {
    static Columns c = [] {
        std::mt19937 rng(2);
        std::normal_distribution<float> g(0.f, 1.f);
        Columns out;
        for (std::size_t i = 0; i < columns().x.size(); ++i) {
            const float x = g(rng), y = g(rng), z = g(rng), len = std::sqrt(x * x + y * y + z * z);
            out.x.push_back(x / len);
            out.y.push_back(y / len);
            out.z.push_back(z / len);
        }
        return out;
    }();
    return c;
}

/// Args: target, points, 1 with the normal test (20 degrees) or 0, 1 bounded or 0.
/// Items are point evaluations.
void BM_KernelCylinderResiduals(benchmark::State& state) {
    on_target(state, [&] {
        const Columns& c = columns();
        const Columns& nrm = normal_columns();
        const Index n = Index(state.range(1));
        const bool normals = state.range(2) != 0;
        const float a = 1.f / std::sqrt(3.f), cos_max = std::cos(20.f * 3.14159265f / 180.f);
        const k::CylinderCoefficients cyl{0.1f, -0.2f, 1.f, a, a, -a, 0.5f, state.range(3) != 0, -1.f, 1.f};
        std::vector<float> out(kBlock);
        for (auto _ : state) {
            for (Index b = 0; b < n; b += kBlock) {
                const Index m = std::min(kBlock, n - b);
                if (normals)
                    k::cylinder_residuals_facing(c.x.data() + b, c.y.data() + b, c.z.data() + b, nrm.x.data() + b, nrm.y.data() + b,
                                                 nrm.z.data() + b, m, cyl, cos_max * cos_max, out.data());
                else
                    k::cylinder_residuals(c.x.data() + b, c.y.data() + b, c.z.data() + b, m, cyl, out.data());
            }
            benchmark::DoNotOptimize(out.data());
            benchmark::ClobberMemory();
        }
        state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
    });
}
BENCHMARK(BM_KernelCylinderResiduals)->Apply([](benchmark::internal::Benchmark* b) {
    for (const int mode : {0, 1, 2})  // unbounded, bounded, unbounded with normals
        for (int t = 0; t <= 3; ++t) b->Args({t, 16384, mode == 2 ? 1 : 0, mode == 1 ? 1 : 0});
});

}  // namespace

namespace {

// ---- the table plane's full-resolution band test: pixel runs against a plane ----

constexpr int kBandRun = 160;  // pixels per run: a quarter of a VGA row, as a table's blocks give

/// A point per pixel over the columns' points, a hole (-1) in one pixel of 50
/// (as on a Kinect frame's table), or none.
const std::vector<std::int32_t>& band_map(bool holes) {
    static const auto make = [](bool with_holes) {
        std::mt19937 rng(4);
        std::vector<std::int32_t> map(columns().x.size());
        std::int32_t next = 0;
        for (std::int32_t& j : map) j = with_holes && rng() % 50 == 0 ? -1 : next++;
        return map;
    };
    static const std::vector<std::int32_t> with_holes = make(true), without = make(false);
    return holes ? with_holes : without;
}

/// Runs of kBandRun pixels over n pixels; Map: the pixel map's runs, or the dense ones.
template <bool Map>
void run_band(benchmark::State& state) {
    on_target(state, [&] {
        const Columns& c = columns();
        const int n = int(state.range(1));
        const std::vector<std::int32_t>& map = band_map(true);
        const k::PlaneBandTest band{kNx, kNy, kNz, kD, kT};
        std::vector<Index> to(static_cast<std::size_t>(n));
        for (auto _ : state) {
            std::size_t kept = 0;
            for (int p = 0; p < n; p += kBandRun) {
                const int end = std::min(n, p + kBandRun);
                kept += Map ? k::append_near_mapped(c.x.data(), c.y.data(), c.z.data(), map.data(), p, end, band, to.data() + kept)
                            : k::append_near_dense(c.x.data(), c.y.data(), c.z.data(), 0, p, end, band, to.data() + kept);
            }
            benchmark::DoNotOptimize(kept);
            benchmark::ClobberMemory();
        }
        state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
    });
}

/// Args: target, pixels. Items are pixels; about a fifth of the points pass.
/// A cloud with a pixel map (a hole in one pixel of 50), and one without.
void BM_KernelPlaneBandMapped(benchmark::State& state) { run_band<true>(state); }
BENCHMARK(BM_KernelPlaneBandMapped)->Apply(target_args);

void BM_KernelPlaneBandDense(benchmark::State& state) { run_band<false>(state); }
BENCHMARK(BM_KernelPlaneBandDense)->Apply(target_args);

}  // namespace
