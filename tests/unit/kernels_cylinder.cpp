// The cylinder's residuals (Cylinder::residuals) are the same bits wherever
// the output buffer lies, and the same as a plain scalar loop of the same
// float operations with correctly rounded square roots (IEEE sqrt is exact
// on every target, where an approximate packed sqrt is not), which in turn
// agree with the double-precision distances. The kernel behind them
// (kernels/cylinder_distance.hpp) gives the scalar reference's bits on every
// target the CPU runs.
#include <doctest/doctest.h>

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/kernels/cylinder_distance.hpp>
#include <shapesac/kernels/target.hpp>
#include <shapesac/models/circle2.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/sphere.hpp>
#include <shapesac/models/upright_cylinder.hpp>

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

// ---- the kernel (kernels/cylinder_distance.hpp) on every target ----

namespace {

namespace k = shapesac::kernels;

/// Every target this CPU runs, the scalar reference first.
std::vector<k::Target> cylinder_targets() {
    std::vector<k::Target> out;
    for (const k::Target t : {k::Target::Scalar, k::Target::Sse2, k::Target::Avx2, k::Target::Avx512})
        if (k::supported(t)) out.push_back(t);
    return out;
}

/// Restores the target the process started on when a case ends.
struct CylinderTargetGuard {
    k::Target saved = k::active_target();
    ~CylinderTargetGuard() { k::force_target(saved); }
};

/// Columns of points within a few millimetres of the surface, past its
/// ends, on its axis, and a NaN and an infinite coordinate; normals near the
/// angle limit (where the test decides on the last bits), NaN and infinite.
struct KernelColumns {
    std::vector<float> x, y, z, nx, ny, nz;
};

KernelColumns kernel_columns(std::size_t n, const k::CylinderCoefficients& c, float limit_rad, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.f, 1.f), angle(0.f, 6.2831853f);
    const Eigen::Vector3f a(c.ax, c.ay, c.az), p0(c.px, c.py, c.pz);
    const Eigen::Vector3f e1 = a.unitOrthogonal(), e2 = a.cross(e1);
    KernelColumns k;
    for (std::size_t i = 0; i < n; ++i) {
        const float phi = angle(rng), t = 0.08f * u(rng), rho = c.r + 0.004f * u(rng);
        const Eigen::Vector3f w = std::cos(phi) * e1 + std::sin(phi) * e2;
        const Eigen::Vector3f p = i % 97 == 5 ? Eigen::Vector3f(p0 + t * a) : Eigen::Vector3f(p0 + t * a + rho * w);
        // A normal at the limit angle from w, give or take a millionth of a radian.
        const float tilt = limit_rad * (1.f + 1e-6f * u(rng));
        const Eigen::Vector3f nrm = (std::cos(tilt) * w + std::sin(tilt) * a) * (u(rng) < 0.f ? -1.f : 1.f);
        k.x.push_back(p.x());
        k.y.push_back(p.y());
        k.z.push_back(p.z());
        k.nx.push_back(nrm.x());
        k.ny.push_back(nrm.y());
        k.nz.push_back(nrm.z());
    }
    if (n > 40) {
        k.x[11] = std::numeric_limits<float>::quiet_NaN();
        k.z[23] = std::numeric_limits<float>::infinity();
        k.ny[30] = std::numeric_limits<float>::quiet_NaN();
        k.nx[31] = std::numeric_limits<float>::infinity();
        k.nz[32] = -std::numeric_limits<float>::infinity();
    }
    return k;
}

/// The residuals of points [first, first + count) on the active target.
std::vector<float> kernel_residuals(const KernelColumns& p, std::size_t first, std::size_t count, const k::CylinderCoefficients& c,
                                    bool normals, float cos2) {
    std::vector<float> out(count + 1, -1.f);  // one more: nothing is written past count
    if (normals)
        k::cylinder_residuals_facing(p.x.data() + first, p.y.data() + first, p.z.data() + first, p.nx.data() + first, p.ny.data() + first,
                                     p.nz.data() + first, Index(count), c, cos2, out.data());
    else
        k::cylinder_residuals(p.x.data() + first, p.y.data() + first, p.z.data() + first, Index(count), c, out.data());
    return out;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

}  // namespace

