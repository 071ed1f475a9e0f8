// shapesac/pipelines/tabletop/surface_segments.hpp — one region of object
// points split into smooth surfaces, and the surfaces grouped into solids.
//
// A Euclidean region above the table can hold several objects: two boxes
// touching, a box on a box, a can in front of a box. Their surfaces meet at
// depth discontinuities (no edge in the surface graph) and at creases. The
// split follows the region-growing segmentations of organized depth images
// (planes grown against a running least-squares plane, as in Poppinga et al.
// 2008, "Fast plane detection and polygonalization in noisy 3D range
// images"; curved pieces grown on smoothly turning normals, Rabbani et al.
// 2006, "Segmentation of point clouds using smoothness constraint"):
//   1. planes: from seeds in order of how well a point's normal agrees with
//      its neighbours', a face grows to neighbours within the depth-noise
//      distance of its plane whose normals agree with it; a grown piece is a
//      face only if its normals agree with the plane on average (a strip of a
//      cylinder grows too, but its normals fan out);
//   2. the creases the normal window blurs are absorbed by the face whose
//      plane they lie on, a few pixels deep;
//   3. curved pieces: the rest, grown while neighbouring normals turn slowly.
// The pieces are then grouped into solids by local convexity (Stein et al.
// 2014, "Object partitioning using local convexity", LCCP): two adjacent
// pieces belong to one object when they meet at a convex edge — the faces of
// a box, a can's side and its lid — and to two objects when the edge is
// concave: a box standing on another, a can touching a box.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/radix_sort.hpp>
#include <shapesac/pipelines/tabletop/surface_graph.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

namespace shapesac::pipelines::tabletop {

struct SegmentationOptions {
    /// Point-to-face distance floor (metres): a Kinect's depth quantisation
    /// at 1 m plus a cardboard face's warp; it grows as 3 sigma(d).
    double plane_threshold = 0.004;
    double depth_noise = 1.425e-3;  ///< sigma(d) = depth_noise * d^2
    /// A point joins a face when its normal is within this of the face's: it
    /// stops the growth at a crease (where the distance alone lets the next
    /// face in for a few millimetres). The normals of a face seen at a grazing
    /// angle (a box's top from a low camera) scatter by 15 degrees and more.
    double plane_normal_deg = 30.0;
    /// A grown piece is flat when it bends less than this (1/m, the largest
    /// principal curvature of a quadric fitted to it): a surface bending less
    /// than a 25 cm radius is a face, where every cylinder up to the largest
    /// radius (12 cm) bends twice as much. A strip grown on a cylinder is
    /// curved, and its points are left to the curved pass.
    double plane_max_curvature = 4.0;
    /// ... and when the bend explains at least this share of the residuals
    /// about the plane: on a cylinder strip the sagitta dominates them, on a
    /// face seen at a grazing angle (few pixels deep, noisy along the rays)
    /// the fitted curvature is noise and explains little.
    double plane_min_explained = 0.3;
    /// Bent more than this (1/m: a 4 cm radius, a can's), a piece is curved
    /// whatever share of the residuals the bend explains: a crease between
    /// two faces, or a cup's wall.
    double plane_sure_curvature = 25.0;
    /// Curved pieces: neighbouring normals (a pixel apart) within this. A
    /// can of 3.3 cm radius at 1.2 m turns by 4 degrees per pixel.
    double curved_normal_deg = 10.0;
    std::size_t min_plane_points = 60;   ///< a face smaller than this is left to the curved pass
    std::size_t min_curved_points = 60;  ///< a piece smaller than this belongs to no solid by itself
    int absorb_rings = 3;  ///< pixels of blurred crease a face takes back (its normals' window is 4 pixels)
    /// Adjacent pieces whose normals are within this are one surface
    /// whatever their positions (LCCP's smoothness tolerance).
    double coplanar_deg = 10.0;
    std::size_t min_contact = 3;  ///< graph edges (or shared gaps) that make two pieces adjacent
    /// Convexity is judged on each side's points within this of the contact
    /// (LCCP judges supervoxels of about this size): near enough to see the
    /// edge, far enough that the depth noise does not decide it.
    double contact_radius = 0.04;

