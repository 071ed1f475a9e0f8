// libFuzzer target for the Hough engines (randomized and standard, with ball
// accumulators of any resolution the bytes choose) and for region growing
// (SPD plane growing over a kd-tree or an image grid, and paper 001's PSO
// plane detector over two frames), on arbitrary point arrays
// (fuzz_input.hpp: NaN, +-Inf, 1e30, denormals, duplicates, all points
// equal, collinear, and real shapes).
//
// Contract checked: a result or shapesac::InvalidArgument, nothing else. Hough
// planes have ascending, disjoint, in-range inliers and finite parameters, and
// the result always says why it ended; regions' labels and members agree.
// Per input: at most 384 points, small accumulators, capped iterations.
//
//   cmake -S . -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DSHAPESAC_BUILD_FUZZERS=ON
//   cmake --build build/fuzz --target fuzz_hough_region
//   mkdir -p /tmp/fuzz_hough_region && build/fuzz/tests/fuzz_hough_region -max_total_time=60 /tmp/fuzz_hough_region tests/fuzz/corpus/hough_region
#include "fuzz_input.hpp"

#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/hough/randomized_hough.hpp>
#include <shapesac/hough/standard_hough.hpp>
#include <shapesac/region/neighbour_query.hpp>
#include <shapesac/region/plane_region.hpp>
#include <shapesac/region/pso_plane_detector.hpp>
#include <shapesac/spatial/kd_tree.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

using namespace shapesac;

