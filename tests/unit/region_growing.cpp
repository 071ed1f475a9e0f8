// Paper 001: the simplified plane detector (Eqs. 1-3) and region growing (Eq. 4)
// over the pixel grid and a kd-tree, against an exactly rendered floor + box frame.
#include "region_scene.hpp"
#include "support/rapidcheck_doctest.hpp"

#include <shapesac/core/random.hpp>
#include <shapesac/region/neighbour_query.hpp>
#include <shapesac/region/plane_region.hpp>
#include <shapesac/region/region_growing.hpp>
#include <shapesac/region/simplified_plane_detector.hpp>
#include <shapesac/region/span_growing.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <utility>

using namespace shapesac;
using namespace shapesac::region;

namespace {

Eigen::Vector3d unit(const Eigen::Vector3d& v) { return v.normalized(); }

/// Per ground-truth label (with >= min_pixels): the best region's share of
/// the label's pixels; per region: the share of its majority label.
struct Agreement {
    double worst_recall = 1.0;  // over labels
    double worst_purity = 1.0;  // over regions
    std::size_t labels = 0;
};

Agreement agreement(const region_test::Frame& fr, const PixelGrid& grid, const std::vector<std::vector<Index>>& regions,
                    std::size_t min_pixels = 100) {
    std::map<int, std::size_t> label_size;
    for (Index i = 0; i < grid.points(); ++i) ++label_size[fr.label[grid.pixel_of(i)]];
    std::map<int, std::size_t> best;
    Agreement a;
    for (const auto& r : regions) {
        std::map<int, std::size_t> count;
        for (const Index i : r) ++count[fr.label[grid.pixel_of(i)]];
        std::size_t majority = 0;
        for (const auto& [l, c] : count) {
            majority = std::max(majority, c);
            best[l] = std::max(best[l], c);
        }
        a.worst_purity = std::min(a.worst_purity, double(majority) / double(r.size()));
    }
    for (const auto& [l, n] : label_size) {
        if (n < min_pixels) continue;
        ++a.labels;
        a.worst_recall = std::min(a.worst_recall, double(best[l]) / double(n));
    }
    return a;
}

}  // namespace

TEST_CASE("SPD: volume and normal on exact planes, rejection of non-coplanar triplets (Eqs. 1-3)") {
    const Eigen::Vector3d p(0.3, -0.2, 1.5);
    const Eigen::Vector3d u = unit({1, 0.2, -0.1}), w = unit(u.cross(Eigen::Vector3d(0.1, 1, 0.3)));
    const Eigen::Vector3d v = w.cross(u);  // (u, v) span the plane, w is its normal
    const Eigen::Vector3d v1 = 0.01 * u, v2 = 0.01 * (-0.5 * u + 0.866 * v), v3 = 0.01 * (-0.5 * u - 0.866 * v);
    CHECK(std::abs(spd_volume(v1, v2, v3)) < 1e-18);
    auto s = spd_from_vectors(p, v1, v2, v3);
    REQUIRE(s);
    const Eigen::Vector3d expected_n = w.dot(p) >= 0 ? w : Eigen::Vector3d(-w);
    CHECK(s->normal.cast<double>().dot(expected_n) == doctest::Approx(1.0).epsilon(1e-6));
    CHECK(double(s->rho) == doctest::Approx(std::abs(w.dot(p))).epsilon(1e-6));
    CHECK(s->rho >= 0.f);
    // Eq. 3 in the library's convention and in paper 001's elevation form agree.
    const auto sph = s->spherical();
    CHECK(hough::normal_from_angles(sph.theta, sph.phi).dot(expected_n) == doctest::Approx(1.0).epsilon(1e-6));
    CHECK(s->paper001().elevation == doctest::Approx(std::asin(expected_n.z())).epsilon(1e-6));
    // Non-coplanar: lift one vector out of the plane by ~10 degrees.
    const Eigen::Vector3d lifted = v1 + 0.01 * std::tan(0.18) * w;
    CHECK(spd_normalised_volume(lifted, v2, v3) > 0.1);
    CHECK_FALSE(spd_from_vectors(p, lifted, v2, v3));
    // Vectors that do not surround P (all on one side) are refused even when coplanar.
    CHECK_FALSE(spd_from_vectors(p, v1, 0.01 * unit(u + v), 0.01 * v));
    // Collinear / zero vectors.
    CHECK_FALSE(spd_from_vectors(p, v1, -v1, 2 * v1));
    CHECK_FALSE(spd_from_vectors(p, Eigen::Vector3d::Zero(), v2, v3));
}

