// Shared by the engine fuzzers (fuzz_consensus, fuzz_hough_region,
// fuzz_spatial): turns the fuzzer's bytes into options and a point array.
//
// The bytes choose a point "shape" first, so that a short input already
// reaches the hostile cases of issue 12 (NaN, +-Inf, 1e30, denormals,
// duplicates, all points equal, collinear) and also real geometry (planes,
// cylinders, boxes) deep enough to exercise refits and local optimisation.
// Then up to a few "poison" writes overwrite single coordinates with special
// values. Every count is capped, so one input costs milliseconds, and
// running out of bytes reads zeros: every input is valid.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace shapesac::fuzz {

class Input {
public:
    Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

    std::uint8_t u8() { return at_ < size_ ? data_[at_++] : 0; }
    std::uint16_t u16() { return std::uint16_t(u8() | (std::uint16_t(u8()) << 8)); }
    /// A value in [0, n).
    std::size_t pick(std::size_t n) { return n <= 256 ? u8() % n : u16() % n; }
    bool flag() { return (u8() & 1) != 0; }
    /// Raw IEEE bits: NaN, Inf, denormals and huge values all come naturally.
    float raw_float() {
        std::uint32_t bits = 0;
        for (int k = 0; k < 4; ++k) bits |= std::uint32_t(u8()) << (8 * k);
        float f;
        std::memcpy(&f, &bits, sizeof f);
        return f;
    }
    /// A signed byte in [-1, 1).
    float unit() { return float(std::int8_t(u8())) / 128.f; }
    /// Length units from denormal to near FLT_MAX.
    float scale() {
        static constexpr float kScales[] = {1e-40f, 1e-30f, 1e-6f, 1e-3f, 0.01f, 0.1f, 1.f, 10.f, 1e3f, 1e15f, 1e30f, 1e38f};
        return kScales[pick(sizeof kScales / sizeof kScales[0])];
    }
    /// The special values issue 12 names.
    float special() {
        static const float kSpecial[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                                         -std::numeric_limits<float>::infinity(), 1e30f, -1e30f,
                                         std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::min() / 3.f,
                                         std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(), 0.f, -0.f};
        return kSpecial[pick(sizeof kSpecial / sizeof kSpecial[0])];
    }
    bool empty() const noexcept { return at_ >= size_; }

private:
    const std::uint8_t* data_;
    std::size_t size_;
    std::size_t at_ = 0;
};

/// Points and (analytic or byte-given) normals, possibly non-finite.
struct Points {
    PointMatrix xyz;
    PointMatrix normals;  ///< same rows; NaN where unknown
    int width = 0;        ///< > 0: meant as an organized frame of width x (rows / width)
};

