// The SIMD kernels (include/shapesac/kernels/) against their scalar
// references, on every target this CPU runs: the same counts, bits, indices
// and residuals to the bit. The inputs put many points within an ulp or two
// of the threshold, where a reordered or fused (FMA) evaluation would flip.
#include <doctest/doctest.h>

#include <shapesac/kernels/bit_mask.hpp>
#include <shapesac/kernels/finite_scan.hpp>
#include <shapesac/kernels/narrow_columns.hpp>
#include <shapesac/kernels/height_band.hpp>
#include <shapesac/kernels/plane_batch.hpp>
#include <shapesac/kernels/plane_band.hpp>
#include <shapesac/kernels/plane_distance.hpp>
#include <shapesac/kernels/plane_moments.hpp>
#include <shapesac/kernels/surface_facing.hpp>
#include <shapesac/kernels/truncated_square.hpp>
#include <shapesac/kernels/voxel_keys.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace k = shapesac::kernels;
using shapesac::Index;

namespace {

/// Columns of n points near the plane z = 0.3 x - 0.2 y + 0.1 (distance
/// about +-t, so the count decides on the last bits), a few NaN and +inf.
// The plane z = 0.3 x - 0.2 y + 0.1 as |n . p + d| with |n| = 1.
const float kNorm = std::sqrt(0.3f * 0.3f + 0.2f * 0.2f + 1.f);
const float kNx = 0.3f / kNorm, kNy = -0.2f / kNorm, kNz = -1.f / kNorm, kD = 0.1f / kNorm;

struct Columns {
    std::vector<float> x, y, z;
};

Columns near_threshold_columns(std::size_t n, float t, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-3.f, 3.f), side(-1.f, 1.f);
    Columns c;
    for (std::size_t i = 0; i < n; ++i) {
        const float x = u(rng), y = u(rng);
        const float off = (side(rng) < 0 ? -t : t) * kNorm;
        c.x.push_back(x);
        c.y.push_back(y);
        c.z.push_back(0.3f * x - 0.2f * y + 0.1f + off * (1.f + 1e-6f * side(rng)));
    }
    if (n > 10) {
        c.x[3] = std::numeric_limits<float>::quiet_NaN();
        c.z[7] = std::numeric_limits<float>::infinity();
    }
    return c;
}

/// Every target this CPU runs, the scalar reference first.
std::vector<k::Target> targets() {
    std::vector<k::Target> out;
    for (const k::Target t : {k::Target::Scalar, k::Target::Sse2, k::Target::Avx2, k::Target::Avx512})
        if (k::supported(t)) out.push_back(t);
    return out;
}

/// Restores the target the process started on when a case ends.
struct TargetGuard {
    k::Target saved = k::active_target();
    ~TargetGuard() { k::force_target(saved); }
};

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    // memcmp must not see the null data() of an empty vector.
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

}  // namespace

TEST_CASE("kernels: force_target refuses a target the CPU does not run and keeps the active one") {
    const TargetGuard guard;
    CHECK(k::supported(k::Target::Scalar));
    CHECK(k::force_target(k::Target::Scalar));
    CHECK(k::active_target() == k::Target::Scalar);
    for (const k::Target t : {k::Target::Sse2, k::Target::Avx2, k::Target::Avx512})
        if (!k::supported(t)) {
            CHECK_FALSE(k::force_target(t));
            CHECK(k::active_target() == k::Target::Scalar);
        }
    CHECK(k::best_target() == targets().back());
}

TEST_CASE("kernels: plane count and residuals are identical on every target") {
    const TargetGuard guard;
    const float t = 0.02f;
    for (const std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(33), std::size_t(2053)}) {
        const Columns c = near_threshold_columns(n, t, std::uint32_t(n) + 1u);
        std::vector<float> reference(n);
        k::scalar::plane_residuals(c.x.data(), c.y.data(), c.z.data(), Index(n), kNx, kNy, kNz, kD, reference.data());
        std::size_t below = 0;
        for (const float r : reference) below += r < t ? 1u : 0u;
        REQUIRE(k::scalar::count_near_plane(c.x.data(), c.y.data(), c.z.data(), Index(n), kNx, kNy, kNz, kD, t) == below);
        if (n == 2053) {
            CHECK(below > n / 4);  // the inputs straddle the threshold
            CHECK(below < 3 * n / 4);
        }
        for (const k::Target target : targets()) {
            CAPTURE(k::name(target));
            CAPTURE(n);
            REQUIRE(k::force_target(target));
            std::vector<float> r(n);
            k::plane_residuals(c.x.data(), c.y.data(), c.z.data(), Index(n), kNx, kNy, kNz, kD, r.data());
            CHECK(same_bits(r, reference));
            CHECK(k::count_near_plane(c.x.data(), c.y.data(), c.z.data(), Index(n), kNx, kNy, kNz, kD, t) == below);
        }
    }
}