TEST_CASE("SPD: properties on random planes") {
SHAPESAC_PROPERTY("SPD: normalised volume is scale-free and zero on any plane", [] {
    const auto coord = [] { return double(*rc::gen::inRange(-1000, 1001)) / 1000.0; };
    Eigen::Vector3d n(coord(), coord(), coord());
    RC_PRE(n.norm() > 0.1);
    n.normalize();
    const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
    const double scale = std::pow(10.0, double(*rc::gen::inRange(-3, 4)));
    const double t0 = double(*rc::gen::inRange(0, 628)) / 100.0;
    std::array<Eigen::Vector3d, 3> v;
    for (int k = 0; k < 3; ++k) {
        const double t = t0 + k * 2.0943951023931953 + double(*rc::gen::inRange(-30, 31)) / 100.0;
        v[std::size_t(k)] = scale * (std::cos(t) * a + std::sin(t) * b);
    }
    RC_ASSERT(spd_normalised_volume(v[0], v[1], v[2]) < 1e-9);
    const Eigen::Vector3d p = Eigen::Vector3d(coord(), coord(), coord()) * 5.0;
    const auto s = spd_from_vectors(p, v[0], v[1], v[2]);
    RC_ASSERT(bool(s));
    RC_ASSERT(std::abs(std::abs(s->normal.cast<double>().dot(n)) - 1.0) < 1e-5);
    RC_ASSERT(std::abs(double(s->rho) - std::abs(n.dot(p))) < 1e-5 * (1.0 + p.norm()));
    // The same shape lifted out of its plane scores the same volume at every scale.
    const Eigen::Vector3d l = v[0] + 0.2 * v[0].norm() * n;
    const double vol = spd_normalised_volume(l, v[1], v[2]);
    RC_ASSERT(std::abs(spd_normalised_volume(l * 1e-3, v[1] * 1e-3, v[2] * 1e-3) - vol) < 1e-9);
    RC_ASSERT(vol > 0.05);
});
}

TEST_CASE("SPD field: exact normals on the interior of the rendered floor") {
    const auto fr = region_test::render(region_test::one_box());
    const auto cloud = fr.cloud();
    const PixelGrid grid(cloud);
    const SpdField field = spd_field(cloud, grid);
    // Floor in camera coordinates: n = (0, cos 40, sin 40), rho = 0.8 m.
    const double a = 40.0 * 3.14159265358979323846 / 180.0;
    const Eigen::Vector3f floor_n(0.f, float(std::cos(a)), float(std::sin(a)));
    // Pixels whose stencil stays on the floor (all but a band at the box) are exact.
    std::size_t floor_exact = 0, floor_total = 0, interior_wrong = 0;
    for (Index i = 0; i < cloud.size(); ++i) {
        if (fr.label[grid.pixel_of(i)] != 0) continue;
        ++floor_total;
        bool interior = true;
        for (int dr = -3; dr <= 3; ++dr)
            for (int dc = -3; dc <= 3; ++dc) {
                const std::int32_t j = grid.at(grid.row_of(i) + dr, grid.col_of(i) + dc);
                interior = interior && j >= 0 && fr.label[grid.pixel_of(Index(j))] == 0;
            }
        const bool exact = field.valid[i] && field.normal(i).dot(floor_n) > 1.f - 1e-5f && std::abs(field.rho(i) - 0.8f) < 1e-4f;
        floor_exact += exact;
        interior_wrong += interior && !exact;
    }
    CHECK(interior_wrong == 0);
    CHECK(double(floor_exact) > 0.95 * double(floor_total));  // the rest: the box band and the image border
}

