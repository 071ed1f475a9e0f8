// The plane estimators on real frames recorded by others, against the values
// PCL publishes (../shared/data/real/MANIFEST.md). Skipped when absent.
#include <doctest/doctest.h>
#include <support/real_data.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/spatial/normal_estimation.hpp>

#include <cmath>
#include <vector>

using namespace shapesac;

namespace {
double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))) * 180.0 / 3.14159265358979323846;
}
/// PROSAC's quality: local flatness (minus the PCA curvature of 16
/// neighbours), which ranks points on planes first all over the frame. (Depth
/// alone ranks the nearest points first, a spatially clustered order that
/// lets PROSAC settle on whatever plane is nearest.)
std::vector<float> flatness_quality(const PointCloud& c) {
    const auto estimate = spatial::estimate_normals(c, spatial::KnnNormalOptions{16, std::nullopt});
    std::vector<float> q(c.size());
    for (Index i = 0; i < c.size(); ++i) q[i] = std::isfinite(estimate.curvature(i)) ? -estimate.curvature(i) : -1.f;
    return q;
}
}  // namespace

TEST_CASE("sac_plane_test.pcd: every estimator finds PCL's reference plane") {
    SHAPESAC_REQUIRE_REAL_FILE(path, "pcl/sac_plane_test.pcd");
    const auto data = io::read_pcd(path);
    REQUIRE(data.cloud.size() == 3283);
    // PCL's unit test: more than 2000 inliers at 0.03 m; unit normal (-0.555, -0.363, -0.748), d = 0.619.
    const Eigen::Vector3d reference_normal(-0.8964, -0.5868, -1.208);
    const double reference_offset = 1.0 / reference_normal.norm();
    const auto quality = flatness_quality(data.cloud);
    for (const Estimator e : all_estimators()) {
        const std::string name = to_string(e);
        CAPTURE(name);
        const auto r = fit_with<Plane<double>>(e, data.cloud, ConsensusOptions{0.03}, 1, NoConstraint{}, EstimatorInputs{&quality});
        REQUIRE(r.found());
        CHECK(r.inlier_count() > 2000);
        CHECK(angle_deg(r.model->normal(), reference_normal.normalized()) < 2.0);
        const Plane<double> oriented = r.model->normal().dot(reference_normal) < 0 ? r.model->flipped() : *r.model;
        CHECK(std::abs(oriented.offset() - reference_offset) < 0.02);
        MESSAGE(name << ": " << r.inlier_count() << " inliers, normal " << oriented.normal().transpose() << ", d " << oriented.offset());
    }
}

TEST_CASE("mug scene: the table within 1 degree of PCL's published plane") {
    SHAPESAC_REQUIRE_REAL_FILE(path, "pcl/table_scene_mug_stereo_textured.pcd");
    const auto data = io::read_pcd(path);
    // PCL's tutorial: pass-through z in [0, 1.5] m, then the plane at 3 cm:
    // (-0.0161854, 0.837724, 0.545855, -0.528787), 117,410 inliers.
    std::vector<Index> keep;
    for (Index i = 0; i < data.cloud.size(); ++i)
        if (data.cloud.point(i).z() >= 0.f && data.cloud.point(i).z() <= 1.5f) keep.push_back(i);
    const PointCloud near = data.cloud.select(keep);
    CHECK(near.size() == 139897);
    const Eigen::Vector3d reference(-0.0161854, 0.837724, 0.545855);
    const auto quality = flatness_quality(near);
    for (const Estimator e : {Estimator::Ransac, Estimator::Msac, Estimator::Mlesac, Estimator::Lmeds, Estimator::Prosac}) {
        const std::string name = to_string(e);
        CAPTURE(name);
        const auto r = fit_with<Plane<float>>(e, near, ConsensusOptions{0.03}, 7, NoConstraint{}, EstimatorInputs{&quality});
        REQUIRE(r.found());
        const Plane<double> p = r.model->cast<double>();
        const Plane<double> oriented = p.normal().dot(reference) < 0 ? p.flipped() : p;
        CHECK(angle_deg(oriented.normal(), reference) < 1.0);
        CHECK(std::abs(oriented.offset() - (-0.528787)) < 0.01);
        // PCL's tutorial scores with normals as well (normal distance weight 0.1),
        // which drops table points whose estimated normals are off; ours is the
        // pure distance, so it keeps about 7 % more of the same table.
        CHECK(double(r.inlier_count()) == doctest::Approx(117410).epsilon(0.10));
        MESSAGE(name << ": " << r.inlier_count() << " inliers, normal " << oriented.normal().transpose() << ", d " << oriented.offset());
    }
}