    double threshold_at(double depth) const noexcept { return std::max(plane_threshold, 3.0 * depth_noise * depth * depth); }
};

struct SurfaceSegment {
    std::vector<std::int32_t> members;  ///< points of the region's cloud
    bool planar = false;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< the plane's (planar) or the mean normal, toward the camera
    double offset = 0.0;                                ///< planar: normal . p = offset
    double spread_deg = 0.0;                            ///< mean angle of the members' normals to `normal`
    double curvature = 0.0;                             ///< planar: the largest principal curvature of its quadric (1/m)
};

struct Segmentation {
    std::vector<std::int32_t> label;  ///< per point: its segment, -1 none
    std::vector<SurfaceSegment> segments;
    std::vector<std::vector<std::size_t>> solids;  ///< segments grouped by convexity, largest first
};

namespace detail {

constexpr double kDegToRad = 0.017453292519943295;
constexpr std::int32_t kNotFace = -3;  ///< during the face pass: on a piece found curved

/// Least-squares plane of points (sums about a reference point, for float
/// coordinates far from the origin).
struct PlaneSums {
    Eigen::Vector3d ref = Eigen::Vector3d::Zero(), s1 = Eigen::Vector3d::Zero();
    Eigen::Matrix3d s2 = Eigen::Matrix3d::Zero();
    std::size_t n = 0;
    void add(const Eigen::Vector3d& p) {
        const Eigen::Vector3d q = p - ref;
        s1 += q;
        s2.noalias() += q * q.transpose();
        ++n;
    }
    Eigen::Vector3d centroid() const { return ref + s1 / double(n); }
    /// The unit normal facing the camera at the origin.
    Eigen::Vector3d normal() const {
        const Eigen::Vector3d m = s1 / double(n);
        const Eigen::Matrix3d cov = s2 / double(n) - m * m.transpose();
        Eigen::Vector3d v = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
        if (v.dot(centroid()) > 0) v = -v;
        return v;
    }
};

/// The bend of points about their plane: the largest principal curvature
/// (1/m) of the quadric w = a u^2 + b uv + c v^2 + d u + e v + f fitted to
/// them in the frame of the plane (0 on a plane, 1 / r across a cylinder of
/// radius r), and the share of the plane's squared residuals the quadric
/// explains (near 0 when the curvature is the noise's: a face seen at a
/// grazing angle, few pixels deep; near 1 on a cylinder).
struct Bend {
    double curvature = 0.0;
    double explained = 0.0;
};

template <class Points>
Bend bend_of(const Points& pts, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal) {
    const Eigen::Vector3d e1 =
        (std::abs(normal.x()) < 0.9 ? normal.cross(Eigen::Vector3d::UnitX()) : normal.cross(Eigen::Vector3d::UnitY())).normalized();
    const Eigen::Vector3d f2 = normal.cross(e1);
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    double ww = 0;
    std::size_t n = 0;
    pts([&](const Eigen::Vector3d& p) {
        const Eigen::Vector3d d = p - centre;
        const double u = d.dot(e1), v = d.dot(f2), w = d.dot(normal);
        Eigen::Matrix<double, 6, 1> row;
        row << u * u, u * v, v * v, u, v, 1.0;
        ata.noalias() += row * row.transpose();
        atb += row * w;
        ww += w * w;
        ++n;
    });
    if (n < 6) return {};
    const Eigen::Matrix<double, 6, 1> x = ata.ldlt().solve(atb);
    if (!x.allFinite()) return {};
    Eigen::Matrix2d hess;
    hess << 2 * x(0), x(1), x(1), 2 * x(2);
    Bend b;
    b.curvature = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(hess).eigenvalues().cwiseAbs().maxCoeff();
    // Residual sums: the plane's is sum w^2 (w measured from the plane
    // itself); the quadric's is sum w^2 - x . A^T w at its least squares.
    const double rss_quadric = std::max(0.0, ww - x.dot(atb));
    b.explained = ww > 0 ? 1.0 - rss_quadric / ww : 0.0;
    return b;
}

inline Eigen::Vector3d point_of(const PointCloud& c, std::size_t i) { return c.point(Index(i)).cast<double>(); }
inline bool normal_ok(const PointMatrix& N, std::size_t i) { return std::isfinite(N(Eigen::Index(i), 0)); }
inline Eigen::Vector3d normal_of(const PointMatrix& N, std::size_t i) { return N.row(Eigen::Index(i)).transpose().cast<double>(); }

/// Seeds: points with a normal, the best agreement with their neighbours' first.
inline std::vector<std::int32_t> seed_order(const SurfaceGraph& g, const PointMatrix& N) {
    const std::size_t n = g.points();
    std::vector<float> agree(n, -2.f);
    for (std::size_t i = 0; i < n; ++i) {
        if (!normal_ok(N, i)) continue;
        double s = 0;
        int m = 0;
        g.for_each_neighbour(i, [&](std::size_t j) {
            if (normal_ok(N, j)) s += double(N.row(Eigen::Index(i)).dot(N.row(Eigen::Index(j)))), ++m;
        });
        if (m >= 3) agree[i] = float(s / m) + 0.f;  // + 0: -0 becomes +0, its equal in the sort below
    }
    // Agreement descending, ties by index ascending (the same order on every
    // platform): a stable radix sort on the agreement's bits made monotone
    // and inverted. The points without a normal (-2, below any agreement)
    // come last and are cut off.
    std::vector<std::uint32_t> keys(n);
    std::size_t seeds = 0;
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t b;
        std::memcpy(&b, &agree[i], sizeof b);
        keys[i] = ~shapesac::detail::float_order_key(b);
        seeds += agree[i] > -2.f ? 1u : 0u;
    }
    const std::vector<Index> sorted = shapesac::detail::stable_order_by_key(std::move(keys));
    return std::vector<std::int32_t>(sorted.begin(), sorted.begin() + std::ptrdiff_t(seeds));
}

/// Step 1: one face grown from `seed` over unlabelled points; its members
/// (labelled `id`), or nothing (labels restored) when it is not flat.
inline bool grow_face(const PointCloud& cloud, const PointMatrix& N, const SurfaceGraph& g, std::size_t seed, std::int32_t id,
                      const SegmentationOptions& o, std::vector<std::int32_t>& label, std::vector<char>& seedable, SurfaceSegment& out) {
    const double cos_n = std::cos(o.plane_normal_deg * kDegToRad);
    PlaneSums sums;
    sums.ref = point_of(cloud, seed);
    Eigen::Vector3d normal = normal_of(N, seed), centre = sums.ref;
    std::vector<std::int32_t> members{std::int32_t(seed)};
    label[seed] = id;
    sums.add(sums.ref);
    std::size_t next_fit = 16;
    for (std::size_t head = 0; head < members.size(); ++head) {
        g.for_each_neighbour(std::size_t(members[head]), [&](std::size_t j) {
            if (label[j] != -1 || !normal_ok(N, j)) return;
            const Eigen::Vector3d p = point_of(cloud, j);
            if (std::abs(normal.dot(p - centre)) > o.threshold_at(p.norm()) || normal.dot(normal_of(N, j)) < cos_n) return;
            label[j] = id;
            members.push_back(std::int32_t(j));
            sums.add(p);
        });
        if (sums.n >= next_fit) {  // the running plane, refitted as the face doubles
            normal = sums.normal();
            centre = sums.centroid();
            next_fit *= 2;
        }
    }
    const bool big = members.size() >= o.min_plane_points;
    double spread = 90.0;
    Bend bend;
    if (big) {
        normal = sums.normal();
        centre = sums.centroid();
        double s = 0;
        for (const auto m : members) s += std::acos(std::min(1.0, std::abs(normal.dot(normal_of(N, std::size_t(m))))));
        spread = s / double(members.size()) / kDegToRad;
        // The bend from at most kBendPoints of the face (an even stride): the
        // six quadric terms are well determined by a few thousand points.
        constexpr std::size_t kBendPoints = 2048;
        const std::size_t stride = (members.size() + kBendPoints - 1) / kBendPoints;
        bend = bend_of(
            [&](auto&& f) {
                for (std::size_t k = 0; k < members.size(); k += stride) f(point_of(cloud, std::size_t(members[k])));
            },
            centre, normal);
    }
    // Curved: it bends more than a face does, and the bend is the surface's, not the noise's.
    const bool curved = bend.curvature > o.plane_max_curvature && (bend.explained >= o.plane_min_explained || bend.curvature > o.plane_sure_curvature);
    if (!big || curved) {
        // Small: left to the next seeds. Curved: no face takes these points
        // (a cylinder's wall would be tried strip by strip); the curved pass does.
        for (const auto m : members) {
            label[std::size_t(m)] = curved ? kNotFace : -1;
            seedable[std::size_t(m)] = 0;
        }
        return false;
    }
    out.members = std::move(members);
    out.planar = true;
    out.centroid = centre;
    out.normal = normal;
    out.offset = normal.dot(centre);
    out.spread_deg = spread;
    out.curvature = bend.curvature;
    return true;
}

/// Step 2: each face takes back the unlabelled points on its plane, up to
/// `rings` graph steps from it (breadth first from all faces at once).
inline void absorb_creases(const PointCloud& cloud, const SurfaceGraph& g, const SegmentationOptions& o, std::vector<std::int32_t>& label,
                           std::vector<SurfaceSegment>& segs) {
    std::vector<std::int32_t> frontier;
    for (const auto& s : segs) frontier.insert(frontier.end(), s.members.begin(), s.members.end());
    for (int ring = 0; ring < o.absorb_rings && !frontier.empty(); ++ring) {
        std::vector<std::int32_t> next;
        for (const auto i : frontier) {
            const std::int32_t id = label[std::size_t(i)];
            const SurfaceSegment& s = segs[std::size_t(id)];
            g.for_each_neighbour(std::size_t(i), [&](std::size_t j) {
                if (label[j] != -1) return;
                const Eigen::Vector3d p = point_of(cloud, j);
                if (std::abs(s.normal.dot(p) - s.offset) > o.threshold_at(p.norm())) return;
                label[j] = id;
                next.push_back(std::int32_t(j));
            });
        }
        for (const auto j : next) segs[std::size_t(label[std::size_t(j)])].members.push_back(j);
        frontier = std::move(next);
    }
}

/// Step 3: curved pieces over the unlabelled points with normals.
inline void grow_curved(const PointCloud& cloud, const PointMatrix& N, const SurfaceGraph& g, const SegmentationOptions& o,
                        std::vector<std::int32_t>& label, std::vector<SurfaceSegment>& segs) {
    const double cos_c = std::cos(o.curved_normal_deg * kDegToRad);
    const std::size_t n = g.points();
    for (std::size_t s = 0; s < n; ++s) {
        if (label[s] != -1 || !normal_ok(N, s)) continue;
        const auto id = std::int32_t(segs.size());
        std::vector<std::int32_t> members{std::int32_t(s)};
        label[s] = id;
        for (std::size_t head = 0; head < members.size(); ++head) {
            const std::size_t i = std::size_t(members[head]);
            g.for_each_neighbour(i, [&](std::size_t j) {
                if (label[j] != -1 || !normal_ok(N, j) || normal_of(N, i).dot(normal_of(N, j)) < cos_c) return;
                label[j] = id;
                members.push_back(std::int32_t(j));
            });
        }
        if (members.size() < o.min_curved_points) {
            for (const auto m : members) label[std::size_t(m)] = -2;  // too small: left for the final assignment
            continue;
        }
        SurfaceSegment seg;
        Eigen::Vector3d c = Eigen::Vector3d::Zero(), nm = Eigen::Vector3d::Zero();
        for (const auto m : members) c += point_of(cloud, std::size_t(m)), nm += normal_of(N, std::size_t(m));
        seg.centroid = c / double(members.size());
        seg.normal = nm.normalized();
        double spread = 0;
        for (const auto m : members) spread += std::acos(std::min(1.0, std::abs(seg.normal.dot(normal_of(N, std::size_t(m))))));
        seg.spread_deg = spread / double(members.size()) / kDegToRad;
        seg.members = std::move(members);
        segs.push_back(std::move(seg));
    }
    for (auto& l : label)
        if (l == -2) l = -1;
}

/// Where two segments touch: how often (graph edges between them, or
/// unlabelled points with a neighbour in each: a crease nobody took) and the
/// sum of the contact positions.
struct Contact {
    std::size_t count = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
};

inline std::map<std::pair<std::int32_t, std::int32_t>, Contact> contacts(const PointCloud& cloud, const SurfaceGraph& g,
                                                                         const std::vector<std::int32_t>& label) {
    std::map<std::pair<std::int32_t, std::int32_t>, Contact> touch;
    std::vector<std::int32_t> around;
    for (std::size_t i = 0; i < g.points(); ++i) {
        const std::int32_t a = label[i];
        if (a >= 0) {
            g.for_each_neighbour(i, [&](std::size_t j) {
                if (label[j] <= a) return;
                Contact& c = touch[{a, label[j]}];
                ++c.count;
                c.sum += 0.5 * (point_of(cloud, i) + point_of(cloud, j));
            });
            continue;
        }
        around.clear();
        g.for_each_neighbour(i, [&](std::size_t j) {
            if (label[j] >= 0) around.push_back(label[j]);
        });
        std::sort(around.begin(), around.end());
        around.erase(std::unique(around.begin(), around.end()), around.end());
        for (std::size_t x = 0; x < around.size(); ++x)
            for (std::size_t y = x + 1; y < around.size(); ++y) {
                Contact& c = touch[{around[x], around[y]}];
                ++c.count;
                c.sum += point_of(cloud, i);
            }
    }
    return touch;
}

/// A segment near a contact: the centroid and mean normal of its points
/// within `radius` of `at` (a face's own plane normal), or of all its points
/// when none is that near.
inline std::pair<Eigen::Vector3d, Eigen::Vector3d> local_side(const PointCloud& cloud, const PointMatrix& N, const SurfaceSegment& s,
                                                              const Eigen::Vector3d& at, double radius) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero(), nm = Eigen::Vector3d::Zero();
    std::size_t m = 0;
    for (const auto i : s.members) {
        const Eigen::Vector3d p = point_of(cloud, std::size_t(i));
        if ((p - at).squaredNorm() > radius * radius) continue;
        c += p;
        if (normal_ok(N, std::size_t(i))) nm += normal_of(N, std::size_t(i));
        ++m;
    }
    if (m == 0 || !(nm.norm() > 0)) return {s.centroid, s.normal};
    return {c / double(m), s.planar ? s.normal : Eigen::Vector3d(nm.normalized())};
}