TEST_CASE("region growing recovers floor and box faces over the grid, without crossing creases") {
    const auto fr = region_test::render(region_test::one_box());
    const auto cloud = fr.cloud();
    const PixelGrid grid(cloud);
    const SpdField field = spd_field(cloud, grid);
    for (const auto connectivity : {Connectivity::Four, Connectivity::Eight}) {
        const GridNeighbours query(grid, connectivity);
        IndexOrder order(cloud.size());
        const PlaneRegions planes = grow_planes(query, cloud, field, order);
        CHECK(planes.regions.size() == 4);  // floor, top, two side faces
        const Agreement a = agreement(fr, grid, planes.regions.members);
        CHECK(a.labels == 4);
        CHECK(a.worst_recall >= 0.95);
        CHECK(a.worst_purity >= 0.99);
        // Labels and members agree.
        for (std::size_t r = 0; r < planes.regions.size(); ++r)
            for (const Index i : planes.regions.members[r]) REQUIRE(planes.regions.labels[i] == std::int32_t(r));
    }
}

TEST_CASE("region growing: the kd-tree neighbourhood agrees with the grid") {
    const auto fr = region_test::render(region_test::one_box());
    const auto cloud = fr.cloud();
    const PixelGrid grid(cloud);
    const spatial::KdTree tree(cloud);
    const SpdField grid_field = spd_field(cloud, grid);
    IndexOrder o1(cloud.size()), o2(cloud.size()), o3(cloud.size());
    const PlaneRegions by_grid = grow_planes(GridNeighbours(grid), cloud, grid_field, o1);
    const KdTreeNeighbours radius(tree, 0.03f);
    const PlaneRegions by_tree = grow_planes(radius, cloud, grid_field, o2);
    REQUIRE(by_tree.regions.size() == by_grid.regions.size());
    // Same seeds order -> the regions correspond one to one; compare point sets.
    for (std::size_t r = 0; r < by_grid.regions.size(); ++r) {
        const auto& a = by_grid.regions.members[r];
        const auto& b = by_tree.regions.members[r];
        std::vector<Index> common;
        std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
        CHECK(double(common.size()) >= 0.99 * double(std::max(a.size(), b.size())));
    }
    // Unorganized end to end: SPD from k nearest neighbours, growing over the radius graph.
    const SpdField tree_field = spd_field(cloud, tree);
    const PlaneRegions unorganized = grow_planes(radius, cloud, tree_field, o3);
    const Agreement a = agreement(fr, grid, unorganized.regions.members);
    CHECK(a.labels == 4);
    CHECK(a.worst_recall >= 0.95);
    CHECK(a.worst_purity >= 0.99);
}

namespace {
// A 1-D chain: neighbours i - 1 and i + 1; a region is a run of equal values.
struct Chain {
    std::vector<int> value;
    Index size() const { return Index(value.size()); }
    template <class F>
    void for_each_neighbour(Index i, F&& f) const {
        if (i > 0) f(i - 1);
        if (i + 1 < value.size()) f(i + 1);
    }
};
struct SameValue {
    const Chain* chain;
    int ref = 0;
    bool begin(Index s) {
        ref = chain->value[s];
        return ref >= 0;  // negative values never seed
    }
    bool accept(Index, Index k) const { return chain->value[k] == ref; }
};
}  // namespace

TEST_CASE("grow_regions: the generic loop against brute force") {
SHAPESAC_PROPERTY("grow_regions equals the brute-force runs of a chain", [] {
    const auto values = *rc::gen::container<std::vector<int>>(rc::gen::inRange(-1, 3));
    RC_PRE(!values.empty());
    const auto min_size = std::size_t(*rc::gen::inRange(1, 4));
    Chain chain{values};
    SameValue predicate{&chain};
    IndexOrder order(chain.size()), order_bf(chain.size());
    GrowingOptions options;
    options.min_region_size = min_size;
    const Regions regions = grow_regions(chain, predicate, order, options);
    options.breadth_first = true;  // the visit order changes nothing for a seed-only predicate
    const Regions regions_bf = grow_regions(chain, predicate, order_bf, options);
    RC_ASSERT(regions_bf.labels == regions.labels);
    // Brute force: maximal runs of equal non-negative values, long enough.
    std::vector<std::vector<Index>> runs;
    for (std::size_t i = 0; i < values.size();) {
        std::size_t j = i;
        while (j < values.size() && values[j] == values[i]) ++j;
        if (values[i] >= 0 && j - i >= min_size) {
            runs.emplace_back();
            for (std::size_t k = i; k < j; ++k) runs.back().push_back(Index(k));
        }
        i = j;
    }
    RC_ASSERT(regions.size() == runs.size());
    for (std::size_t r = 0; r < runs.size(); ++r) {
        auto m = regions.members[r];
        std::sort(m.begin(), m.end());
        RC_ASSERT(m == runs[r]);
    }
});
}