TEST_CASE("kernels: MSAC's truncated squares are the same sum on every target, from the buffer and fused") {
    const TargetGuard guard;
    const float t = 0.02f, t2 = t * t;
    for (const std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(15), std::size_t(16), std::size_t(33), std::size_t(2053)}) {
        const Columns c = near_threshold_columns(n, t, std::uint32_t(n) + 7u);
        std::vector<float> r(n);
        k::scalar::plane_residuals(c.x.data(), c.y.data(), c.z.data(), Index(n), kNx, kNy, kNz, kD, r.data());
        // The definition, in double: every term min(r^2, t^2), NaN and inf at t^2.
        double exact = 0;
        std::size_t below = 0;
        for (const float v : r) {
            const float q = v * v;
            exact += double(q < t2 ? q : t2);
            below += v < t ? 1u : 0u;
        }
        const k::TruncatedSquares reference = k::scalar::truncated_squares(r.data(), Index(n), t, t2);
        CAPTURE(n);
        CHECK(reference.inliers == below);
        CHECK(double(reference.cost) == doctest::Approx(exact).epsilon(1e-5));
        for (const k::Target target : targets()) {
            CAPTURE(k::name(target));
            REQUIRE(k::force_target(target));
            const auto buffered = k::truncated_squares(r.data(), Index(n), t, t2);
            const auto fused = k::plane_truncated_squares(c.x.data(), c.y.data(), c.z.data(), Index(n), kNx, kNy, kNz, kD, t, t2);
            // Bit for bit: the fixed lane order is the point of the kernel.
            CHECK(std::memcmp(&buffered.cost, &reference.cost, sizeof(float)) == 0);
            CHECK(std::memcmp(&fused.cost, &reference.cost, sizeof(float)) == 0);
            CHECK(buffered.inliers == below);
            CHECK(fused.inliers == below);
        }
    }
}

TEST_CASE("kernels: the plane refit's moment lanes are the scalar reference's bit for bit, on every target") {
    const TargetGuard guard;
    const float t = 0.02f;
    const std::size_t n = 2048;
    Columns c = near_threshold_columns(n, t, 11u);
    c.x[3] = 0.5f;  // the refit sees finite clouds only
    c.z[7] = 0.5f;
    std::vector<float> r(n);
    k::scalar::plane_residuals(c.x.data(), c.y.data(), c.z.data(), Index(n), kNx, kNy, kNz, kD, r.data());
    // A frame whose third row is the plane's normal, about the first point.
    const k::MomentFrame f{{0.9f, 0.1f, 0.2f, -0.1f, 0.95f, 0.05f, kNx, kNy, kNz}, c.x[0], c.y[0], c.z[0], 0.001f};
    float reference[k::kMomentSums][k::kMomentLanes] = {};
    k::scalar::moment_lanes(c.x.data(), c.y.data(), c.z.data(), 1, r.data(), std::ptrdiff_t(n), t, f, reference);
    std::size_t below = 0;
    for (std::size_t i = 0; i < n; ++i) below += r[i] < t ? 1u : 0u;
    float count = 0;
    for (int lane = 0; lane < k::kMomentLanes; ++lane) count += reference[9][lane];
    CHECK(std::size_t(count) == below);
    CHECK(below > n / 4);
    for (const k::Target target : targets()) {
        CAPTURE(k::name(target));
        REQUIRE(k::force_target(target));
        float acc[k::kMomentSums][k::kMomentLanes] = {};
        k::moment_lanes(c.x.data(), c.y.data(), c.z.data(), r.data(), std::ptrdiff_t(n), t, f, acc);
        CHECK(std::memcmp(acc, reference, sizeof acc) == 0);
        // The fused form computes the same residuals in the same pass.
        float fused[k::kMomentSums][k::kMomentLanes] = {};
        k::moment_lanes_fused(c.x.data(), c.y.data(), c.z.data(), std::ptrdiff_t(n), k::PlaneOfMoments{kNx, kNy, kNz, kD}, t, f, fused);
        CHECK(std::memcmp(fused, reference, sizeof fused) == 0);
    }
    float fused_reference[k::kMomentSums][k::kMomentLanes] = {};
    k::scalar::moment_lanes_fused(c.x.data(), c.y.data(), c.z.data(), std::ptrdiff_t(n), k::PlaneOfMoments{kNx, kNy, kNz, kD}, t, f,
                                  fused_reference);
    CHECK(std::memcmp(fused_reference, reference, sizeof fused_reference) == 0);
}

