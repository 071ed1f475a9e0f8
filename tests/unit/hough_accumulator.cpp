// The ball accumulator's cell layout and the (rho, theta, phi) conversions:
// cell areas as designed (property), every direction in exactly one cell and
// back within the cell's size, rho bins, sparse counts and touched-cell reset.
#include <doctest/doctest.h>
#include <support/rapidcheck_doctest.hpp>

#include <shapesac/hough/ball_accumulator.hpp>
#include <shapesac/hough/plane_parameters.hpp>
#include <shapesac/testing/generators.hpp>

#include <cmath>
#include <set>

using namespace shapesac;
using namespace shapesac::hough;

namespace {

double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

/// 1 - sin(u)/u for u = phi_step / 2: how far the ring-centre circumference
/// undercounts the ring's area.
double sinc_gap(double phi_step) {
    const double u = 0.5 * phi_step;
    return 1.0 - std::sin(u) / u;
}

BallOptions table_one() { return BallOptions{}; }

rc::Gen<BallOptions> ball_options(RingLayout layout) {
    return rc::gen::map(rc::gen::tuple(rc::gen::inRange<std::size_t>(2, 240), rc::gen::inRange<std::size_t>(1, 480),
                                       rc::gen::inRange<std::size_t>(1, 40)),
                        [layout](const std::tuple<std::size_t, std::size_t, std::size_t>& t) {
                            BallOptions o;
                            o.phi_num = std::get<0>(t);
                            o.theta_num = std::get<1>(t);
                            o.rho_num = std::get<2>(t);
                            o.rho_max = 5.0;
                            o.layout = layout;
                            return o;
                        });
}

}  // namespace

TEST_CASE("hough: paper 002 Eqs. 3-5 and the conversions to Plane") {
    CHECK((normal_from_angles(0.0, kPi / 2) - Eigen::Vector3d(1, 0, 0)).norm() < 1e-15);
    CHECK((normal_from_angles(kPi / 2, kPi / 2) - Eigen::Vector3d(0, 1, 0)).norm() < 1e-15);
    CHECK((normal_from_angles(1.234, 0.0) - Eigen::Vector3d(0, 0, 1)).norm() < 1e-15);
    CHECK((normal_from_angles(0.3, kPi) - Eigen::Vector3d(0, 0, -1)).norm() < 1e-15);

    // A plane with its normal toward the origin is flipped so that rho >= 0.
    const Plane<double> floor(Eigen::Vector3d(0, 0, 1), 0.145);  // z = -0.145 (paper 002's ground, r_s below the sensor)
    const SphericalPlane s = to_spherical(floor);
    CHECK(s.rho == doctest::Approx(0.145));
    CHECK(s.phi == doctest::Approx(kPi));
    const Plane<double> back = to_plane<double>(s);
    CHECK(back.angle_to(floor) < 1e-12);
    CHECK(back.distance(Eigen::Vector3d(3, -2, -0.145)) < 1e-12);
    CHECK(back.offset() == doctest::Approx(-0.145));  // n . p - rho = 0

    CHECK_THROWS_AS(to_plane<float>(SphericalPlane{-1.0, 0.0, 0.0}), InvalidArgument);
    CHECK_THROWS_WITH_AS(to_plane<float>(SphericalPlane{std::nan(""), 0.0, 0.0}), doctest::Contains("rho"), InvalidArgument);
    CHECK(wrap_azimuth(-1e-20) < kTwoPi);
    CHECK(wrap_azimuth(-kPi / 2) == doctest::Approx(1.5 * kPi));
}

TEST_CASE("hough: conversions round-trip (property)") {
    SHAPESAC_PROPERTY("to_plane(to_spherical(p)) is p, rho >= 0, angles in range", [] {
        const Plane<double> p = *shapesac::testing::gen::plane(10.0);
        const SphericalPlane s = to_spherical(p);
        RC_ASSERT(s.rho >= 0.0);
        RC_ASSERT(s.theta >= 0.0);
        RC_ASSERT(s.theta < kTwoPi);
        RC_ASSERT(s.phi >= 0.0);
        RC_ASSERT(s.phi <= kPi);
        const Plane<double> q = to_plane<double>(s);
        RC_ASSERT(q.angle_to(p) < 1e-9);
        RC_ASSERT(q.distance(p.origin_foot()) < 1e-9);
        RC_ASSERT(std::abs(s.rho - std::abs(p.offset())) < 1e-12);
        // Paper 001's elevation: psi = asin(n_z), and back.
        const ElevationPlane e = to_elevation(s);
        RC_ASSERT(std::abs(e.elevation - std::asin(q.normal().z())) < 1e-6);
        const SphericalPlane b = from_elevation(e);
        RC_ASSERT(std::abs(b.phi - s.phi) < 1e-12);
        RC_ASSERT(std::abs(b.theta - s.theta) < 1e-12);
    });
}

