// shapesac/region/pso_plane_detector.hpp — paper 001's plane detector, one frame at a time.
//
//   PSO seeds (Eqs. 5-8)  ->  SPD at every pixel (Eqs. 1-3)  ->  region growing
//   from the seeds (Eq. 4) + boundary completion  =  detection
//   ->  RANSAC posture correction and convex hull per plane (§III-D)  =  extraction
//   ->  constraint filter  ->  plane synthesis into objects (Eqs. 10-12)
//   ->  temporal integration of the per-pixel accuracy W (Eq. 9)
//
// The detector carries state between frames: the swarm, the previous planes'
// image gravity positions and label image (the PSO fitness of Eq. 6), and
// the integrator's W. Needs an organized frame (PSO lives in image
// coordinates); for unorganized clouds use grow_planes with KdTreeNeighbours.
#pragma once

#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/region/neighbour_query.hpp>
#include <shapesac/region/pixel_grid.hpp>
#include <shapesac/region/plane_extraction.hpp>
#include <shapesac/region/plane_region.hpp>
#include <shapesac/region/plane_synthesis.hpp>
#include <shapesac/region/pso_seeds.hpp>
#include <shapesac/region/simplified_plane_detector.hpp>
#include <shapesac/region/temporal_integration.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::region {

struct PsoPlaneDetectorOptions {
    SpdOptions spd;
    PlaneGrowingOptions growing;
    Connectivity connectivity = Connectivity::Eight;
    PsoOptions pso;
    bool extract = true;  ///< §III-D; off: the region's least-squares plane is the result
    ExtractionOptions extraction;
    bool synthesize = true;
    SynthesisOptions synthesis;
    bool temporal_integration = true;
    TemporalOptions temporal;

    /// Paper defaults, tuned for raw time-of-flight noise (about 1 cm; the
    /// simulated SR-3000 of shapesac::sim): SPD on 5 x 5 edge-aware means over a
    /// 4-pixel stencil, Eq. 4 against the reference plane, refitted as the
    /// region grows, and tolerances of 10 degrees and 2 cm.
    static PsoPlaneDetectorOptions for_raw_tof() {
        PsoPlaneDetectorOptions o;
        o.spd.step_px = 4;
        o.spd.smoothing_px = 2;
        o.spd.max_volume = 0.15;
        o.growing.max_normal_angle_deg = 10.0;
        o.growing.max_rho_difference = 0.02;
        o.growing.rho_from_reference_normal = true;
        o.growing.refit_reference = true;
        o.growing.boundary_rings = 5;
        o.growing.boundary_distance = 0.02;
        o.extraction.ransac_threshold = 0.02;
        return o;
    }

    void validate() const {
        spd.validate();
        growing.validate();
        pso.validate();
        extraction.validate();
        synthesis.validate();
        temporal.validate();
    }
};

/// One detected plane of a frame.
struct DetectedPlane {
    Result<Plane<float>> result;             ///< the (posture-corrected) plane; inliers index the frame's cloud
    std::vector<Index> region;               ///< the grown points, ascending
    SpdPlane seed_plane;                     ///< SPD at the seed (Eqs. 1-3)
    Plane<float> region_fit;                 ///< least squares over the grown points
    std::optional<spatial::PlaneHull> hull;  ///< §III-D
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< 3-D gravity point of the region
    GravityPosition gravity;                 ///< image gravity position (Eq. 6's wg, hg)
    int seed_row = 0, seed_col = 0;
    std::int32_t track = -1;                 ///< temporal-integration track id (-1 when off)
};

struct FrameResult {
    std::vector<DetectedPlane> planes;
    std::vector<std::vector<std::size_t>> objects;  ///< sets of plane indices (§III-E)
    std::vector<std::int32_t> labels;               ///< per pixel: plane index, -1 none
    std::vector<std::int32_t> steady;               ///< per pixel: steady track id after Eq. 9, -1 none
    IntegrationStats integration;
    StopReason stop_reason = StopReason::NoValidModel;  ///< Converged when planes were found
    std::string message;                                ///< why nothing was found, else empty
    double detection_ms = 0.0;   ///< PSO + SPD + growing
    double extraction_ms = 0.0;  ///< RANSAC + hulls
    double synthesis_ms = 0.0;
    double integration_ms = 0.0;
    std::size_t seeds = 0;       ///< seeds on valid pixels
    std::size_t spd_points = 0;  ///< points where SPD found a plane
    std::size_t rejected_by_constraint = 0;
    std::uint64_t frame = 0;
    int width = 0, height = 0;

