// Simulator sensor models: the measured depth noise follows sigma(z), the
// disparity quantisation steps, dropouts and range limits, determinism.
#include <shapesac/sim/dataset.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/fast_normal.hpp>
#include <shapesac/sim/lidar.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <set>

using namespace shapesac;
using namespace shapesac::sim;

namespace {

Scene fronto_parallel(double z) {
    Scene s;
    s.add(Primitive::plane(Eigen::Vector3d(0, 0, -1), z, ObjectClass::Wall));  // -z + z0 = 0
    return s;
}

}  // namespace

TEST_CASE("sim: fast normal samples have the moments of N(0, 1)") {
    Random rng(2024);
    const int n = 400000;
    double s1 = 0, s2 = 0, s4 = 0;
    int beyond2 = 0;
    for (int i = 0; i < n; ++i) {
        const double x = sim::detail::fast_normal(rng);
        s1 += x;
        s2 += x * x;
        s4 += x * x * x * x;
        beyond2 += std::abs(x) > 2.0;
    }
    CHECK(s1 / n == doctest::Approx(0.0).epsilon(0.01));  // |mean| < 0.01 (sd of the mean: 0.0016)
    CHECK(s2 / n == doctest::Approx(1.0).epsilon(0.01));
    CHECK(s4 / n == doctest::Approx(3.0).epsilon(0.03));
    CHECK(double(beyond2) / n == doctest::Approx(0.0455).epsilon(0.05));
    CHECK(sim::detail::inverse_normal_cdf(0.975) == doctest::Approx(1.959963984540054).epsilon(1e-12));
    CHECK(sim::detail::inverse_normal_cdf(0.001) == doctest::Approx(-3.090232306167813).epsilon(1e-12));
}

TEST_CASE("sim: measured Kinect depth noise matches sigma(z) = 1.425e-3 z^2 (Khoshelham & Elberink 2012)") {
    DepthCameraModel cam = DepthCameraModel::kinect_v1();
    cam.disparity_step = 0.0;  // noise only: quantisation would add step^2 / 12
    cam.millimetre_depth = false;
    cam.dropout_probability = 0.0;
    for (double z0 : {0.8, 1.5, 2.5, 4.0}) {
        Random rng(std::uint64_t(z0 * 100));
        const CameraFrame f = render(cam, fronto_parallel(z0), Eigen::Isometry3d::Identity(), rng);
        REQUIRE(f.cloud.size() > 300000);
        double s1 = 0, s2 = 0;
        for (Index k = 0; k < f.cloud.size(); ++k) {
            const double e = double(f.cloud.point(k).z()) - z0;
            s1 += e;
            s2 += e * e;
        }
        const double n = f.cloud.size(), mean = s1 / n, sd = std::sqrt(s2 / n - mean * mean);
        CAPTURE(z0);
        CHECK(std::abs(mean) < 4 * sd / std::sqrt(n) + 1e-6);
        CHECK(sd == doctest::Approx(1.425e-3 * z0 * z0).epsilon(0.02));
    }
}

TEST_CASE("sim: disparity quantisation gives depth steps of q z^2") {
    DepthCameraModel cam = DepthCameraModel::kinect_v1();
    cam.noise = DepthNoise{};
    cam.millimetre_depth = false;
    cam.dropout_probability = 0;
    // A slanted plane sweeps depths 2.0 .. 2.3 m; the distinct values are k-multiples in 1/z.
    const Eigen::Vector3d n = Eigen::Vector3d(0, -0.3, 1).normalized();
    Scene s;
    s.add(Primitive::plane(n, -n.dot(Eigen::Vector3d(0, 0, 2.15)), ObjectClass::Wall));
    Random rng(5);
    const CameraFrame f = render(cam, s, Eigen::Isometry3d::Identity(), rng);
    std::set<float> depths;
    for (Index k = 0; k < f.cloud.size(); ++k) depths.insert(f.cloud.point(k).z());
    REQUIRE(depths.size() > 10);
    std::vector<float> v(depths.begin(), depths.end());
    for (std::size_t i = 1; i < v.size(); ++i) {
        const double z = 0.5 * (v[i] + v[i - 1]);
        CHECK(double(v[i] - v[i - 1]) == doctest::Approx(cam.disparity_step * z * z).epsilon(0.01));
    }
    // The quantisation error is at most half a step.
    for (Index k = 0; k < f.cloud.size(); k += 101) {
        const double z = f.cloud.point(k).z(), t = f.true_depth[std::size_t(f.cloud.source_index(k))];
        CHECK(std::abs(z - t) <= 0.5 * cam.disparity_step * t * t * 1.01 + 1e-6);
    }
}

