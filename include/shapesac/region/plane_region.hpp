// shapesac/region/plane_region.hpp — plane regions from the SPD field (paper 001, Eq. 4).
//
// The RegionPredicate of Eq. 4: a neighbour k joins the seed's plane when
//     n_ref . n_k ~ 1   and   rho_ref ~ rho_k,
// both taken from the SPD at each point, compared with the seed (not with the
// last accepted point, so a region cannot drift along a curved surface).
// Two options for raw sensor noise (off by default, see PlaneGrowingOptions):
// rho_k from the reference's angles, and a reference refitted as it grows.
//
// Boundary completion (our addition): SPD needs its three vectors on one
// plane, so within step_px of a crease or an occluding edge no SPD plane
// exists and Eq. 4 cannot accept the point. After growing, each region gets a
// least-squares plane; every unlabelled point within `boundary_rings` hops of
// regions collects them as candidates and joins the one whose plane is
// nearest, if within `boundary_distance`. Candidates are collected before
// anything is assigned, so the result does not depend on the visiting order.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/region/region_growing.hpp>
#include <shapesac/region/simplified_plane_detector.hpp>
#include <shapesac/region/span_growing.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <type_traits>
#include <vector>

namespace shapesac::region {

struct PlaneGrowingOptions {
    /// Eq. 4, n_ref . n_k ~ 1: the largest angle between the normals, degrees.
    double max_normal_angle_deg = 5.0;
    /// Eq. 4, rho_ref ~ rho_k: the largest difference, metres.
    double max_rho_difference = 0.02;
    /// Eq. 4's rho_k: false (the paper read literally) takes rho_k from the
    /// point's own SPD normal, so normal noise of delta moves it by about
    /// |p| delta; true evaluates Eq. 3 at p_k with the reference's angles,
    /// i.e. the point's distance to the reference plane (robust on raw ToF).
    bool rho_from_reference_normal = false;
    /// The reference (n_ref, rho_ref) becomes the region's least-squares plane
    /// each time the region doubles (from 32 points), so a noisy seed normal
    /// does not stop a large plane early. Off: the seed's SPD, as in the paper.
    bool refit_reference = false;
    /// Regions with fewer points are dropped.
    std::size_t min_region_size = 40;
    /// Boundary completion: rings of unlabelled points to absorb (0: none;
    /// default: the SPD stencil's reach).
    int boundary_rings = 3;
    /// Boundary completion: the largest point-to-plane distance, metres.
    double boundary_distance = 0.005;
    /// Wall-clock budget for the growing (GrowingOptions::time_budget_ms):
    /// when it runs out, the regions grown so far are returned with
    /// regions.deadline_reached set, and boundary completion is skipped.
    std::optional<double> time_budget_ms;

    void validate() const {
        if (!(max_normal_angle_deg > 0.0 && max_normal_angle_deg < 90.0))
            shapesac::detail::require(false, "max_normal_angle_deg", "in (0, 90)", max_normal_angle_deg);
        if (!(max_rho_difference > 0.0) || !std::isfinite(max_rho_difference))
            shapesac::detail::require(false, "max_rho_difference", "a finite distance > 0", max_rho_difference);
        if (min_region_size == 0) shapesac::detail::throw_invalid("min_region_size must be >= 1 (got 0)");
        if (boundary_rings < 0 || boundary_rings > 64) shapesac::detail::require(false, "boundary_rings", "in [0, 64]", boundary_rings);
        if (!(boundary_distance > 0.0) || !std::isfinite(boundary_distance))
            shapesac::detail::require(false, "boundary_distance", "a finite distance > 0", boundary_distance);
        if (time_budget_ms && !(*time_budget_ms >= 0.0)) shapesac::detail::require(false, "time_budget_ms", ">= 0", *time_budget_ms);
    }
};

/// Eq. 4 as a RegionPredicate over an SpdField (with the options above).
class SpdPlanePredicate {
public:
    SpdPlanePredicate(const SpdField& field, double max_normal_angle_rad, double max_rho_difference,
                      const PointMatrix* points = nullptr, bool rho_from_reference_normal = false, bool refit_reference = false)
        : field_(&field), points_(points), min_cos_(float(std::cos(max_normal_angle_rad))), max_rho_(float(max_rho_difference)),
          rho_from_reference_(rho_from_reference_normal && points), refit_(refit_reference && points) {}

    /// True when accept() compares a candidate with the seed's plane only (no
    /// refit): then a region does not depend on the visiting order.
    bool compares_with_seed_only() const noexcept { return !refit_; }