TEST_CASE("kernels: float64 rows narrow into the scalar reference's float32 columns and non-finite count, on every target") {
    const TargetGuard guard;
    // 8-row steps and a tail (n not a multiple of 8); values that round
    // differently from truncation, NaN and infinities, and doubles beyond
    // float's range (which become infinite, so their rows count as non-finite).
    const std::ptrdiff_t n = 1003;
    std::mt19937 rng(5u);
    std::uniform_real_distribution<double> u(-4.0, 4.0);
    std::vector<double> rows(std::size_t(3 * n));
    for (double& v : rows) v = u(rng);
    rows[3 * 2 + 1] = std::numeric_limits<double>::quiet_NaN();
    rows[3 * 9 + 2] = -std::numeric_limits<double>::infinity();
    rows[3 * 17 + 0] = 1e300;                     // overflows float
    rows[3 * 17 + 1] = std::numeric_limits<double>::infinity();  // same row: counted once
    rows[3 * 1001 + 0] = std::numeric_limits<double>::quiet_NaN();  // in the tail
    rows[3 * 40 + 2] = 3.4028234663852886e+38;    // FLT_MAX itself: finite
    const std::size_t expected_bad = 4;
    const std::size_t m = std::size_t(n);
    std::vector<float> rx(m), ry(m), rz(m);
    CHECK(k::scalar::narrow_columns(rows.data(), n, rx.data(), ry.data(), rz.data()) == expected_bad);
    CHECK(rx[5] == static_cast<float>(rows[15]));
    CHECK(ry[5] == static_cast<float>(rows[16]));
    CHECK(rz[5] == static_cast<float>(rows[17]));
    for (const k::Target target : targets()) {
        CAPTURE(k::name(target));
        REQUIRE(k::force_target(target));
        std::vector<float> x(m, -1.f), y(m, -1.f), z(m, -1.f);
        CHECK(k::narrow_columns(rows.data(), n, x.data(), y.data(), z.data()) == expected_bad);
        CHECK(same_bits(x, rx));
        CHECK(same_bits(y, ry));
        CHECK(same_bits(z, rz));
        // Fewer rows than one vector step: the tail alone.
        std::vector<float> sx(5), sy(5), sz(5);
        CHECK(k::narrow_columns(rows.data(), 5, sx.data(), sy.data(), sz.data()) == 1);
        CHECK(same_bits(sx, std::vector<float>(rx.begin(), rx.begin() + 5)));
    }
}

TEST_CASE("kernels: the finite scan finds one NaN or infinity anywhere in a block, on every target") {
    const TargetGuard guard;
    const std::ptrdiff_t n = 3 * 333;  // 31 whole 32-float steps and a tail of 3
    std::vector<float> v(static_cast<std::size_t>(n));
    for (std::ptrdiff_t i = 0; i < n; ++i) v[std::size_t(i)] = float(i) * 0.37f - 100.f;
    v[17] = 3.40282347e+38f;  // FLT_MAX and the smallest subnormal are finite
    v[18] = 1e-45f;
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                         -std::numeric_limits<float>::infinity()};
    for (const k::Target target : targets()) {
        CAPTURE(k::name(target));
        REQUIRE(k::force_target(target));
        CHECK_FALSE(k::any_non_finite(v.data(), n));
        CHECK_FALSE(k::any_non_finite(v.data(), 0));
        // Each position class: the first lane, inside a step, the step's last float, the tail.
        for (const std::ptrdiff_t at : {std::ptrdiff_t(0), std::ptrdiff_t(45), std::ptrdiff_t(991), n - 1}) {
            for (const float b : bad) {
                std::vector<float> w = v;
                w[std::size_t(at)] = b;
                CAPTURE(at);
                CHECK(k::any_non_finite(w.data(), n));
                CHECK(k::any_non_finite(w.data(), n) == k::scalar::any_non_finite(w.data(), n));
                CHECK_FALSE(k::any_non_finite(w.data(), at));  // the bad value just past the end
            }
        }
    }
}