    bool found() const noexcept { return !planes.empty(); }
};

class PsoPlaneDetector {
public:
    explicit PsoPlaneDetector(const PsoPlaneDetectorOptions& options = {}, std::uint64_t seed = 1) : options_(options), seed_(seed) {
        options_.validate();
    }

    const PsoPlaneDetectorOptions& options() const noexcept { return options_; }
    const std::optional<PsoSeeds>& swarm() const noexcept { return pso_; }
    const std::optional<TemporalIntegration>& integrator() const noexcept { return temporal_; }

    /// Forgets every frame seen so far (the next frame starts a new swarm).
    void reset() {
        pso_.reset();
        temporal_.reset();
        previous_gravity_.clear();
        previous_labels_.clear();
        frame_ = 0;
    }

    /// Detects the planes of one organized frame. Planes the constraint
    /// refuses (accepts(constraint, plane, consensus) on the extracted plane
    /// and its inliers) are dropped before synthesis and integration.
    template <class C = NoConstraint>
    FrameResult detect(const PointCloud& frame, const C& constraint = C{}) {
        if (frame.empty()) shapesac::detail::throw_invalid("PsoPlaneDetector::detect: the frame is empty (no valid points)");
        if (!frame.is_organized())
            shapesac::detail::throw_invalid("PsoPlaneDetector::detect: the frame must be organized (PSO works in image coordinates)");
        FrameResult out;
        out.width = frame.width();
        out.height = frame.height();
        out.frame = frame_;
        // Detection: PSO seeds (Eqs. 6-8), SPD (Eqs. 1-3) and region growing.
        Stopwatch detection_clock;
        PlaneRegions grown = grow_from_seeds(frame, out);
        out.detection_ms = detection_clock.elapsed_ms();
        // Extraction: RANSAC and hulls (Sec. III-D), then the constraint.
        Stopwatch extraction_clock;
        extract_planes(frame, grown, constraint, out);
        out.extraction_ms = extraction_clock.elapsed_ms();
        label_planes(grid_, out);
        if (options_.synthesize) {
            Stopwatch clock;
            std::vector<SynthesisPlane> sp(out.planes.size());
            for (std::size_t k = 0; k < out.planes.size(); ++k) {
                sp[k].plane = *out.planes[k].result.model;
                sp[k].points = &out.planes[k].result.inliers;
                sp[k].centroid = out.planes[k].centroid;
                if (out.planes[k].hull)
                    for (const auto& v : out.planes[k].hull->polygon_3d) sp[k].outline.push_back(v.cast<double>());
            }
            out.objects = synthesize_objects(frame.view(), sp, options_.synthesis);
            out.synthesis_ms = clock.elapsed_ms();
        }

        if (temporal_) integrate(out);

        previous_gravity_.clear();
        for (const auto& p : out.planes) previous_gravity_.push_back(p.gravity);
        previous_labels_ = out.labels;
        ++frame_;

        if (out.planes.empty()) {
            out.stop_reason = out.spd_points == 0 ? StopReason::TooFewPoints : StopReason::NoValidModel;
            out.message = out.spd_points == 0 ? "no point passed the SPD coplanarity test (Eq. 1)"
                          : out.seeds == 0      ? "no PSO seed fell on a valid pixel"
                          : grown.regions.size() == 0
                              ? "no seed grew a region of at least min_region_size points"
                              : "every plane was refused by the constraint";
        } else {
            out.stop_reason = StopReason::Converged;
        }
        return out;
    }

private:
    /// The swarm's step (a new swarm on the first frame or a new size), the
    /// SPD field (Eqs. 1-3) and the regions grown from the seeds on valid pixels.
    PlaneRegions grow_from_seeds(const PointCloud& frame, FrameResult& out) {
        if (!pso_ || pso_->width() != frame.width() || pso_->height() != frame.height()) {
            reset();
            pso_.emplace(frame.width(), frame.height(), options_.pso, seed_);
            if (options_.temporal_integration) temporal_.emplace(frame.width(), frame.height(), options_.temporal);
        } else {
            // Eq. 6 on the previous step's planes, then Eqs. 7-8.
            pso_->update(PsoFitness(previous_gravity_, options_.pso.sigma_px, &previous_labels_, frame.width(), frame.height()));
        }
        grid_.assign(frame, "PsoPlaneDetector::detect");
        const PixelGrid& grid = grid_;
        spd_field(frame, grid, options_.spd, field_);
        const SpdField& field = field_;
        out.spd_points = field.valid_count();
        std::vector<Index> seeds;
        std::vector<std::pair<int, int>> seed_pixels;
        for (const auto& [row, col] : pso_->seed_pixels()) {
            const std::int32_t i = grid.at(row, col);
            if (i < 0) continue;
            seeds.push_back(Index(i));
            seed_pixels.emplace_back(row, col);
        }
        out.seeds = seeds.size();
        SeedList order(seeds);
        const GridNeighbours query(grid, options_.connectivity);
        return grow_planes(query, frame, field, order, options_.growing);
    }

