// shapesac/pipelines/scene_shapes/assignment.hpp — the scene detector's
// verification of a candidate on every unassigned point (refit and the
// connected component of its support), the preference for the cheaper type,
// and the final assignment of points to shapes (see ../scene_shapes.hpp).
#pragma once

#include <shapesac/pipelines/scene_shapes/cell_grid.hpp>
#include <shapesac/pipelines/scene_shapes/types.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace shapesac::scene_shapes_detail {

/// The points being verified: rows of P (points) and N (unit normals), row
/// k being point global[k] of the cloud, and the connectivity grid.
struct Candidates {
    const PointMatrix& P;
    const PointMatrix& N;
    const std::vector<Index>& global;
    const CellGrid& grid;
};

/// Refit on the inliers, then keep the largest connected component of the
/// refitted model's inliers; twice (the second refit sees the component
/// only). Returns the support (rows of P) and updates `m`.
inline std::vector<Index> verify(AnyModel& m, const Candidates& at, float threshold) {
    const CloudView v = view_of(at.P, at.N);
    std::vector<Index> support = inliers_of(m, v, threshold);
    for (int pass = 0; pass < 2 && support.size() >= 8; ++pass) {
        if (auto r = refit(m, v, support)) m = *r;
        support = at.grid.largest_component(inliers_of(m, v, threshold), at.global);
    }
    return support;
}

/// Cheapest type first where it explains as much: a curved shape whose
/// support a plane explains (90 % of its size) becomes that plane; a cone
/// that a cylinder explains, that cylinder.
inline void prefer_simpler(AnyModel& m, const Candidates& at, std::vector<Index>& support, float threshold,
                           const SceneShapesOptions& options) {
    const CloudView v = view_of(at.P, at.N);
    const auto try_replace = [&](std::optional<AnyModel> simpler) {
        if (!simpler) return;
        std::vector<Index> s = verify(*simpler, at, threshold);
        if (double(s.size()) >= 0.9 * double(support.size())) {
            m = *simpler;
            support = std::move(s);
        }
    };
    if (options.cylinders) {
        if (const auto* c = std::get_if<ConeM>(&m)) {
            // The cylinder through the cone's mid-section.
            double t = 0.0;
            for (const Index i : support) t += double((v.point(i) - c->apex()).dot(c->axis()));
            t /= double(std::max<std::size_t>(support.size(), 1));
            const double radius = t * std::tan(double(c->half_angle()));
            if (radius > 0 && std::isfinite(radius)) {
                const CylinderM start = CylinderM::from_raw(c->apex() + float(t) * c->axis(), c->axis(), float(radius));
                try_replace(refit(AnyModel(start), v, support));
            }
        }
    }
    if (options.planes && !std::holds_alternative<PlaneM>(m)) {
        if (const auto f = Plane<float>::fit(v, support)) try_replace(AnyModel(f->plane));
    }
}

/// Each point to the shape with the smallest residual among those it is an
/// inlier of and whose support it touches (its connectivity cell or one of
/// the 26 around it); shapes left with fewer than min_points points are
/// dropped and the assignment repeated without them.
inline void final_assignment(const PointCloud& input, const PointMatrix& normals, const std::vector<Index>& working,
                             const std::vector<AnyModel>& found, const std::vector<std::vector<Index>>& found_inliers, float threshold,
                             const CellGrid& grid, std::size_t min_points, SceneShapesResult& out) {
    const std::size_t n = working.size(), shapes = found.size();
    if (shapes == 0) return;
    PointMatrix wp(Eigen::Index(n), 3), wn(Eigen::Index(n), 3);
    for (std::size_t k = 0; k < n; ++k) {
        wp.row(Eigen::Index(k)) = input.points().row(working[k]);
        wn.row(Eigen::Index(k)) = normals.row(working[k]).normalized();
    }
    const CloudView wv = view_of(wp, wn);
    // Per shape, the cells its support occupies or touches.
    std::vector<std::vector<std::uint8_t>> near(shapes);
    for (std::size_t s = 0; s < shapes; ++s) near[s] = grid.dilated(found_inliers[s]);
    std::vector<int> cell_of(n);
    for (std::size_t k = 0; k < n; ++k) cell_of[k] = grid.cell_of(working[k]);
    // Residuals of every shape on every working point.
    std::vector<std::vector<float>> res(shapes, std::vector<float>(n));
    for (std::size_t s = 0; s < shapes; ++s)
        for (Index b = 0; b < Index(n); b += 4096) residuals(found[s], wv, b, std::min<Index>(4096, Index(n) - b), res[s].data() + b);
    std::vector<char> alive(shapes, 1);
    std::vector<int> owner(n, -1);
    for (int round = 0; round < 4; ++round) {
        std::vector<std::size_t> count(shapes, 0);
        for (std::size_t k = 0; k < n; ++k) {
            int best = -1;
            float best_r = threshold;
            for (std::size_t s = 0; s < shapes; ++s) {
                if (!alive[s] || !(res[s][k] < best_r)) continue;
                if (!near[s][std::size_t(cell_of[k])]) continue;
                best = int(s);
                best_r = res[s][k];
            }
            owner[k] = best;
            if (best >= 0) ++count[std::size_t(best)];
        }
        bool dropped = false;
        for (std::size_t s = 0; s < shapes; ++s)
            if (alive[s] && count[s] < min_points) {
                alive[s] = 0;
                dropped = true;
            }
        if (!dropped) break;
    }
    // The shapes, largest first.
    std::vector<std::vector<Index>> members(shapes);
    std::vector<double> ssr(shapes, 0.0);
    for (std::size_t k = 0; k < n; ++k)
        if (owner[k] >= 0 && alive[std::size_t(owner[k])]) {
            members[std::size_t(owner[k])].push_back(working[k]);
            ssr[std::size_t(owner[k])] += double(res[std::size_t(owner[k])][k]) * double(res[std::size_t(owner[k])][k]);
        }
    std::vector<std::size_t> order;
    for (std::size_t s = 0; s < shapes; ++s)
        if (alive[s] && members[s].size() >= min_points) order.push_back(s);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return members[a].size() > members[b].size(); });
    for (const std::size_t s : order) {
        SceneShape shape;
        shape.type = type_of(found[s]);
        std::visit(
            [&](const auto& model) {
                using M = std::decay_t<decltype(model)>;
                if constexpr (std::is_same_v<M, PlaneM>) shape.model = model;
                else if constexpr (std::is_same_v<M, CylinderM>) shape.model = model.template cast<float, IgnoreNormals>();
                else if constexpr (std::is_same_v<M, SphereM>) shape.model = model.template cast<float, SphereFromFourPoints, IgnoreNormals>();
                else shape.model = model.template cast<float, IgnoreNormals>();
            },
            found[s]);
        shape.inliers = members[s];
        shape.rms = std::sqrt(ssr[s] / double(members[s].size()));
        shape.bounds_min = shape.bounds_max = input.point(members[s].front());
        for (const Index i : members[s]) {
            shape.bounds_min = shape.bounds_min.cwiseMin(input.point(i));
            shape.bounds_max = shape.bounds_max.cwiseMax(input.point(i));
            out.label[std::size_t(i)] = int(out.shapes.size());
        }
        out.shapes.push_back(std::move(shape));
    }
}

}  // namespace shapesac::scene_shapes_detail