/// LCCP's convexity of a connection, from each side's centroid and normal
/// near it: convex when (n_a - n_b) . (x_a - x_b) > 0 (each side's normal
/// leans away from the other: the faces of one box, a rim), or when the
/// normals are nearly parallel (one surface continued).
inline bool convex_connection(const Eigen::Vector3d& xa, const Eigen::Vector3d& na, const Eigen::Vector3d& xb, const Eigen::Vector3d& nb,
                              double coplanar_deg) {
    if (na.dot(nb) >= std::cos(coplanar_deg * kDegToRad)) return true;
    return (na - nb).dot(xa - xb) > 0.0;
}

inline std::size_t find_root(std::vector<std::size_t>& parent, std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

}  // namespace detail

/// Splits `cloud` (one region's points, with `normals` facing the camera,
/// NaN where unknown) into smooth segments and groups them into solids.
inline Segmentation segment_surfaces(const PointCloud& cloud, const PointMatrix& normals, const SurfaceGraph& g,
                                     const SegmentationOptions& o) {
    const std::size_t n = g.points();
    Segmentation out;
    out.label.assign(n, -1);
    std::vector<char> seedable(n, 1);
    for (const std::int32_t s : detail::seed_order(g, normals)) {
        if (out.label[std::size_t(s)] != -1 || !seedable[std::size_t(s)]) continue;
        SurfaceSegment face;
        if (detail::grow_face(cloud, normals, g, std::size_t(s), std::int32_t(out.segments.size()), o, out.label, seedable, face))
            out.segments.push_back(std::move(face));
    }
    for (auto& l : out.label)
        if (l == detail::kNotFace) l = -1;
    detail::absorb_creases(cloud, g, o, out.label, out.segments);
    detail::grow_curved(cloud, normals, g, o, out.label, out.segments);

    // Solids: union of the convex connections.
    std::vector<std::size_t> parent(out.segments.size());
    std::iota(parent.begin(), parent.end(), std::size_t(0));
    for (const auto& [pair, contact] : detail::contacts(cloud, g, out.label)) {
        if (contact.count < o.min_contact) continue;
        const auto a = std::size_t(pair.first), b = std::size_t(pair.second);
        const Eigen::Vector3d at = contact.sum / double(contact.count);
        const auto [xa, na] = detail::local_side(cloud, normals, out.segments[a], at, o.contact_radius);
        const auto [xb, nb] = detail::local_side(cloud, normals, out.segments[b], at, o.contact_radius);
        if (detail::convex_connection(xa, na, xb, nb, o.coplanar_deg)) parent[detail::find_root(parent, a)] = detail::find_root(parent, b);
    }
    std::map<std::size_t, std::vector<std::size_t>> by_root;
    for (std::size_t s = 0; s < out.segments.size(); ++s) by_root[detail::find_root(parent, s)].push_back(s);
    const auto points_of = [&](const std::vector<std::size_t>& solid) {
        std::size_t m = 0;
        for (const auto s : solid) m += out.segments[s].members.size();
        return m;
    };
    for (auto& [root, solid] : by_root) out.solids.push_back(std::move(solid));
    std::stable_sort(out.solids.begin(), out.solids.end(),
                     [&](const auto& a, const auto& b) { return points_of(a) > points_of(b); });
    return out;
}

}  // namespace shapesac::pipelines::tabletop