TEST_CASE("kernels: four planes per pass count what the one-plane reference counts, on every target") {
    const TargetGuard guard;
    const float t = 0.02f;
    // The test plane and five tilted or shifted by a few ulps to a few mm, so
    // every plane's count decides on points at its threshold.
    const std::vector<k::PlaneCoefficients> planes{{kNx, kNy, kNz, kD},
                                                   {kNx, kNy, kNz, std::nextafter(kD, 1.f)},
                                                   {kNx, kNy, kNz, kD + 0.003f},
                                                   {std::nextafter(kNx, 1.f), kNy, kNz, kD},
                                                   {kNx, kNy * 0.999f, kNz, kD - 0.01f},
                                                   {kNx, kNy, std::nextafter(kNz, 0.f), kD}};
    for (const std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(33), std::size_t(2053)}) {
        const Columns c = near_threshold_columns(n, t, std::uint32_t(n) + 7u);
        std::vector<std::size_t> reference;
        for (const k::PlaneCoefficients& p : planes)
            reference.push_back(k::scalar::count_near_plane(c.x.data(), c.y.data(), c.z.data(), Index(n), p.nx, p.ny, p.nz, p.d, t));
        if (n == 2053) {
            CHECK(reference[0] != reference[2]);  // the planes differ in what they count
            CHECK(reference[0] > n / 8);
        }
        std::vector<std::size_t> four(4);
        k::scalar::count_near_planes4(c.x.data(), c.y.data(), c.z.data(), Index(n), planes.data(), t, four.data());
        CHECK(four == std::vector<std::size_t>(reference.begin(), reference.begin() + 4));
        for (const k::Target target : targets()) {
            CAPTURE(k::name(target));
            CAPTURE(n);
            REQUIRE(k::force_target(target));
            std::fill(four.begin(), four.end(), std::size_t(0));
            k::count_near_planes4(c.x.data(), c.y.data(), c.z.data(), Index(n), planes.data(), t, four.data());
            CHECK(four == std::vector<std::size_t>(reference.begin(), reference.begin() + 4));
            std::vector<std::size_t> all(planes.size());
            k::count_near_planes(c.x.data(), c.y.data(), c.z.data(), Index(n), planes.data(), planes.size(), t, all.data());
            CHECK(all == reference);
        }
    }
}

TEST_CASE("kernels: bit mask and its indices match the scalar references") {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (const Index n : {Index(1), Index(63), Index(64), Index(200), Index(1000)}) {
        std::vector<float> r(n);
        for (float& v : r) v = u(rng);
        r[0] = std::numeric_limits<float>::quiet_NaN();
        const std::size_t words = (n + 63) / 64;
        std::vector<std::uint64_t> a(words), b(words);
        const Index ca = k::mark_below(r.data(), n, 0.4f, a.data()), cb = k::scalar::mark_below(r.data(), n, 0.4f, b.data());
        CAPTURE(n);
        CHECK(ca == cb);
        CHECK(a == b);
        std::vector<Index> ia(n + 16), ib(n + 16);
        CHECK(k::expand_mask(a.data(), n, 100, ia.data()) == ca);
        CHECK(k::scalar::expand_mask(a.data(), n, 100, ib.data()) == ca);
        ia.resize(ca);
        ib.resize(ca);
        CHECK(ia == ib);
        for (const Index i : ia) CHECK(r[i - 100] < 0.4f);
    }
    // Dense and sparse words, and bits set beyond `count` in the last word
    // (a caller's stale tail): those must not be expanded.
    const std::vector<std::uint64_t> words = {~std::uint64_t(0), 0, 0x8000000000000001ull, 0x5555aaaa0000ffffull, ~std::uint64_t(0)};
    for (const Index n : {Index(64), Index(129), Index(200), Index(256), Index(300), Index(320)}) {
        std::vector<Index> ia(n + 16), ib(n + 16);
        const Index ca = k::expand_mask(words.data(), n, 7, ia.data()), cb = k::scalar::expand_mask(words.data(), n, 7, ib.data());
        CAPTURE(n);
        REQUIRE(ca == cb);
        ia.resize(ca);
        ib.resize(cb);
        CHECK(ia == ib);
        CHECK(ia.back() < 7 + n);
    }
}