/// Up to `max_points` points of a shape the bytes choose, then poison.
inline Points read_points(Input& in, Index max_points) {
    const std::size_t shape = in.pick(8);
    const Index n = std::min<Index>(max_points, Index(in.u8()) + Index(in.u8() % 2) * 256);
    const float s = in.scale();
    const Eigen::Vector3f offset(in.unit() * s * 4.f, in.unit() * s * 4.f, in.unit() * s * 4.f);
    Points p;
    p.xyz.resize(Eigen::Index(n), 3);
    p.normals.setConstant(Eigen::Index(n), 3, std::numeric_limits<float>::quiet_NaN());
    const auto set = [&](Index i, const Eigen::Vector3f& q, const Eigen::Vector3f& nrm) {
        p.xyz.row(Eigen::Index(i)) = (q + offset).transpose();
        p.normals.row(Eigen::Index(i)) = nrm.transpose();
    };
    const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    const auto byte_normal = [&] {
        const Eigen::Vector3f v(in.unit(), in.unit(), in.unit());
        return v.norm() > 0.f ? Eigen::Vector3f(v.normalized()) : nan;  // a zero vector is an unknown normal
    };
    switch (shape) {
        case 0:  // raw floats
            for (Index i = 0; i < n; ++i) set(i, {in.raw_float(), in.raw_float(), in.raw_float()}, byte_normal());
            break;
        case 1:  // bytes times a scale
            for (Index i = 0; i < n; ++i) set(i, Eigen::Vector3f(in.unit(), in.unit(), in.unit()) * s, byte_normal());
            break;
        case 2: {  // every point equal
            const Eigen::Vector3f q = Eigen::Vector3f(in.unit(), in.unit(), in.unit()) * s;
            const Eigen::Vector3f nrm = byte_normal();
            for (Index i = 0; i < n; ++i) set(i, q, nrm);
            break;
        }
        case 3: {  // collinear
            const Eigen::Vector3f d(in.unit(), in.unit(), in.unit());
            for (Index i = 0; i < n; ++i) set(i, d * (in.unit() * s), byte_normal());
            break;
        }
        case 4: {  // a few distinct points, each repeated (duplicates)
            Eigen::Vector3f q = Eigen::Vector3f::Zero(), nrm = nan;
            for (Index i = 0; i < n; ++i) {
                if (i % 4 == 0 || in.flag()) {
                    q = Eigen::Vector3f(in.unit(), in.unit(), in.unit()) * s;
                    nrm = byte_normal();
                }
                set(i, q, nrm);
            }
            break;
        }
        case 5: {  // a noisy plane (with its normal), some clutter
            const Eigen::Vector3f nrm = byte_normal();
            const Eigen::Vector3f normal = nrm.allFinite() ? nrm : Eigen::Vector3f::UnitZ();
            const Eigen::Vector3f u = normal.unitOrthogonal(), v = normal.cross(u);
            const float noise = float(in.u8() % 8) * 1e-3f;
            for (Index i = 0; i < n; ++i) {
                const std::uint8_t kind = in.u8();
                if (kind < 200)
                    set(i, (u * in.unit() + v * in.unit() + normal * noise * in.unit()) * s, normal);
                else
                    set(i, Eigen::Vector3f(in.unit(), in.unit(), in.unit()) * s, byte_normal());
            }
            break;
        }
        case 6: {  // a cylinder with its normals
            const Eigen::Vector3f nrm = byte_normal();
            const Eigen::Vector3f axis = nrm.allFinite() ? nrm : Eigen::Vector3f::UnitY();
            const Eigen::Vector3f u = axis.unitOrthogonal(), v = axis.cross(u);
            const float r = 0.05f + float(in.u8()) / 256.f;
            for (Index i = 0; i < n; ++i) {
                const float a = in.unit() * 3.14159265f, h = in.unit();
                const Eigen::Vector3f radial = u * std::cos(a) + v * std::sin(a);
                set(i, (radial * r + axis * h) * s, radial);
            }
            break;
        }
        default: {  // the faces of an axis-aligned box, with their normals
            const Eigen::Vector3f half(0.05f + float(in.u8()) / 256.f, 0.05f + float(in.u8()) / 256.f, 0.05f + float(in.u8()) / 256.f);
            for (Index i = 0; i < n; ++i) {
                const int face = int(in.u8() % 6), axis = face / 2;
                Eigen::Vector3f q(in.unit() * half.x(), in.unit() * half.y(), in.unit() * half.z());
                q[axis] = face % 2 ? half[axis] : -half[axis];
                Eigen::Vector3f nrm = Eigen::Vector3f::Zero();
                nrm[axis] = face % 2 ? 1.f : -1.f;
                set(i, q * s, nrm);
            }
            break;
        }
    }
    // Poison: single coordinates (or normal components) overwritten by special values.
    const std::size_t poison = n > 0 ? in.u8() % 8 : 0;
    for (std::size_t k = 0; k < poison; ++k) {
        const auto row = Eigen::Index(in.pick(std::size_t(n)));
        const std::uint8_t where = in.u8();
        const float value = in.special();
        if (where & 8)
            p.normals(row, where % 3) = value;
        else
            p.xyz(row, where % 3) = value;
    }
    // An organized layout: width is a divisor-ish choice; the engines that need it use it.
    const int w = 1 + int(in.u8() % 32);
    p.width = n > 0 && n % Index(w) == 0 ? w : 0;
    return p;
}

/// Aborts (a fuzzer finding) when `ok` is false: a silently wrong result.
inline void expect(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
        std::abort();
    }
}

/// Result invariants shared by every engine: inliers strictly ascending and in range.
template <class Indices>
inline void expect_ascending_below(const Indices& inliers, Index n) {
    for (std::size_t k = 0; k < inliers.size(); ++k) {
        expect(inliers[k] < n, "inlier index out of range");
        expect(k == 0 || inliers[k - 1] < inliers[k], "inliers not strictly ascending");
    }
}

}  // namespace shapesac::fuzz