TEST_CASE("hough: Table I layout") {
    const BallLayout layout(table_one());
    CHECK(layout.rings() == 90);
    CHECK(layout.rho_cells() == 7);
    CHECK(layout.rho_step() == doctest::Approx(5.0 / 7.0));
    // Equatorial rings hold theta_num cells, polar rings a handful.
    CHECK(layout.ring_size(44) == 180);
    CHECK(layout.ring_size(45) == 180);
    CHECK(layout.ring_size(0) == 3);
    CHECK(layout.ring_size(89) == 3);
    // About (2/pi) theta_num phi_num directions.
    CHECK(layout.directions() == doctest::Approx(2.0 / kPi * 180 * 90).epsilon(0.01));
    CHECK(layout.cells() == layout.directions() * 7);
    // The rings partition the sphere.
    double total = 0.0;
    for (std::size_t i = 0; i < layout.rings(); ++i) total += layout.direction_area(i) * double(layout.ring_size(i));
    CHECK(total == doctest::Approx(4 * kPi).epsilon(1e-12));
    // Every cell within 1/(2 n) of the design area (17 % for the 3-cell polar caps, 0.3 % at the equator).
    for (std::size_t i = 0; i < layout.rings(); ++i)
        CHECK(std::abs(layout.direction_area(i) / layout.target_area() - 1.0) <= 0.5 / double(layout.ring_size(i)) + 1e-12);
    // Every centre maps back to its own cell, for all 72k cells.
    std::size_t mismatches = 0;
    for (Index c = 0; c < layout.cells(); ++c) {
        const auto back = layout.cell_of(layout.centre(c));
        mismatches += !(back && *back == c);
    }
    CHECK(mismatches == 0);
}

TEST_CASE("hough: the uniform array layout is not equal-area (the property can fail)") {
    BallOptions o = table_one();
    o.layout = RingLayout::Uniform;
    const BallLayout layout(o);
    CHECK(layout.directions() == 90 * 180);
    // A polar cell is 2 % of an equatorial one.
    CHECK(layout.direction_area(0) / layout.direction_area(45) < 0.03);
    CHECK(std::abs(layout.direction_area(0) / layout.target_area() - 1.0) > 0.5 / double(layout.ring_size(0)));
}

TEST_CASE("hough: cell areas match the design (property)") {
    SHAPESAC_PROPERTY("equal-area rings: each cell within 1/(2n) of the equatorial cell's area", [] {
        const BallOptions o = *ball_options(RingLayout::EqualArea);
        const BallLayout layout(o);
        for (std::size_t i = 0; i < layout.rings(); ++i) {
            const double ideal = layout.direction_area(i) * double(layout.ring_size(i)) / layout.target_area();  // cells the ring "wants"
            const double ratio = layout.direction_area(i) / layout.target_area();
            if (ideal >= 0.5) RC_ASSERT(std::abs(ratio - 1.0) <= 0.5 / double(layout.ring_size(i)) + 1e-9);
            else RC_ASSERT(layout.ring_size(i) == 1u && ratio < 0.5 + 1e-9);
        }
    });
    SHAPESAC_PROPERTY("circumference rings: within 1/(2n) + (1 - sinc(dphi/2))", [] {
        const BallOptions o = *ball_options(RingLayout::Circumference);
        const BallLayout layout(o);
        for (std::size_t i = 0; i < layout.rings(); ++i) {
            const double centre_count = double(o.theta_num) * std::sin(0.5 * (layout.phi_lo(i) + layout.phi_hi(i)));
            const double ratio = layout.direction_area(i) / layout.target_area();
            if (centre_count >= 0.5)
                RC_ASSERT(std::abs(ratio - 1.0) <= 0.5 / double(layout.ring_size(i)) + sinc_gap(layout.phi_step()) + 1e-9);
        }
    });
}