namespace {

constexpr Index kMaxPoints = 384;

double distance(fuzz::Input& in) {
    static const double kDistances[] = {0.05, 0.01, 1e-6, 0.2, 1.0, 5.0, 1e30, 1e-30};
    return kDistances[in.pick(8)];
}

hough::BallOptions read_ball(fuzz::Input& in) {
    hough::BallOptions b;
    b.rho_num = in.u8() % 24;  // 0 is refused
    b.phi_num = 1 + in.u8() % 32;
    b.theta_num = 1 + in.u8() % 64;
    static const double kRhoMax[] = {5.0, 1.0, 1e-6, 1e6, 1e30, 0.0, -1.0, std::numeric_limits<double>::infinity()};
    const std::uint8_t r = in.u8();
    b.rho_max = kRhoMax[r < 240 ? r % 5 : 5 + r % 3];
    b.layout = static_cast<hough::RingLayout>(in.u8() % 3);
    return b;
}

void check_hough(const hough::HoughResult& r, Index n) {
    fuzz::expect(!r.message.empty(), "Hough result without a reason");
    std::vector<std::uint8_t> taken(n, 0);
    for (const auto& plane : r.planes) {
        fuzz::expect(plane.found(), "an empty plane in the list");
        const auto& m = *plane.model;
        fuzz::expect(m.normal().allFinite() && std::isfinite(m.offset()), "plane parameters not finite");
        fuzz::expect_ascending_below(plane.inliers, n);
        for (const Index i : plane.inliers) {
            fuzz::expect(!taken[i], "a point in two planes");
            taken[i] = 1;
        }
    }
    fuzz::expect(r.remaining_points <= std::size_t(n), "more points remaining than given");
}

void check_regions(const region::Regions& r, Index n) {
    fuzz::expect(r.labels.size() == std::size_t(n), "a label per point");
    for (std::size_t k = 0; k < r.members.size(); ++k)
        for (const Index i : r.members[k]) {
            fuzz::expect(i < n, "member out of range");
            fuzz::expect(r.labels[i] == std::int32_t(k), "label and membership disagree");
        }
}

template <class View>
void run_rht(fuzz::Input& in, const View& view) {
    hough::RhtOptions o;
    o.ball = read_ball(in);
    o.accum_max = 1 + in.u8() % 16;
    o.max_iterations = 1 + in.u16() % 4000;
    o.threshold = distance(in);
    o.min_distance = in.flag() ? 0.0 : distance(in);
    o.max_distance = in.flag() ? std::numeric_limits<double>::max() : distance(in);  // may be < min_distance: refused
    o.max_planes = 1 + in.u8() % 4;
    o.min_inliers = in.u8() % 64;
    o.max_rejected = 1 + in.u8() % 4;
    o.remove_rejected_inliers = in.flag();
    o.candidate = in.flag() ? hough::CandidatePlane::CellCentre : hough::CandidatePlane::VoteMean;
    o.refit_rounds = in.u8() % 4;
    if (in.u8() % 4 == 0) o.time_budget_ms = 0.5;
    const hough::RandomizedHough rht(o);
    const std::uint64_t seed = in.u8();
    if (in.flag()) {
        check_hough(rht.detect(view, seed, normal_within_deg(Eigen::Vector3d::UnitZ(), double(in.u8() % 91))), view.size());
    } else {
        check_hough(rht.detect(view, seed), view.size());
    }
}

template <class View>
void run_sht(fuzz::Input& in, const View& view) {
    hough::StandardHoughOptions o;
    o.ball = read_ball(in);
    static const double kFractions[] = {0.2, 0.5, 1.0, 0.01, 0.0, 1.5};
    o.peak_fraction = kFractions[in.pick(6)];
    o.min_votes = in.u8() % 16;
    o.merge_angle = double(in.u8()) / 128.0;  // up to 2 rad: above pi/2 is refused
    o.merge_rho = distance(in);
    o.max_planes = 1 + in.u8() % 4;
    o.max_rejected = 1 + in.u8() % 8;
    o.max_points = in.u8() % 4 == 0 ? std::size_t(in.u8()) : 0;
    o.threshold = distance(in);
    o.min_inliers = in.u8() % 64;
    o.refit_rounds = in.u8() % 4;
    const hough::StandardHough sht(o);
    const std::uint64_t seed = in.u8();
    if (in.flag()) {
        check_hough(sht.detect(view, seed, normal_within_deg(Eigen::Vector3d::UnitY(), double(in.u8() % 91))), view.size());
    } else {
        const auto r = sht.fit(view, seed);
        fuzz::expect(r.found() || !r.message.empty(), "fit found nothing and said nothing");
    }
}

region::PlaneGrowingOptions read_growing(fuzz::Input& in) {
    region::PlaneGrowingOptions g;
    g.max_normal_angle_deg = double(in.u8() % 100);  // 0 and >= 90 are refused
    g.max_rho_difference = distance(in);
    g.rho_from_reference_normal = in.flag();
    g.refit_reference = in.flag();
    g.min_region_size = in.u8() % 32;
    g.boundary_rings = int(in.u8() % 8) - 1;  // -1 is refused
    g.boundary_distance = distance(in);
    return g;
}

region::SpdOptions read_spd(fuzz::Input& in, bool organized) {
    region::SpdOptions s;
    s.step_px = int(in.u8() % 6);  // 0 is refused
    static const double kVolumes[] = {0.05, 0.15, 0.5, 1e-6, 0.0, 1.0};
    s.max_volume = kVolumes[in.pick(6)];
    s.min_barycentric = double(in.u8() % 40) / 100.0;  // >= 1/3 is refused
    s.neighbours = 2 + Index(in.u8() % 10);  // 2 is refused; kept small: C(k, 3) triplets per point
    s.smoothing_px = organized ? int(in.u8() % 4) : 0;
    s.smoothing_depth_jump = distance(in);
    return s;
}

void run_grow_kd(fuzz::Input& in, const PointCloud& cloud) {
    const region::SpdOptions spd = read_spd(in, false);
    const region::PlaneGrowingOptions g = read_growing(in);
    const spatial::KdTree tree(cloud);
    const region::SpdField field = region::spd_field(cloud, tree, spd);
    const float radius = in.flag() ? float(distance(in)) : 0.f;
    const region::KdTreeNeighbours query(tree, radius, Index(in.u8() % 12));
    std::vector<float> score(cloud.size());
    for (Index i = 0; i < cloud.size(); ++i) score[i] = float(field.valid[i] ? 0.0 : 1.0) + float(i % 7);
    region::ScoreOrder order(score);
    const auto grown = region::grow_planes(query, cloud, field, order, g);
    check_regions(grown.regions, cloud.size());
    fuzz::expect(grown.fits.size() == grown.regions.size(), "a plane per region");
}

void run_grow_grid(fuzz::Input& in, const PointCloud& frame) {
    const region::SpdOptions spd = read_spd(in, true);
    const region::PlaneGrowingOptions g = read_growing(in);
    const region::PixelGrid grid(frame);
    const region::SpdField field = region::spd_field(frame, grid, spd);
    const region::GridNeighbours query(grid, in.flag() ? region::Connectivity::Four : region::Connectivity::Eight);
    region::IndexOrder order(frame.size());
    const auto grown = region::grow_planes(query, frame, field, order, g);
    check_regions(grown.regions, frame.size());
}

void run_pso(fuzz::Input& in, const PointCloud& frame) {
    region::PsoPlaneDetectorOptions o = in.flag() ? region::PsoPlaneDetectorOptions::for_raw_tof() : region::PsoPlaneDetectorOptions{};
    o.spd.step_px = 1 + int(in.u8() % 4);
    o.pso.particles = 1 + in.u8() % 48;
    o.pso.local_bests = 1 + in.u8() % o.pso.particles;
    o.growing.min_region_size = 1 + in.u8() % 16;
    o.extraction.ransac_max_iterations = 1 + in.u8() % 64;
    o.extract = in.flag();
    o.synthesize = in.flag();
    o.temporal_integration = in.flag();
    region::PsoPlaneDetector detector(o, in.u8());
    for (int k = 0; k < 2; ++k) {  // the second frame runs the swarm update and temporal matching
        const auto r = detector.detect(frame);
        fuzz::expect(r.found() || !r.message.empty(), "no planes and no reason");
        fuzz::expect(r.labels.size() == std::size_t(frame.width()) * std::size_t(frame.height()), "a label per pixel");
        for (const auto& p : r.planes) fuzz::expect_ascending_below(p.region, frame.size());
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    const std::uint8_t engine = in.u8() % 5;
    const bool unchecked = in.flag();
    const fuzz::Points p = fuzz::read_points(in, kMaxPoints);
    try {
        if (engine <= 1) {
            const PointCloud cloud(p.xyz);
            if (unchecked) {
                const auto view = view_of(p.xyz);
                engine == 0 ? run_rht(in, view) : run_sht(in, view);
            } else {
                engine == 0 ? run_rht(in, cloud.view()) : run_sht(in, cloud.view());
            }
        } else if (engine == 2) {
            run_grow_kd(in, PointCloud(p.xyz));
        } else {
            // An organized frame: non-finite pixels become invalid.
            const int w = p.width > 0 ? p.width : std::max(1, int(p.xyz.rows()));
            const int h = p.xyz.rows() > 0 ? int(p.xyz.rows()) / w : 0;
            const PointCloud frame = PointCloud::organized(w, h, p.xyz);  // h = 0 is refused
            engine == 3 ? run_grow_grid(in, frame) : run_pso(in, frame);
        }
    } catch (const InvalidArgument&) {
    }
    return 0;
}