TEST_CASE("kernels: the four-point plane band matches the scalar reference") {
    const Columns c = near_threshold_columns(400, 0.02f, 9);
    const k::PlaneBandTest band{kNx, kNy, kNz, kD, 0.02f};
    std::size_t passed = 0;
    for (Index j0 = 0; j0 + 4 <= 400; j0 += 4) {
        Index a[4], b[4];
        const std::size_t na = k::append_near4(c.x.data(), c.y.data(), c.z.data(), j0, band, a);
        const std::size_t nb = k::scalar::append_near4(c.x.data(), c.y.data(), c.z.data(), j0, band, b);
        REQUIRE(na == nb);
        for (std::size_t q = 0; q < na; ++q) CHECK(a[q] == b[q]);
        passed += na;
    }
    CHECK(passed > 50);
    CHECK(passed < 350);
    const std::int32_t runs[][4] = {{4, 5, 6, 7}, {4, 5, 7, 8}, {-1, 0, 1, 2}, {0, 1, 2, 3}, {9, 10, 11, -1}};
    for (const auto& m : runs) CHECK(k::consecutive4(m) == k::scalar::consecutive4(m));
    CHECK(k::consecutive4(runs[0]));
    CHECK_FALSE(k::consecutive4(runs[1]));
}

TEST_CASE("kernels: the height band and box pick the scalar reference's points") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.f, 1.f), depth(0.5f, 3.f);
    const std::size_t n = 1003;
    std::vector<float> X(n), Y(n), Z(n);
    for (std::size_t i = 0; i < n; ++i) {
        X[i] = u(rng);
        Y[i] = u(rng);
        Z[i] = depth(rng);
    }
    const k::HeightBand band{0.9f, 0.1f, 0.2f, 0.05f, -0.1f, 0.95f, 0.3f, -0.02f, 0.2f, -0.3f, 0.4f, -0.6f,
                             0.4f,  0.01f, 0.002f, -0.5f, 0.6f, -0.4f, 0.7f};
    std::vector<std::size_t> b;
    std::vector<float> pb;
    const std::size_t kb = k::scalar::for_each_in_band4(X.data(), Y.data(), Z.data(), n, band, [&](std::size_t i, float tx, float ty) {
        b.push_back(i);
        pb.push_back(tx);
        pb.push_back(ty);
    });
    CHECK(kb == n - n % 4);
    CHECK(b.size() > 10);
    CHECK(b.size() < n / 2);
    const TargetGuard guard;
    for (const k::Target target : targets()) {
        CAPTURE(k::name(target));
        REQUIRE(k::force_target(target));
        // n and a shorter count that leaves a four-point step after the eight-point ones.
        for (const std::size_t m : {n, std::size_t(1003 - 7)}) {
            CAPTURE(m);
            std::vector<std::size_t> a, want;
            std::vector<float> pa, pwant;
            for (std::size_t j = 0; j < b.size(); ++j)
                if (b[j] < m - m % 4) {
                    want.push_back(b[j]);
                    pwant.push_back(pb[2 * j]);
                    pwant.push_back(pb[2 * j + 1]);
                }
            const std::size_t ka = k::for_each_in_band4(X.data(), Y.data(), Z.data(), m, band, [&](std::size_t i, float tx, float ty) {
                a.push_back(i);
                pa.push_back(tx);
                pa.push_back(ty);
            });
            CHECK(ka == m - m % 4);
            CHECK(a == want);
            CHECK(same_bits(pa, pwant));
        }
    }
}