TEST_CASE("hough: every direction lies in exactly one cell and maps back within its size (property)") {
    SHAPESAC_PROPERTY("direction -> cell -> centre", [] {
        const auto layout_kind = *rc::gen::element(RingLayout::EqualArea, RingLayout::Circumference, RingLayout::Uniform);
        const BallLayout layout(*ball_options(layout_kind));
        for (int k = 0; k < 20; ++k) {
            const Eigen::Vector3d d = *shapesac::testing::gen::unit_vector();
            const auto [theta, phi] = angles_from_normal(d);
            const double rho = *rc::gen::inRange(0, 4999) / 1000.0;
            const auto cell = layout.cell_of(SphericalPlane{rho, theta, phi});
            RC_ASSERT(cell.has_value());
            RC_ASSERT(std::size_t(*cell) < layout.cells());
            const auto b = layout.bounds(*cell);
            // Inside its own cell's ranges (hence in no other: the ranges tile).
            RC_ASSERT(phi >= b.phi_lo - 1e-12);
            RC_ASSERT(phi <= b.phi_hi + 1e-12);
            RC_ASSERT(theta >= b.theta_lo - 1e-12);
            RC_ASSERT(theta <= b.theta_hi + 1e-12);
            RC_ASSERT(rho >= b.rho_lo - 1e-12);
            RC_ASSERT(rho <= b.rho_hi + 1e-12);
            const Index direction = Index(std::size_t(*cell) / layout.rho_cells());
            RC_ASSERT(line_angle(d, layout.direction_centre(direction)) <= layout.direction_radius(b.ring) + 1e-12);
            RC_ASSERT(layout.direction_of(layout.direction_centre(direction)) == direction);
        }
    });
}

TEST_CASE("hough: rho outside [0, rho_max) has no cell; bad options are refused") {
    const BallLayout layout(table_one());
    CHECK_FALSE(layout.cell_of(SphericalPlane{5.0, 0.0, 1.0}).has_value());
    CHECK_FALSE(layout.cell_of(SphericalPlane{-0.01, 0.0, 1.0}).has_value());
    CHECK_FALSE(layout.cell_of(SphericalPlane{std::nan(""), 0.0, 1.0}).has_value());
    CHECK(layout.cell_of(SphericalPlane{4.999, 0.0, 1.0}).has_value());
    CHECK_THROWS_AS(layout.bounds(Index(layout.cells())), InvalidArgument);

    BallOptions o;
    o.rho_num = 0;
    CHECK_THROWS_WITH_AS(BallLayout{o}, doctest::Contains("rho_num"), InvalidArgument);
    o = {};
    o.phi_num = 0;
    CHECK_THROWS_WITH_AS(BallLayout{o}, doctest::Contains("phi_num"), InvalidArgument);
    o = {};
    o.theta_num = 0;
    CHECK_THROWS_WITH_AS(BallLayout{o}, doctest::Contains("theta_num"), InvalidArgument);
    o = {};
    o.rho_max = -5;
    CHECK_THROWS_WITH_AS(BallLayout{o}, doctest::Contains("rho_max"), InvalidArgument);
    o.rho_max = std::numeric_limits<double>::infinity();
    CHECK_THROWS_AS(BallLayout{o}, InvalidArgument);
    o = {};
    o.theta_num = std::size_t(1) << 40;  // an untrusted count: refused before allocating
    CHECK_THROWS_WITH_AS(BallLayout{o}, doctest::Contains("too large"), InvalidArgument);
}

TEST_CASE("hough: sparse counts, payload, erase and touched-only reset") {
    struct Sum {
        double total = 0;
        void add(double v) { total += v; }
    };
    BallAccumulator<Sum> acc(table_one());
    CHECK(acc.memory_bytes() >= acc.layout().cells() * sizeof(std::uint32_t));
    CHECK(acc.memory_bytes() < acc.layout().cells() * sizeof(std::uint32_t) + 64 * 1024);
    const Index a = 17, b = Index(acc.layout().cells() - 1), c = 40000;
    for (int k = 0; k < 5; ++k) acc.vote(a).payload.add(1.0);
    acc.vote(b).payload.add(2.0);
    acc.vote(c);
    acc.vote(c);
    CHECK(acc.count(a) == 5);
    CHECK(acc.count(b) == 1);
    CHECK(acc.count(c) == 2);
    CHECK(acc.count(18) == 0);
    CHECK(acc.find(a)->payload.total == 5.0);
    CHECK(acc.touched().size() == 3);
    acc.erase(a);
    CHECK(acc.count(a) == 0);
    CHECK(acc.count(b) == 1);  // the moved slot is still found
    CHECK(acc.count(c) == 2);
    CHECK(acc.touched().size() == 2);
    acc.reset();
    CHECK(acc.touched().empty());
    std::size_t nonzero = 0;
    for (Index cell = 0; cell < acc.layout().cells(); ++cell) nonzero += acc.count(cell) != 0;
    CHECK(nonzero == 0);
    CHECK(acc.vote(b).count == 1);  // fresh after reset
}
