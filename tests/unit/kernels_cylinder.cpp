// The cylinder's residuals (Cylinder::residuals) are the same bits wherever
// the output buffer lies, and the same as a plain scalar loop of the same
// float operations with correctly rounded square roots (IEEE sqrt is exact
// on every target, where an approximate packed sqrt is not), which in turn
// agree with the double-precision distances.
#include <doctest/doctest.h>

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/kernels/target.hpp>
#include <shapesac/models/cylinder.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using shapesac::Cylinder;
using shapesac::Index;
using shapesac::NormalAngleWithinDeg;

namespace {

/// Points scattered around the cylinder through (0.05, 0.09, 0.79) along
/// (0.2, -0.72, -0.66), radius 0.04 (a mug 1 m from the sensor), up to
/// 4 cm off its surface and past its ends; random unit normals.
struct CylinderCloud {
    shapesac::PointMatrix points, normals;
};

CylinderCloud cylinder_cloud(Index n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    CylinderCloud c;
    c.points.resize(n, 3);
    c.normals.resize(n, 3);
    for (Index i = 0; i < n; ++i) {
        c.points.row(i) << 0.05f + 0.1f * u(rng), 0.09f + 0.1f * u(rng), 0.79f + 0.1f * u(rng);
        Eigen::Vector3f m(u(rng), u(rng), u(rng));
        c.normals.row(i) = (m.norm() > 0.f ? m.normalized() : Eigen::Vector3f::UnitZ()).transpose();
    }
    return c;
}

template <class NormalTerm>
Cylinder<float, NormalTerm> mug(bool bounded) {
    const auto c = Cylinder<double>(Eigen::Vector3d(0.05, 0.09, 0.79), Eigen::Vector3d(0.2, -0.72, -0.66), 0.04);
    return (bounded ? c.with_extents(-0.05, 0.05) : c).template cast<float, NormalTerm>();
}

float max_of(float a, float b) { return a < b ? b : a; }

/// The residuals of c, one point at a time: the cross product's squared
/// norm, correctly rounded square roots, in the model's order of operations.
template <class NormalTerm>
SHAPESAC_KERNEL_SCALAR std::vector<float> scalar_residuals(const Cylinder<float, NormalTerm>& c, const CylinderCloud& cloud) {
    SHAPESAC_NO_CONTRACT
    const float px = c.point().x(), py = c.point().y(), pz = c.point().z();
    const float ax = c.axis().x(), ay = c.axis().y(), az = c.axis().z(), r = c.radius();
    const float cos_max = float(std::cos(NormalTerm::kMaxAngleRad));
    std::vector<float> out;
    for (Index i = 0; i < cloud.points.rows(); ++i) {
        const float qx = cloud.points(i, 0) - px, qy = cloud.points(i, 1) - py, qz = cloud.points(i, 2) - pz;
        const float cx = qy * az - qz * ay, cy = qz * ax - qx * az, cz = qx * ay - qy * ax;
        const float d2 = cx * cx + cy * cy + cz * cz;
        const float t = qx * ax + qy * ay + qz * az;
        const float radial = std::sqrt(d2) - r;
        float res = std::abs(radial);
        if (c.bounded()) {
            const float beyond = max_of(max_of(c.extent_min() - t, t - c.extent_max()), 0.f);
            res = std::sqrt(radial * radial + beyond * beyond);
        }
        if (NormalTerm::kEnabled) {
            const float nx = cloud.normals(i, 0), ny = cloud.normals(i, 1), nz = cloud.normals(i, 2);
            const float nw = nx * qx + ny * qy + nz * qz - t * (nx * ax + ny * ay + nz * az);
            res = max_of(res, nw * nw >= cos_max * cos_max * d2 ? 0.f : std::numeric_limits<float>::infinity());
        }
        out.push_back(res);
    }
    return out;
}

/// c's residuals written at each output offset 0..7 from a 64-byte boundary
/// are the scalar reference's bits.
template <class NormalTerm>
void check_offsets(const Cylinder<float, NormalTerm>& c, const CylinderCloud& cloud) {
    const auto view = shapesac::view_of(cloud.points, cloud.normals);
    const std::vector<float> expected = scalar_residuals(c, cloud);
    const std::size_t n = expected.size();
    std::vector<float> storage(n + 32);
    float* base = storage.data();
    while (reinterpret_cast<std::uintptr_t>(base) % 64 != 0) ++base;
    for (int offset = 0; offset < 8; ++offset) {
        CAPTURE(offset);
        std::fill(storage.begin(), storage.end(), -1.f);
        c.residuals(view, 0, Index(n), base + offset);
        std::size_t differ = 0;
        for (std::size_t i = 0; i < n; ++i) differ += std::memcmp(&expected[i], base + offset + i, sizeof(float)) != 0 ? 1 : 0;
        CHECK(differ == 0);
    }
}

}  // namespace

TEST_CASE("cylinder residuals: the same bits at every output offset, and those of a scalar loop with exact square roots") {
    const CylinderCloud cloud = cylinder_cloud(1000, 7);
    for (const bool bounded : {false, true}) {
        CAPTURE(bounded);
        check_offsets(mug<shapesac::IgnoreNormals>(bounded), cloud);
        check_offsets(mug<NormalAngleWithinDeg<20>>(bounded), cloud);
    }
    // The reference itself against the double-precision distances.
    const auto truth = Cylinder<double>(Eigen::Vector3d(0.05, 0.09, 0.79), Eigen::Vector3d(0.2, -0.72, -0.66), 0.04).with_extents(-0.05, 0.05);
    const std::vector<float> unbounded = scalar_residuals(mug<shapesac::IgnoreNormals>(false), cloud);
    const std::vector<float> bounded = scalar_residuals(mug<shapesac::IgnoreNormals>(true), cloud);
    for (Index i = 0; i < cloud.points.rows(); ++i) {
        const Eigen::Vector3d p = cloud.points.row(i).transpose().cast<double>();
        REQUIRE(std::abs(double(unbounded[std::size_t(i)]) - truth.distance(p)) < 1e-6);
        REQUIRE(std::abs(double(bounded[std::size_t(i)]) - truth.bounded_distance(p)) < 1e-6);
    }
}