TEST_CASE("region growing: hostile input") {
    const auto fr = region_test::render(region_test::one_box());
    const auto cloud = fr.cloud();
    const PixelGrid grid(cloud);
    SpdOptions bad;
    bad.step_px = 0;
    CHECK_THROWS_WITH_AS(spd_field(cloud, grid, bad), doctest::Contains("step_px"), InvalidArgument);
    bad = SpdOptions{};
    bad.max_volume = -1.0;
    CHECK_THROWS_WITH_AS(spd_field(cloud, grid, bad), doctest::Contains("max_volume"), InvalidArgument);
    CHECK_THROWS_AS(PixelGrid(PointCloud(cloud.points())), InvalidArgument);  // unorganized
    const SpdField field = spd_field(cloud, grid);
    const GridNeighbours query(grid);
    PlaneGrowingOptions o;
    o.max_rho_difference = 0.0;
    IndexOrder order(cloud.size());
    CHECK_THROWS_WITH_AS(grow_planes(query, cloud, field, order, o), doctest::Contains("max_rho_difference"), InvalidArgument);
    o = PlaneGrowingOptions{};
    o.max_normal_angle_deg = -3.0;
    CHECK_THROWS_WITH_AS(grow_planes(query, cloud, field, order, o), doctest::Contains("max_normal_angle_deg"), InvalidArgument);
    o = PlaneGrowingOptions{};
    o.boundary_distance = std::nan("");
    CHECK_THROWS_WITH_AS(grow_planes(query, cloud, field, order, o), doctest::Contains("boundary_distance"), InvalidArgument);
    SeedList out_of_range({cloud.size() + 5});
    CHECK_THROWS_AS(grow_planes(query, cloud, field, out_of_range), InvalidArgument);
    CHECK_THROWS_AS(KdTreeNeighbours(spatial::KdTree(cloud), -1.f), InvalidArgument);
    CHECK_THROWS_AS(spd_field(PointCloud(), grid), InvalidArgument);
    // A frame with no planar structure (random depths) gives no region, not a crash.
    shapesac::Random rng(3);
    PointMatrix noise = fr.pixels;
    for (Eigen::Index i = 0; i < noise.rows(); ++i) noise.row(i) *= float(rng.uniform(0.5, 1.5));
    const auto rough = PointCloud::organized(fr.width, fr.height, noise);
    const PixelGrid rough_grid(rough);
    const SpdField rough_field = spd_field(rough, rough_grid);
    IndexOrder all(rough.size());
    const PlaneRegions none = grow_planes(GridNeighbours(rough_grid), rough, rough_field, all);
    CHECK(none.regions.size() == 0);
}

namespace {

/// The rendered two-box frame with sensor-like damage: depth noise, and holes
/// both scattered and in blocks, so that stencils fail and spans break.
PointCloud damaged_frame(std::uint64_t seed, double noise_sigma, double hole_rate) {
    const auto fr = region_test::render(region_test::two_boxes());
    const auto clean = fr.cloud();
    const PixelGrid grid(clean);
    Random rng(seed);
    PointMatrix pixels = PointMatrix::Constant(Eigen::Index(grid.pixels()), 3, std::numeric_limits<float>::quiet_NaN());
    for (Index i = 0; i < clean.size(); ++i) {
        const int row = grid.row_of(i), col = grid.col_of(i);
        const bool block = ((row / 7 + col / 11) % 13) == 0;
        if (block || rng.uniform01() < hole_rate) continue;
        const Eigen::Vector3f p = clean.point(i);
        pixels.row(Eigen::Index(grid.pixel_of(i))) = (p * float(1.0 + rng.normal(0.0, noise_sigma))).transpose();
    }
    return PointCloud::organized(fr.width, fr.height, pixels);
}

}  // namespace