TEST_CASE("kernels: cylinder residuals are the scalar reference's bits on every target") {
    const CylinderTargetGuard guard;
    const Eigen::Vector3f a = Eigen::Vector3f(0.2f, -0.72f, -0.66f).normalized();
    k::CylinderCoefficients c{0.05f, 0.09f, 0.79f, a.x(), a.y(), a.z(), 0.04f, false, -0.05f, 0.05f};
    const float limit = 0.35f, cos_max = std::cos(limit);
    const KernelColumns p = kernel_columns(1100, c, limit, 3);
    std::size_t rejected = 0, beyond = 0;
    for (const bool bounded : {false, true})
        for (const bool normals : {false, true}) {
            c.bounded = bounded;
            CAPTURE(bounded);
            CAPTURE(normals);
            for (const std::size_t first : {0, 1, 3})
                for (const std::size_t count : {0, 1, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 33, 100, 1000}) {
                    CAPTURE(first);
                    CAPTURE(count);
                    REQUIRE(k::force_target(k::Target::Scalar));
                    const std::vector<float> expected = kernel_residuals(p, first, count, c, normals, cos_max * cos_max);
                    CHECK(expected[count] == -1.f);
                    for (const k::Target target : cylinder_targets()) {
                        CAPTURE(k::name(target));
                        REQUIRE(k::force_target(target));
                        CHECK(same_bits(kernel_residuals(p, first, count, c, normals, cos_max * cos_max), expected));
                    }
                    if (first == 0 && count == 1000)
                        for (std::size_t i = 40; i < count; ++i) {
                            rejected += normals && std::isinf(expected[i]) ? 1 : 0;
                            beyond += bounded && !normals && expected[i] > 0.01f ? 1 : 0;
                        }
                }
        }
    // The inputs reach the cases they are for: normals on both sides of the
    // limit, points past the ends.
    CHECK(rejected > 300);
    CHECK(rejected < 1700);
    CHECK(beyond > 100);
    // A NaN normal is an outlier on every target (an infinite component
    // can give an infinite n.w, which passes: compared above bit for bit).
    for (const k::Target target : cylinder_targets()) {
        REQUIRE(k::force_target(target));
        CHECK(std::isinf(kernel_residuals(p, 0, 40, c, true, cos_max * cos_max)[30]));
    }
}

namespace {

/// The residuals of `model` over `points` written at `offset` floats past a
/// 64-byte boundary.
template <class Model>
std::vector<float> residuals_at(const Model& model, const shapesac::PointMatrix& points, std::size_t offset) {
    const Index n = points.rows();
    std::vector<float> buffer(std::size_t(n) + 32);
    float* base = buffer.data();
    while (reinterpret_cast<std::uintptr_t>(base) % 64 != 0) ++base;
    model.residuals(shapesac::view_of(points), 0, n, base + offset);
    return std::vector<float>(base + offset, base + offset + n);
}

/// Bitwise equality of two residual lists; counts the residuals that differ.
std::size_t bits_differ(const std::vector<float>& a, const std::vector<float>& b) {
    std::size_t differ = 0;
    for (std::size_t k = 0; k < a.size(); ++k) differ += std::memcmp(&a[k], &b[k], sizeof(float)) != 0;
    return differ;
}

template <class Model>
void check_offsets(const Model& model, const shapesac::PointMatrix& points) {
    const std::vector<float> at0 = residuals_at(model, points, 0);
    for (std::size_t offset = 1; offset < 8; ++offset) {
        CAPTURE(offset);
        CHECK(bits_differ(at0, residuals_at(model, points, offset)) == 0);
    }
}

}  // namespace

TEST_CASE("sphere, circle, upright cylinder and box residuals: the same bits at every output offset, exact square roots") {
    // The same approximate-sqrt defect as the cylinder's: these models took
    // Eigen's packed sqrt over their residual blocks.
    const CylinderCloud cloud = cylinder_cloud(1000, 23);
    const auto& p = cloud.points;
    const shapesac::Sphere<float> sphere(Eigen::Vector3f(0.05f, 0.09f, 0.79f), 0.06f);
    check_offsets(sphere, p);
    // And the sphere's residual is ||q| - r| with |q| rounded once from the
    // float sum of squares.
    const std::vector<float> r = residuals_at(sphere, p, 3);
    std::size_t off = 0;
    for (Index i = 0; i < p.rows(); ++i) {
        const float qx = p(i, 0) - 0.05f, qy = p(i, 1) - 0.09f, qz = p(i, 2) - 0.79f;
        const float want = std::abs(std::sqrt(qx * qx + qy * qy + qz * qz) - 0.06f);
        off += std::memcmp(&want, &r[std::size_t(i)], sizeof(float)) != 0;
    }
    CHECK(off == 0);
    const shapesac::Circle2<float> circle(Eigen::Vector2f(0.04f, 0.1f), 0.05f);
    check_offsets(circle, p);
    check_offsets(shapesac::UprightCylinder<float>(circle), p);
    check_offsets(shapesac::UprightCylinder<float>(circle, 0.75f, 0.82f), p);
    const Eigen::Matrix3f turn = Eigen::AngleAxisf(0.4f, Eigen::Vector3f(0.3f, 0.5f, 0.8f).normalized()).toRotationMatrix();
    check_offsets(shapesac::Cuboid<float>(Eigen::Vector3f(0.05f, 0.09f, 0.79f), turn, Eigen::Vector3f(0.06f, 0.04f, 0.09f)), p);
}