TEST_CASE("sim: dropouts, grazing incidence and range limits remove pixels") {
    DepthCameraModel cam = DepthCameraModel::kinect_v1().ideal();
    Random rng(9);
    cam.dropout_probability = 0.2;
    CameraFrame f = render(cam, fronto_parallel(2.0), Eigen::Isometry3d::Identity(), rng);
    CHECK(double(f.cloud.size()) / (640 * 480) == doctest::Approx(0.8).epsilon(0.01));
    cam.dropout_probability = 1.0;
    f = render(cam, fronto_parallel(2.0), Eigen::Isometry3d::Identity(), rng);
    CHECK(f.cloud.size() == 0);
    cam.dropout_probability = 0.0;
    f = render(cam, fronto_parallel(5.0), Eigen::Isometry3d::Identity(), rng);  // beyond 4.5 m
    CHECK(f.cloud.size() == 0);
    f = render(cam, fronto_parallel(0.4), Eigen::Isometry3d::Identity(), rng);  // closer than 0.5 m
    CHECK(f.cloud.size() == 0);
    // A floor seen at grazing angles: pixels beyond 85 deg incidence vanish.
    cam.max_incidence_deg = 85.0;
    Scene floor;
    floor.add(Primitive::plane(Eigen::Vector3d(0, -1, 0), 1.0, ObjectClass::Floor));  // y = 1 (1 m below, y down)
    f = render(cam, floor, Eigen::Isometry3d::Identity(), rng);
    REQUIRE(f.cloud.size() > 0);
    for (Index k = 0; k < f.cloud.size(); ++k) {
        const Eigen::Vector3d d = f.cloud.point(k).cast<double>().normalized();
        REQUIRE(std::abs(d.y()) >= std::cos(85.0 * 3.14159265358979323846 / 180) - 1e-6);
    }
}

TEST_CASE("sim: LiDAR range noise has the XT32's 0.5 cm sigma") {
    LidarModel lidar = LidarModel::hesai_xt32();
    lidar.shell = false;
    Scene s;
    s.add(Primitive::cylinder(Eigen::Isometry3d::Identity(), 5.0, 100.0, ObjectClass::Wall, false));  // 5 m around the sensor
    Random rng(4);
    const LidarFrame f = render(lidar, s, Eigen::Isometry3d::Identity(), rng);
    REQUIRE(f.cloud.size() == 32000u);
    double s2 = 0;
    for (Index k = 0; k < f.cloud.size(); ++k) {
        const double r = f.cloud.point(k).cast<double>().norm();
        const double t = f.true_range[std::size_t(f.cloud.source_index(k))];
        s2 += (r - t) * (r - t);
    }
    CHECK(std::sqrt(s2 / f.cloud.size()) == doctest::Approx(0.005).epsilon(0.03));
}

TEST_CASE("sim: the same seed renders identical frames, another seed does not") {
    const DatasetSample a = make_sample(DatasetKind::Tabletop, 77, 3, 10);
    const DatasetSample b = make_sample(DatasetKind::Tabletop, 77, 3, 10);
    const DatasetSample c = make_sample(DatasetKind::Tabletop, 78, 3, 10);
    REQUIRE(a.cloud.size() == b.cloud.size());
    CHECK(a.cloud.points() == b.cloud.points());
    CHECK(a.point_labels == b.point_labels);
    CHECK(a.depth_mm == b.depth_mm);
    CHECK(a.depth_mm != c.depth_mm);
    // Scene i does not depend on the dataset size (camera kinds).
    const DatasetSample d = make_sample(DatasetKind::Tabletop, 77, 3, 500);
    CHECK(a.depth_mm == d.depth_mm);
    const DatasetSample l1 = make_sample(DatasetKind::Lidar, 5, 9, 16);
    const DatasetSample l2 = make_sample(DatasetKind::Lidar, 5, 9, 16);
    CHECK(l1.cloud.points() == l2.cloud.points());
    CHECK(l1.truth.environment == "E_ramp_fast");
    CHECK_THROWS_AS(make_sample(DatasetKind::Lidar, 5, 16, 16), InvalidArgument);
    CHECK_THROWS_AS(dataset_kind_from_string("sonar"), InvalidArgument);
}