TEST_CASE("kernels: the surface-facing test on four pixels matches the scalar one per pixel") {
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> u(-0.05f, 0.05f), hole(0.f, 1.f);
    const std::size_t w = 40, h = 12, n = w * h;
    std::vector<float> x(n), y(n), z(n);
    for (std::size_t r = 0; r < h; ++r)
        for (std::size_t c = 0; c < w; ++c) {
            const std::size_t i = r * w + c;
            const bool gap = hole(rng) < 0.15f;
            const float nan = std::numeric_limits<float>::quiet_NaN();
            x[i] = gap ? nan : 0.01f * float(c) + u(rng) * 0.1f;
            y[i] = gap ? nan : 0.01f * float(r);
            z[i] = gap ? nan : 1.f + u(rng) + (c > 25 ? 0.5f : 0.f);  // a depth edge
        }
    const k::facing::Images im{x.data(), y.data(), z.data(), 0.f, 0.f, 1.f, 0.8f * 0.8f};
    int passing = 0, failing = 0;
    for (std::size_t r = 2; r + 2 < h; ++r)
        for (std::size_t c = 2; c + 4 + 2 <= w; c += 4) {
            const std::size_t i = r * w + c;
            for (const std::size_t span : {std::size_t(1), std::size_t(2)}) {
                const int bits = k::facing::faces_at4(im, i, span, span * w);
                for (std::size_t lane = 0; lane < 4; ++lane) {
                    const bool one = k::facing::faces_at(im, i + lane, span, span * w);
                    CHECK(((bits >> lane) & 1) == int(one));
                    (one ? passing : failing) += 1;
                }
            }
        }
    CHECK(passing > 0);
    CHECK(failing > 0);
}

TEST_CASE("kernels: voxel indices, runs and ranges match the scalar references on every target") {
    const TargetGuard guard;
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> u(-4.f, 4.f);
    const std::size_t n = 1001;
    std::vector<float> x(n);
    for (float& v : x) v = u(rng);
    x[5] = 0.f;
    x[6] = -0.01f;   // exactly on a voxel edge, and just below one
    x[7] = 0.025f;
    const double inv = 1.0 / 0.01;
    std::vector<std::uint32_t> reference(n);
    k::scalar::voxel_offsets_int32(x.data(), n, inv, 77u, reference.data());
    CHECK(reference[5] == 0u - 77u);
    CHECK(reference[6] == std::uint32_t(-1) - 77u);
    CHECK(reference[7] == 2u - 77u);
    for (const k::Target target : targets()) {
        CAPTURE(k::name(target));
        REQUIRE(k::force_target(target));
        for (const std::size_t m : {std::size_t(0), std::size_t(3), n}) {
            std::vector<std::uint32_t> out(m);
            k::voxel_offsets_int32(x.data(), m, inv, 77u, out.data());
            CHECK(std::equal(out.begin(), out.end(), reference.begin()));
        }
    }
    std::vector<std::uint64_t> keys(n);
    for (std::size_t i = 0; i < n; ++i) keys[i] = (std::uint64_t(reference[i] + 77u + 1000u) << 10) | (i & 1023u);
    std::sort(keys.begin(), keys.end());
    for (const std::size_t m : {std::size_t(1), std::size_t(2), std::size_t(9), n}) {
        CAPTURE(m);
        CHECK(k::count_runs(keys.data(), m, 10) == k::scalar::count_runs(keys.data(), m, 10));
        float lo = 0, hi = 0, rlo = 0, rhi = 0;
        k::min_max(x.data(), m, lo, hi);
        k::scalar::min_max(x.data(), m, rlo, rhi);
        CHECK(lo == rlo);
        CHECK(hi == rhi);
    }
    CHECK(k::scalar::count_runs(keys.data(), n, 10) > 100);
}

// ---- the plane band over pixel runs (the table plane's full-resolution test) ----