TEST_CASE("SPD field: the vectorised interior equals the per-pixel detector at every point") {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
        const PointCloud cloud = damaged_frame(seed, seed == 1 ? 0.0 : 0.0005 * double(seed), 0.05 * double(seed));
        const PixelGrid grid(cloud);
        for (const int step : {1, 2, 4}) {
            SpdOptions o;
            o.step_px = step;
            const SpdField field = spd_field(cloud, grid, o);
            std::size_t valid = 0, mismatched = 0;
            float worst = 0.f;
            for (Index i = 0; i < cloud.size(); ++i) {
                const auto s = spd_at_pixel(cloud, grid, grid.row_of(i), grid.col_of(i), o);
                if (bool(s) != bool(field.valid[i])) {
                    ++mismatched;
                    continue;
                }
                if (!s) continue;
                ++valid;
                worst = std::max({worst, (s->normal - field.normal(i)).cwiseAbs().maxCoeff(), std::abs(s->rho - field.rho(i))});
            }
            CAPTURE(seed);
            CAPTURE(step);
            CHECK(mismatched == 0);
            CHECK(valid > std::size_t(cloud.size()) / 8);  // the comparison covered real planes
            CHECK(worst <= 1e-5f);
        }
    }
}

TEST_CASE("PixelGrid: rows by multiply and shift equal pixel / width for every pixel below 2^31") {
    Random rng(31);
    for (const int width : {1, 2, 3, 5, 7, 176, 640, 641, 1000, 1023, 1024, 1025, 4095, 65535, 65537, 1048575, 1048577}) {
        // One row of `width` pixels: the divisor is the width, whatever the height.
        const PointMatrix pixels = PointMatrix::Constant(width, 3, 1.f);
        const PixelGrid grid(PointCloud::organized(width, 1, pixels));
        const auto w = std::uint32_t(width);
        std::vector<std::uint32_t> probes = {0u, w - 1, w, w + 1, 2147483647u, 2147483647u - w, (2147483647u / w) * w,
                                             (2147483647u / w) * w - 1};
        for (int k = 0; k < 2000; ++k) probes.push_back(std::uint32_t(rng.next_u64() % 2147483648u));
        std::size_t wrong = 0;
        for (const std::uint32_t p : probes) wrong += grid.row_of_pixel(p) != p / w;
        CAPTURE(width);
        CHECK(wrong == 0);
        CHECK(grid.row_of(Index(width - 1)) == 0);
        CHECK(grid.col_of(Index(width - 1)) == width - 1);
    }
}

TEST_CASE("SPD field: smoothed or not, the field follows each point whatever the cloud's point order") {
    // Regression: the smoothed field was once computed on a pixel-ordered copy
    // and written back by that copy's indices, so a cloud not in pixel order
    // (PointCloud::select with a permutation) got its neighbours' planes.
    const PointCloud ordered = damaged_frame(4, 0.0004, 0.05);
    std::vector<Index> shuffled(ordered.size());
    std::iota(shuffled.begin(), shuffled.end(), Index(0));
    Random rng(4);
    for (std::size_t k = shuffled.size() - 1; k > 0; --k) std::swap(shuffled[k], shuffled[std::size_t(rng.next_u64() % (k + 1))]);
    const PointCloud cloud = ordered.select(shuffled);
    const PixelGrid ordered_grid(ordered), grid(cloud);
    REQUIRE_FALSE(grid.ascending());
    for (const int smoothing : {0, 1, 2}) {
        SpdOptions o;
        o.smoothing_px = smoothing;
        const SpdField expected = spd_field(ordered, ordered_grid, o);
        const SpdField field = spd_field(cloud, grid, o);
        std::size_t valid = 0, differing = 0;
        for (std::size_t k = 0; k < shuffled.size(); ++k) {
            const auto i = std::size_t(shuffled[k]);  // point k of `cloud` is point i of `ordered`
            valid += expected.valid[i];
            if (field.valid[k] != expected.valid[i] || field.planes[k] != expected.planes[i]) ++differing;
        }
        CAPTURE(smoothing);
        CHECK(valid > shuffled.size() / 4);
        CHECK(differing == 0);
        // A field reused from another frame (a frame loop's) is overwritten completely.
        SpdField reused = spd_field(damaged_frame(5, 0.001, 0.2), PixelGrid(damaged_frame(5, 0.001, 0.2)), o);
        spd_field(cloud, grid, o, reused);
        CHECK(reused.planes == field.planes);
        CHECK(reused.valid == field.valid);
    }
}

