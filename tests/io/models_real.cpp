// Cylinder and cuboid models on real frames (skipped when ../shared/data/real
// is absent): the mug of PCL's cylinder-segmentation tutorial against PCL's
// published axis and radius, the cardboard box of pyRANSAC-3D (three faces,
// pairwise perpendicular), and PCL's segmented milk carton.
#include <doctest/doctest.h>
#include <support/real_data.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/ply.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/models/table_frame.hpp>
#include <shapesac/models/upright_cylinder.hpp>
#include <shapesac/spatial/normal_estimation.hpp>

#include <cmath>
#include <vector>

using namespace shapesac;

namespace {

double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))); }

/// Rows of `cloud` not in `sorted_indices`.
std::vector<Index> complement(Index n, const std::vector<Index>& sorted_indices) {
    std::vector<Index> out;
    std::size_t k = 0;
    for (Index i = 0; i < n; ++i) {
        if (k < sorted_indices.size() && sorted_indices[k] == i) {
            ++k;
            continue;
        }
        out.push_back(i);
    }
    return out;
}

PointCloud with_normals(const PointCloud& cloud, Index k) {
    spatial::KnnNormalOptions opt;
    opt.k = k;
    const auto est = spatial::estimate_normals(cloud, opt);
    return PointCloud(cloud.points(), est.normals);
}

}  // namespace

TEST_CASE("real: the mug of PCL's cylinder tutorial") {
    SHAPESAC_REQUIRE_REAL_FILE(path, "pcl/table_scene_mug_stereo_textured.pcd");
    const auto data = io::read_pcd(path);
    // The tutorial's pass-through: 0 < z < 1.5 m.
    std::vector<Index> keep;
    for (Index i = 0; i < data.cloud.size(); ++i)
        if (data.cloud.point(i).z() > 0.f && data.cloud.point(i).z() < 1.5f) keep.push_back(i);
    const PointCloud scene = with_normals(data.cloud.select(keep), 50);  // k = 50 as in the tutorial
    // The table: the largest plane.
    const auto table = Msac<Plane<float>>(ConsensusOptions(0.02)).fit(scene.view(), 1);
    REQUIRE(table.found());
    const PointCloud rest = scene.select(complement(scene.size(), table.inliers));
    // PCL's published mug: radius 0.0396, axis through (0.0452, 0.0925, 0.7902) along (0.205, -0.722, -0.661).
    const Eigen::Vector3d pcl_point(0.0452105, 0.0924601, 0.790215), pcl_axis = Eigen::Vector3d(0.20495, -0.721649, -0.661225).normalized();
    const double pcl_radius = 0.0396;
    const auto mug = Msac<Cylinder<float, NormalAngleWithinDeg<20>>>(ConsensusOptions(0.005)).fit(rest.view(), 1, RadiusRange(0.0, 0.1));
    REQUIRE(mug.found());
    const auto m = mug.model->cast<double, IgnoreNormals>();
    const double angle = line_angle(m.axis(), pcl_axis), offset = m.distance_to_axis(pcl_point), dr = m.radius() - pcl_radius;
    MESSAGE("mug: radius " << m.radius() * 1e3 << " mm (PCL 39.6), axis " << rad_to_deg(angle) << " deg from PCL's, PCL's axis point "
                           << offset * 1e3 << " mm from ours, " << mug.inlier_count() << " inliers at 5 mm (PCL: 8625 at 50 mm), length "
                           << m.length() * 1e3 << " mm, " << mug.elapsed_ms << " ms");
    // The mug stands on the table, so its axis is the table's normal. PCL's
    // published axis is 14 degrees off that normal (its tutorial fits with a
    // 5 cm threshold, more than the mug's radius, and predates the fixes to
    // its cylinder residual); ours, with 5 mm and |d - r|, is within a few
    // degrees of it. Radius and axis position agree with PCL's within 5 mm and 1.5 cm.
    const Eigen::Vector3d table_normal = table.model->normal().cast<double>();
    MESSAGE("axis to the table normal: ours " << rad_to_deg(line_angle(m.axis(), table_normal)) << " deg, PCL's "
                                              << rad_to_deg(line_angle(pcl_axis, table_normal)) << " deg");
    CHECK(line_angle(m.axis(), table_normal) < deg_to_rad(4.0));
    CHECK(angle < deg_to_rad(18.0));
    CHECK(offset < 0.015);
    CHECK(std::abs(dr) < 0.005);
    CHECK(mug.inlier_count() > 1000);

    // The same mug standing on the table: an upright cylinder in the table frame.
    const auto plane = Plane<double>::fit(scene.view(), table.inliers);
    REQUIRE(plane);
    const TableFrame frame = TableFrame::from_plane(plane->plane, -plane->centroid, pcl_point);
    const PointMatrix local = frame.to_table(rest.points());
    std::vector<Index> above;
    for (Eigen::Index i = 0; i < local.rows(); ++i)
        if (local(i, 2) > 0.01f && local(i, 2) < 0.3f && local.row(i).head<2>().norm() < 0.3f) above.push_back(Index(i));
    PointMatrix objects(Eigen::Index(above.size()), 3);
    for (std::size_t k = 0; k < above.size(); ++k) objects.row(Eigen::Index(k)) = local.row(above[k]);
    const auto up = Msac<UprightCylinder<float>>(ConsensusOptions(0.005)).fit(view_of(objects), 1, RadiusRange(0.02, 0.08));
    REQUIRE(up.found());
    const auto as_cyl = up.model->to_cylinder(frame.sensor_from_table()).cast<double>();
    MESSAGE("upright mug: radius " << up.model->radius() * 1e3 << " mm, height " << up.model->height() * 1e3 << " mm, axis "
                                   << rad_to_deg(line_angle(as_cyl.axis(), pcl_axis)) << " deg from PCL's, PCL's axis point "
                                   << as_cyl.distance_to_axis(pcl_point) * 1e3 << " mm away, " << up.inlier_count() << " inliers");
    CHECK(std::abs(up.model->radius() - m.radius()) < 0.005);
    CHECK(as_cyl.distance_to_axis(pcl_point) < 0.015);
    CHECK(as_cyl.distance_to_axis(m.point()) < 0.005);  // the general and the upright fit agree
}