    /// Each grown region's plane: extracted (RANSAC and hull) or the region's
    /// least-squares fit, kept in out.planes when the constraint accepts it.
    template <class C>
    void extract_planes(const PointCloud& frame, PlaneRegions& grown, const C& constraint, FrameResult& out) const {
        const PixelGrid& grid = grid_;
        const Random frame_rng = Random(seed_).split(frame_);
        const auto view = frame.view();
        for (std::size_t r = 0; r < grown.regions.size(); ++r) {
            DetectedPlane p;
            p.region = std::move(grown.regions.members[r]);
            p.seed_plane = grown.seed_planes[r];
            p.region_fit = grown.fits[r];
            p.centroid = grown.centroids[r];
            const Index seed = grown.regions.seeds[r];
            p.seed_row = grid.row_of(seed);
            p.seed_col = grid.col_of(seed);
            if (options_.extract) {
                ExtractedPlane e = extract_plane(frame, p.region, options_.extraction, frame_rng.split(r).next_u64(), &grid);
                p.result = std::move(e.result);
                p.hull = std::move(e.hull);
            }
            if (!p.result.found()) {  // extraction off (or RANSAC refused): the least-squares plane
                p.result = Result<Plane<float>>{};
                p.result.model = p.region_fit.offset() > 0.f ? p.region_fit.flipped() : p.region_fit;
                p.result.inliers = p.region;
                p.result.stop_reason = StopReason::Converged;
            }
            if (!accepts(constraint, *p.result.model, Consensus<CloudView>{view, p.result.inliers})) {
                ++out.rejected_by_constraint;
                continue;
            }
            out.planes.push_back(std::move(p));
        }
    }

    /// Labels and image gravity positions (Eq. 6's hg, wg) of the kept planes.
    static void label_planes(const PixelGrid& grid, FrameResult& out) {
        out.labels.assign(grid.pixels(), -1);
        for (std::size_t k = 0; k < out.planes.size(); ++k) {
            // Integer sums: exact (as the double sums of integers were) and
            // without a floating-point dependency chain through every point.
            std::int64_t sw = 0, sh = 0;
            for (const Index i : out.planes[k].region) {
                out.labels[grid.pixel_of(i)] = std::int32_t(k);
                sw += grid.col_of(i);
                sh += grid.row_of(i);
            }
            const double m = double(std::max<std::size_t>(1, out.planes[k].region.size()));
            out.planes[k].gravity = {double(sw) / m, double(sh) / m};
        }
    }

    /// Temporal integration (Eq. 9): track ids of the planes, steady pixels.
    void integrate(FrameResult& out) {
        const PixelGrid& grid = grid_;
        Stopwatch clock;
        std::vector<Eigen::Vector3f> normals;
        std::vector<float> rhos;
        for (const auto& p : out.planes) {
            normals.push_back(p.result.model->normal());
            rhos.push_back(-p.result.model->offset());
        }
        const std::vector<std::int32_t> ids = temporal_->match(normals, rhos);
        std::vector<std::int32_t> detected(grid.pixels(), -1);
        for (std::size_t k = 0; k < out.planes.size(); ++k) {
            out.planes[k].track = ids[k];
            for (const Index i : out.planes[k].region) detected[grid.pixel_of(i)] = ids[k];
        }
        out.integration = temporal_->update(detected);
        out.steady = temporal_->steady();
        out.integration_ms = clock.elapsed_ms();
    }

    PsoPlaneDetectorOptions options_;
    std::uint64_t seed_;
    std::optional<PsoSeeds> pso_;
    std::optional<TemporalIntegration> temporal_;
    std::vector<GravityPosition> previous_gravity_;
    std::vector<std::int32_t> previous_labels_;
    std::uint64_t frame_ = 0;
    // Per-frame maps, kept so that a frame loop reuses their storage.
    PixelGrid grid_;
    SpdField field_;
};

}  // namespace shapesac::region