TEST_CASE("region growing: filling by spans gives the depth-first regions exactly") {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
        const PointCloud cloud = damaged_frame(seed, 0.0002 * double(seed - 1), 0.03 * double(seed));
        const PixelGrid grid(cloud);
        const SpdField field = spd_field(cloud, grid);
        for (const auto connectivity : {Connectivity::Four, Connectivity::Eight})
            for (const bool rho_from_reference : {false, true}) {
                const GridNeighbours query(grid, connectivity);
                SpdPlanePredicate by_walk(field, 5.0 * 3.14159265358979 / 180.0, 0.02, &cloud.points(), rho_from_reference);
                SpdPlanePredicate by_span = by_walk;
                REQUIRE(by_span.compares_with_seed_only());
                GrowingOptions options;
                options.min_region_size = 40;
                ScoreOrder walk_order(std::vector<float>(std::size_t(cloud.size()), 0.f)), span_order = walk_order;
                const Regions walk = grow_regions(query, by_walk, walk_order, options);
                const Regions span = grow_regions_by_spans(query, by_span, span_order, options);
                CAPTURE(seed);
                CHECK(walk.size() >= 4);
                CHECK(span.labels == walk.labels);
                CHECK(span.seeds == walk.seeds);
                CHECK(span.regions_released == walk.regions_released);
                CHECK(span.seeds_refused == walk.seeds_refused);
                REQUIRE(span.size() == walk.size());
                for (std::size_t r = 0; r < walk.size(); ++r) {
                    auto a = walk.members[r], b = span.members[r];
                    std::sort(a.begin(), a.end());
                    std::sort(b.begin(), b.end());
                    CHECK(a == b);
                    CHECK(span.members[r].front() == span.seeds[r]);
                }
            }
    }
}

namespace {
/// GridNeighbours behind another type, so that generic code paths are taken.
struct OpaqueGrid {
    const GridNeighbours* grid;
    Index size() const noexcept { return grid->size(); }
    template <class F>
    void for_each_neighbour(Index i, F&& f) const {
        grid->for_each_neighbour(i, std::forward<F>(f));
    }
};
}  // namespace

TEST_CASE("boundary completion: the pixel-grid ring equals the generic neighbourhood, in any point order") {
    for (const std::uint64_t seed : {1u, 2u}) {
        const PointCloud ordered = damaged_frame(seed, 0.0003 * double(seed), 0.05 * double(seed));
        std::vector<Index> shuffled(ordered.size());
        std::iota(shuffled.begin(), shuffled.end(), Index(0));
        Random rng(seed);
        for (std::size_t k = shuffled.size() - 1; k > 0; --k) std::swap(shuffled[k], shuffled[std::size_t(rng.next_u64() % (k + 1))]);
        for (const bool shuffle : {false, true}) {
            const PointCloud cloud = shuffle ? ordered.select(shuffled) : ordered;
            const PixelGrid grid(cloud);
            CHECK(grid.ascending() == !shuffle);
            for (Index i = 0; i < cloud.size(); ++i) {  // rows and columns carried or divided: the same
                const auto pixel = std::uint32_t(cloud.source_index(i));
                REQUIRE(grid.row_of(i) == int(pixel / std::uint32_t(grid.width())));
                REQUIRE(grid.col_of(i) == int(pixel % std::uint32_t(grid.width())));
            }
            const SpdField field = spd_field(cloud, grid);
            for (const auto connectivity : {Connectivity::Four, Connectivity::Eight}) {
                const GridNeighbours query(grid, connectivity);
                SpdPlanePredicate predicate(field, 5.0 * 3.14159265358979 / 180.0, 0.02);
                IndexOrder order(cloud.size());
                GrowingOptions options;
                options.min_region_size = 40;
                const Regions grown = grow_regions(query, predicate, order, options);
                REQUIRE(grown.size() >= 2);
                std::vector<Plane<float>> fits;
                for (const auto& m : grown.members) fits.push_back(Plane<float>::fit(cloud.view(), m)->plane);
                Regions by_grid = grown, generic = grown;
                const std::size_t a = complete_boundaries(query, cloud, fits, 3, 0.005, by_grid);
                const std::size_t b = complete_boundaries(OpaqueGrid{&query}, cloud, fits, 3, 0.005, generic);
                CAPTURE(seed);
                CAPTURE(shuffle);
                CHECK(a > 0);
                CHECK(a == b);
                CHECK(by_grid.labels == generic.labels);
                CHECK(by_grid.members == generic.members);
            }
        }
    }
}
