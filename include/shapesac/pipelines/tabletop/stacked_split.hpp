// shapesac/pipelines/tabletop/stacked_split.hpp — a refused solid cut where
// one object rests on another.
//
// A box stacked on another, its sides flush with or turned against the
// lower one's, can leave the surface split one convex solid: the lower
// box's top meets the upper box's sides at a concave crease that the
// smoothed normals of the depth edge round off. Neither box then explains
// the whole. An object resting on another stands on its top, a horizontal
// surface below the solid's own top (both parallel to the table: the
// support relation of assign_support). So a refused solid that shows such a
// lower top is cut at its height: the points up to it (within the fit's
// threshold) are the lower object, those above it the upper one, and each
// part is judged like any solid. This is the issue's "extract models one
// after another inside the region" where the surface split is not enough.
#pragma once

#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/pipelines/tabletop/solids.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines::tabletop {

/// The rows of `s` that `keep` marks, with their faces renumbered.
inline SolidPoints subset_of(const SolidPoints& s, const std::vector<char>& keep) {
    SolidPoints u;
    u.camera = s.camera;
    const auto n = Eigen::Index(std::count(keep.begin(), keep.end(), char(1)));
    u.q.resize(n, 3);
    u.nq.resize(n, 3);
    std::vector<int> renumber(s.faces.size(), -1);
    Eigen::Index row = 0;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
        if (!keep[std::size_t(i)]) continue;
        u.q.row(row) = s.q.row(i);
        u.nq.row(row) = s.nq.row(i);
        const int f = s.face[std::size_t(i)];
        if (f < 0) {
            u.face.push_back(-1);
            ++u.curved;
        } else {
            if (renumber[std::size_t(f)] < 0) {
                renumber[std::size_t(f)] = int(u.faces.size());
                u.faces.push_back({s.faces[std::size_t(f)].normal, 0});
            }
            u.face.push_back(renumber[std::size_t(f)]);
            ++u.faces[std::size_t(renumber[std::size_t(f)])].points;
        }
        ++row;
    }
    return u;
}

/// The heights (medians of their points' z) of the horizontal faces of `s`
/// that lie below its top by more than the least box height, lowest first.
inline std::vector<double> lower_tops(const SolidPoints& s, double top, const TabletopObjectsOptions& o) {
    const double cos_tol = std::cos(deg_to_rad(o.face_angle_tolerance_deg));
    const std::size_t setting = detail::setting_face_points(std::size_t(s.q.rows()), o);
    std::vector<std::vector<double>> z(s.faces.size());
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
        const int f = s.face[std::size_t(i)];
        if (f >= 0 && std::abs(s.faces[std::size_t(f)].normal.z()) >= cos_tol) z[std::size_t(f)].push_back(s.q(i, 2));
    }
    std::vector<double> heights;
    for (std::vector<double>& v : z) {
        if (v.size() < setting) continue;
        const double height = quantile(v, 0.5);
        if (height < top - o.box_height_min) heights.push_back(height);
    }
    std::sort(heights.begin(), heights.end());
    return heights;
}

/// Refused solids cut at a lower top into two objects, each no visible
/// point refutes; the cut parts replace the solid in `objects`.
inline void split_stacked(std::vector<RefusedSolid>& refused, std::vector<SolidObject>& objects, const SeeThroughFrame& frame,
                          const TabletopObjectsOptions& o, std::uint64_t seed) {
    for (std::size_t k = 0; k < refused.size();) {
        const SolidPoints& s = refused[k].points;
        const Eigen::Index n = s.q.rows();
        std::vector<double> z(static_cast<std::size_t>(n));
        for (Eigen::Index i = 0; i < n; ++i) z[std::size_t(i)] = s.q(i, 2);
        const double top = upper_quantile(z, 0.99);
        const double band = o.threshold_at(mean_depth(s), o.box_threshold);
        bool cut = false;
        for (const double height : lower_tops(s, top, o)) {
            std::vector<char> below(std::size_t(n), 0), above(std::size_t(n), 0);
            std::vector<std::int32_t> low_members, high_members;
            for (Eigen::Index i = 0; i < n; ++i) {
                const bool low = s.q(i, 2) <= height + band;
                (low ? below : above)[std::size_t(i)] = 1;
                (low ? low_members : high_members).push_back(refused[k].members[std::size_t(i)]);
            }
            if (low_members.size() < o.min_cluster_points || high_members.size() < o.min_cluster_points) continue;
            std::string why;
            const SolidPoints lower = subset_of(s, below), upper = subset_of(s, above);
            auto a = classify_solid(lower, mean_depth(lower), o, seed + 2 * k, why);
            auto b = classify_solid(upper, mean_depth(upper), o, seed + 2 * k + 1, why);
            std::size_t through = 0;
            if (!a || !b || !solid_holds(a->fit, low_members, frame, through) || !solid_holds(b->fit, high_members, frame, through)) continue;
            a->members = std::move(low_members);
            b->members = std::move(high_members);
            objects.push_back(std::move(*a));
            objects.push_back(std::move(*b));
            cut = true;
            break;
        }
        if (cut)
            refused.erase(refused.begin() + std::ptrdiff_t(k));
        else
            ++k;
    }
}

}  // namespace shapesac::pipelines::tabletop