    bool begin(Index seed) {
        if (!field_->valid[seed]) return false;  // no SPD plane at the seed (Eq. 1 failed)
        ref_n_ = field_->normal(seed);
        ref_rho_ = field_->rho(seed);
        count_ = 0;
        next_refit_ = 32;
        sum_.setZero();
        scatter_.setZero();
        return true;
    }
    bool accept(Index, Index k) const {
        if (!field_->valid[k]) return false;
        const auto& f = field_->planes[k];
        const float dot = ref_n_.x() * f[0] + ref_n_.y() * f[1] + ref_n_.z() * f[2];
        if (std::abs(dot) < min_cos_) return false;
        float rho;
        if (rho_from_reference_) {
            const auto& p = *points_;
            rho = ref_n_.x() * p(k, 0) + ref_n_.y() * p(k, 1) + ref_n_.z() * p(k, 2);
        } else {
            rho = dot < 0.f ? -f[3] : f[3];  // the same plane with the other orientation
        }
        return std::abs(rho - ref_rho_) <= max_rho_;
    }
    void added(Index i) {
        if (refit_) add_to_reference(i);  // kept small so that the growing loops inline the test
    }
    const Eigen::Vector3f& reference_normal() const noexcept { return ref_n_; }
    float reference_rho() const noexcept { return ref_rho_; }

private:
    void add_to_reference(Index i) {
        const auto& p = *points_;
        const Eigen::Vector3d q(p(i, 0), p(i, 1), p(i, 2));
        if (count_ == 0) origin_ = q;  // accumulate relative to the seed: no cancellation far from the origin
        const Eigen::Vector3d d = q - origin_;
        sum_ += d;
        scatter_.noalias() += d * d.transpose();
        if (++count_ < next_refit_) return;
        next_refit_ *= 2;
        const Eigen::Vector3d mean = sum_ / double(count_);
        const Eigen::Matrix3d cov = scatter_ / double(count_) - mean * mean.transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
        if (eig.info() != Eigen::Success) return;
        const auto lambda = eig.eigenvalues();
        if (!(lambda(1) > 1e-12 * lambda(2))) return;  // still line-like
        Eigen::Vector3d n = eig.eigenvectors().col(0).normalized();
        double rho = n.dot(origin_ + mean);
        if (n.dot(ref_n_.cast<double>()) < 0.0) {
            n = -n;
            rho = -rho;
        }
        ref_n_ = n.cast<float>();
        ref_rho_ = float(rho);
    }

    const SpdField* field_;
    const PointMatrix* points_;
    float min_cos_;
    float max_rho_;
    bool rho_from_reference_;
    bool refit_;
    Eigen::Vector3f ref_n_ = Eigen::Vector3f::UnitZ();
    float ref_rho_ = 0.f;
    std::size_t count_ = 0, next_refit_ = 32;
    Eigen::Vector3d origin_ = Eigen::Vector3d::Zero(), sum_ = Eigen::Vector3d::Zero();
    Eigen::Matrix3d scatter_ = Eigen::Matrix3d::Zero();
};

/// Plane regions: the generic Regions plus each region's seed SPD plane and least-squares plane.
struct PlaneRegions {
    Regions regions;
    std::vector<SpdPlane> seed_planes;    ///< SPD at each region's seed (Eqs. 1-3)
    std::vector<Plane<float>> fits;       ///< PCA over the region's points
    std::vector<Eigen::Vector3d> centroids;
    std::size_t boundary_points = 0;      ///< points added by boundary completion
};

namespace detail {

/// What boundary completion collects: a slot per reached unlabelled point,
/// with up to four candidate regions in the order they reached it.
struct BoundaryCandidates {
    static constexpr std::size_t kMaxCandidates = 4;
    using Candidates = std::array<std::int32_t, kMaxCandidates>;
    std::vector<std::int32_t> slot;  // reached unlabelled point -> its candidate slot
    std::vector<Candidates> candidates;
    std::vector<int> ring_of;        // per slot: the ring that first reached it
    std::vector<Index> reached, frontier, next;

    explicit BoundaryCandidates(Index n) : slot(n, -1) {}