TEST_CASE("real: the pyRANSAC-3D box shows three pairwise perpendicular faces") {
    SHAPESAC_REQUIRE_REAL_FILE(path, "pyransac3d/caixa.ply");
    const auto data = io::read_ply(path);
    const PointCloud& cloud = data.cloud;
    REQUIRE(cloud.size() > 40000);
    const Eigen::Vector3f lo = cloud.points().colwise().minCoeff(), hi = cloud.points().colwise().maxCoeff();
    const double diag = double((hi - lo).norm());
    const double t = 0.01 * diag;
    // Three planes, one after another, fitted independently (a tighter band,
    // so that a plane does not take in the neighbouring face's edge).
    std::vector<Eigen::Vector3d> normals;
    PointCloud remaining = cloud;
    for (int f = 0; f < 3; ++f) {
        const auto p = Msac<Plane<float>>(ConsensusOptions(0.4 * t)).fit(remaining.view(), Index(f + 1));
        REQUIRE(p.found());
        normals.push_back(p.model->normal().cast<double>());
        remaining = remaining.select(complement(remaining.size(), p.inliers));
    }
    // Sequential planes are only a cross-check (the first plane can take in a
    // strip of its neighbour, which tilts the next one): reported, and each
    // must be one of the box's faces (below).
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b)
            MESSAGE("sequential planes " << a << ", " << b << ": "
                                         << rad_to_deg(std::acos(std::min(1.0, std::abs(normals[std::size_t(a)].dot(normals[std::size_t(b)])))))
                                         << " deg");
    // The cuboid model: three faces; normals fitted independently (PCA) to the
    // points of each face are pairwise 90 +- 5 degrees apart (n1 · n2 ~ 0,
    // paper 003's erratum).
    const auto box = LoRansac<Cuboid<float>>(ConsensusOptions(t)).fit(cloud.view(), 7);
    REQUIRE(box.found());
    MESSAGE("caixa: diagonal " << diag << ", box extents " << box.model->extents().transpose() << ", faces seen "
                               << box.model->faces_seen() << ", perpendicularity error " << rad_to_deg(box.model->perpendicularity_error())
                               << " deg, " << box.inlier_count() << " / " << cloud.size() << " inliers, " << box.elapsed_ms << " ms");
    CHECK(box.model->faces_seen() == 3);
    CHECK(rad_to_deg(box.model->perpendicularity_error()) < 5.0);
    // Every independent plane is one of the box's faces.
    for (const auto& n : normals) {
        const double best = std::min(1.0, (box.model->rotation().cast<double>().transpose() * n).cwiseAbs().maxCoeff());
        CHECK(rad_to_deg(std::acos(best)) < 7.0);
    }
    CHECK(double(box.inlier_count()) > 0.7 * double(cloud.size()));
}

TEST_CASE("real: PCL's milk carton is a box") {
    SHAPESAC_REQUIRE_REAL_FILE(path, "pcl/milk.pcd");
    const auto data = io::read_pcd(path);
    const PointCloud cloud = with_normals(data.cloud, 16);
    REQUIRE(cloud.size() > 10000);
    const auto box = LoRansac<CuboidFromNormals<float>>(ConsensusOptions(0.005)).fit(cloud.view(), 3);
    REQUIRE(box.found());
    const Eigen::Vector3f e = box.model->extents();
    MESSAGE("milk: extents " << e.transpose() << " m, faces seen " << box.model->faces_seen() << ", perpendicularity error "
                             << rad_to_deg(box.model->perpendicularity_error()) << " deg, " << box.inlier_count() << " / " << cloud.size()
                             << " inliers, " << box.elapsed_ms << " ms");
    CHECK(box.model->faces_seen() >= 2);
    CHECK(rad_to_deg(box.model->perpendicularity_error()) < 5.0);
    CHECK(double(box.inlier_count()) > 0.6 * double(cloud.size()));
}