namespace {

/// Pixel maps of `cols` pixels over the points from `first`: without holes,
/// with a few and with many holes (-1), and with the points out of pixel order.
std::vector<std::vector<std::int32_t>> band_maps(int cols, std::int32_t first, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<std::vector<std::int32_t>> maps;
    for (const float holes : {0.f, 0.03f, 0.3f}) {
        std::vector<std::int32_t> m(std::size_t(cols), -1);
        std::int32_t next = first;
        for (std::int32_t& j : m) j = u(rng) < holes ? -1 : next++;
        maps.push_back(m);
    }
    maps.push_back(maps[1]);
    std::reverse(maps.back().begin(), maps.back().end());
    return maps;
}

/// Tallies of one target's runs against the points the plain test keeps.
struct BandTally {
    std::size_t runs = 0, wrong = 0, overrun = 0, kept = 0, tested = 0;
};

/// Run [c_begin, c_begin + len) of `map`, and the dense run from `first`, on
/// the active target: `to` holds exactly one index per pixel, then a guard.
void check_band_run(const Columns& c, const k::PlaneBandTest& band, const std::vector<std::int32_t>& map, Index first, int c_begin,
                    int len, BandTally& tally) {
    constexpr Index kGuard = 0xDEADBEEFu;
    const int c_end = c_begin + len;
    std::vector<Index> want, want_dense;
    for (int p = c_begin; p < c_end; ++p) {
        const std::int32_t j = map[std::size_t(p)];
        if (j >= 0 && k::scalar::near_plane(c.x.data(), c.y.data(), c.z.data(), Index(j), band)) want.push_back(Index(j));
        if (k::scalar::near_plane(c.x.data(), c.y.data(), c.z.data(), first + Index(p), band)) want_dense.push_back(first + Index(p));
        tally.tested += std::size_t(j >= 0);
    }
    tally.kept += want.size();
    std::vector<Index> got(std::size_t(len) + 16, kGuard), got_dense(std::size_t(len) + 16, kGuard);
    const std::size_t n = k::append_near_mapped(c.x.data(), c.y.data(), c.z.data(), map.data(), c_begin, c_end, band, got.data());
    const std::size_t n_dense = k::append_near_dense(c.x.data(), c.y.data(), c.z.data(), first, c_begin, c_end, band, got_dense.data());
    for (std::size_t q = std::size_t(len); q < got.size(); ++q) tally.overrun += std::size_t(got[q] != kGuard || got_dense[q] != kGuard);
    got.resize(std::min(n, got.size()));
    got_dense.resize(std::min(n_dense, got_dense.size()));
    tally.wrong += std::size_t(got != want) + std::size_t(got_dense != want_dense);
    tally.runs += 2;
}

}  // namespace

TEST_CASE("kernels: the plane band over pixel runs keeps the points the plain test keeps, on every target") {
    // Points within an ulp or two of the threshold (a fused or reordered
    // distance flips some), NaN and infinite coordinates inside 16-point
    // steps, and points exactly on and just inside the edge of an axis plane's band.
    const float t = 0.02f;
    Columns c = near_threshold_columns(700, t, 13);
    c.y[101] = std::numeric_limits<float>::quiet_NaN();
    c.x[205] = -std::numeric_limits<float>::infinity();
    for (std::size_t i = 400; i < 700; i += 3) c.z[i] = (i % 2 ? t : std::nextafter(t, 0.f)) * (i % 4 < 2 ? 1.f : -1.f);
    const k::PlaneBandTest bands[] = {{kNx, kNy, kNz, kD, t}, {0.f, 0.f, 1.f, 0.f, t}};
    const TargetGuard guard;
    for (const k::Target target : targets()) {
        CAPTURE(k::name(target));
        REQUIRE(k::force_target(target));
        BandTally tally;
        for (const k::PlaneBandTest& band : bands)
            for (const std::int32_t first : {30, 450})
                for (const std::vector<std::int32_t>& map : band_maps(90, first, std::uint32_t(first)))
                    for (const int c_begin : {0, 1, 3, 6, 13})
                        for (int len = 0; c_begin + len <= 90; ++len) check_band_run(c, band, map, Index(first), c_begin, len, tally);
        CHECK(tally.wrong == 0);
        CHECK(tally.overrun == 0);
        // Both outcomes occur, or the comparison proves nothing.
        CHECK(tally.kept > tally.tested / 10);
        CHECK(tally.kept < tally.tested - tally.tested / 10);
    }
}