    /// The slot of point j, opened (first reached in `ring`, queued on `queue`) if new.
    Candidates& reach(Index j, int ring, std::vector<Index>& queue) {
        if (slot[j] < 0) {
            slot[j] = std::int32_t(candidates.size());
            Candidates c;
            c.fill(kUnassigned);
            candidates.push_back(c);
            ring_of.push_back(ring);
            reached.push_back(j);
            queue.push_back(j);
        }
        return candidates[std::size_t(slot[j])];
    }
    static void add(Candidates& c, std::int32_t r) {
        for (auto& x : c) {
            if (x == r) return;
            if (x == kUnassigned) {
                x = r;
                return;
            }
        }
    }
};

/// Ring 1 over any neighbourhood: the unlabelled points next to a region,
/// with those regions as candidates (points in index order).
template <class Query>
void boundary_ring_one(const Query& query, const Regions& regions, BoundaryCandidates& b) {
    const auto n = Index(regions.labels.size());
    for (Index j = 0; j < n; ++j) {
        if (regions.labels[j] != kUnassigned) continue;
        query.for_each_neighbour(j, [&](Index i) {
            const std::int32_t r = regions.labels[i];
            if (r == kUnassigned) return;
            BoundaryCandidates::add(b.reach(j, 0, b.frontier), r);
        });
    }
}

/// Ring 1 over the pixel grid, the same points and candidates in the same
/// order: the labels are laid out as an image with a one-pixel border of
/// "no region", so a point's eight neighbours are eight loads at fixed
/// offsets (no pixel-to-point lookup, no border test).
inline void boundary_ring_one(const GridNeighbours& query, const Regions& regions, BoundaryCandidates& b) {
    const PixelGrid& grid = query.grid();
    const auto n = Index(regions.labels.size());
    const int w = grid.width(), h = grid.height();
    const std::ptrdiff_t pw = std::ptrdiff_t(w) + 2;
    std::vector<std::int32_t> image(std::size_t(pw) * std::size_t(h + 2), kUnassigned);
    for (int row = 0; row < h; ++row) {
        std::int32_t* out = image.data() + std::ptrdiff_t(row + 1) * pw + 1;
        for (int col = 0; col < w; ++col) {
            const std::int32_t i = grid.at_unchecked(std::size_t(row) * std::size_t(w) + std::size_t(col));
            if (i >= 0) out[col] = regions.labels[std::size_t(i)];
        }
    }
    const int count = query.connectivity() == Connectivity::Eight ? 8 : 4;
    std::ptrdiff_t offsets[8];
    for (int k = 0; k < 8; ++k) offsets[k] = GridNeighbours::kOffsets[k][0] * pw + GridNeighbours::kOffsets[k][1];
    const auto visit = [&](Index j, const std::int32_t* centre) {
        for (int k = 0; k < count; ++k) {
            const std::int32_t r = centre[offsets[k]];
            if (r != kUnassigned) BoundaryCandidates::add(b.reach(j, 0, b.frontier), r);
        }
    };
    if (grid.ascending()) {  // pixel order is index order: walk the image
        for (int row = 0; row < h; ++row) {
            const std::int32_t* centre = image.data() + std::ptrdiff_t(row + 1) * pw + 1;
            for (int col = 0; col < w; ++col) {
                if (centre[col] != kUnassigned) continue;  // labelled, or no point
                const std::int32_t j = grid.at_unchecked(std::size_t(row) * std::size_t(w) + std::size_t(col));
                if (j >= 0) visit(Index(j), centre + col);
            }
        }
        return;
    }
    for (Index j = 0; j < n; ++j)
        if (regions.labels[j] == kUnassigned) visit(j, image.data() + std::ptrdiff_t(grid.row_of(j) + 1) * pw + grid.col_of(j) + 1);
}

}  // namespace detail

/// Boundary completion (see the file comment). `fits[r]` is region r's plane.
/// Every unlabelled point within `rings` hops of some regions (through
/// unlabelled points) collects those regions as candidates and goes to the one
/// whose plane is nearest, if within `max_distance`; so a point at a crease
/// goes to its own face even when the other face's region is one hop closer.
/// Added points are appended to their region's members in index order.
template <class Query>
std::size_t complete_boundaries(const Query& query, const PointCloud& cloud, const std::vector<Plane<float>>& fits, int rings,
                                double max_distance, Regions& regions) {
    using detail::BoundaryCandidates;
    const auto n = Index(regions.labels.size());
    BoundaryCandidates b(n);
    detail::boundary_ring_one(query, regions, b);  // reached in ascending index order
    const std::size_t ring_one = b.reached.size();
    // Further rings: candidates flow outwards through unlabelled points.
    for (int ring = 1; ring < rings && !b.frontier.empty(); ++ring) {
        b.next.clear();
        for (const Index i : b.frontier) {
            query.for_each_neighbour(i, [&](Index j) {
                if (regions.labels[j] != kUnassigned) return;
                if (b.slot[j] >= 0 && b.ring_of[std::size_t(b.slot[j])] != ring) return;  // reached in an earlier ring
                BoundaryCandidates::Candidates& c = b.reach(j, ring, b.next);
                const BoundaryCandidates::Candidates from = b.candidates[std::size_t(b.slot[i])];
                for (const std::int32_t r : from)
                    if (r != kUnassigned) BoundaryCandidates::add(c, r);
            });
        }
        b.frontier.swap(b.next);
    }
    // Index order: ring 1 is sorted already, the later rings are merged in.
    std::sort(b.reached.begin() + std::ptrdiff_t(ring_one), b.reached.end());
    std::inplace_merge(b.reached.begin(), b.reached.begin() + std::ptrdiff_t(ring_one), b.reached.end());
    const auto& pts = cloud.points();
    std::size_t added = 0;
    std::vector<std::int32_t> decided(b.reached.size(), kUnassigned);
    for (std::size_t t = 0; t < b.reached.size(); ++t) {
        const Index j = b.reached[t];
        const Eigen::Vector3f p = pts.row(j).transpose();
        float best = float(max_distance);
        for (const std::int32_t r : b.candidates[std::size_t(b.slot[j])]) {
            if (r == kUnassigned) continue;
            const float d = fits[std::size_t(r)].distance(p);
            if (d < best || (d == best && (decided[t] == kUnassigned || r < decided[t]))) {
                best = d;
                decided[t] = r;
            }
        }
    }
    for (std::size_t t = 0; t < b.reached.size(); ++t) {
        if (decided[t] == kUnassigned) continue;
        regions.labels[b.reached[t]] = decided[t];
        regions.members[std::size_t(decided[t])].push_back(b.reached[t]);
        ++added;
    }
    return added;
}

/// SPD-seeded plane growing: Eq. 4 from each seed in `order`, a PCA plane
/// per region, then boundary completion. `query` must index `cloud`.
template <class Query, class Order>
PlaneRegions grow_planes(const Query& query, const PointCloud& cloud, const SpdField& field, Order& order,
                         const PlaneGrowingOptions& options = {}) {
    options.validate();
    if (cloud.empty()) shapesac::detail::throw_invalid("grow_planes: the cloud is empty");
    if (query.size() != cloud.size() || field.size() != cloud.size())
        shapesac::detail::throw_invalid("grow_planes: the neighbour query, the SPD field and the cloud differ in size");
    constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
    SpdPlanePredicate predicate(field, options.max_normal_angle_deg * kDegToRad, options.max_rho_difference, &cloud.points(),
                                options.rho_from_reference_normal, options.refit_reference);
    GrowingOptions growing;
    growing.min_region_size = options.min_region_size;
    growing.breadth_first = options.refit_reference;  // refits want compact regions
    growing.time_budget_ms = options.time_budget_ms;
    PlaneRegions out;
    if constexpr (std::is_same_v<Query, GridNeighbours>) {
        // Eq. 4 against the seed only: the same regions, filled a row span at a time.
        out.regions = predicate.compares_with_seed_only() ? grow_regions_by_spans(query, predicate, order, growing)
                                                          : grow_regions(query, predicate, order, growing);
    } else {
        out.regions = grow_regions(query, predicate, order, growing);
    }
    const auto view = cloud.view();
    for (std::size_t r = 0; r < out.regions.size(); ++r) {
        const Index seed = out.regions.seeds[r];
        SpdPlane s;
        s.normal = field.normal(seed);
        s.rho = field.rho(seed);
        out.seed_planes.push_back(s);
        auto fit = Plane<float>::fit(view, out.regions.members[r]);
        // A region of coplanar SPD points always has a plane; fall back to the seed's if PCA refuses.
        Plane<float> plane = fit ? fit->plane : s.plane();
        out.fits.push_back(plane.offset() > 0.f ? plane.flipped() : plane);  // n . p = rho >= 0, as SPD
        out.centroids.push_back(fit ? fit->centroid : view.point(seed).cast<double>());
    }
    if (options.boundary_rings > 0 && !out.regions.members.empty() && !out.regions.deadline_reached)
        out.boundary_points = complete_boundaries(query, cloud, out.fits, options.boundary_rings, options.boundary_distance, out.regions);
    // Members ascending, rebuilt from the labels (a sort per region costs more).
    for (auto& m : out.regions.members) m.clear();
    for (Index i = 0; i < Index(out.regions.labels.size()); ++i)
        if (out.regions.labels[i] != kUnassigned) out.regions.members[std::size_t(out.regions.labels[i])].push_back(i);
    return out;
}

}  // namespace shapesac::region
