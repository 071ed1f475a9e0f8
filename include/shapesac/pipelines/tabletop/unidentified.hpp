// shapesac/pipelines/tabletop/unidentified.hpp — the objects on the table
// that are neither a cuboid nor a cylinder (a bowl, a ball, a bag): reported
// apart, with their points and footprint, never as a cup or a box. A grasping
// or navigation stack still needs to know that something stands there.
//
// The pieces of the refused solids that no object took are grouped by their
// footprint on the table:
//   - pieces whose footprints touch are one object (cells of half Algorithm
//     1's Radius, neighbouring cells linked: Algorithm 1's own rule, on the
//     table's plane instead of in space);
//   - two groups whose union is no wider than the wider of them (up to the
//     Radius) are one object: a bowl's near outer wall and its far inner wall
//     are seen apart, across its hollow, and each spans the bowl's width.
// A group is reported when
//   - it rests on the table: its lowest points within support_tolerance;
//   - at most half of it lies over or under an object found, by its footprint
//     cells (grown by a cell) or its footprint box: solids do not
//     interpenetrate, so such a piece is that object's inside, rim or hidden
//     side;
//   - it is no longer than object_edge_max and its robust top is below T
//     (what reaches the crop is furniture, a wall or a person, as for solids);
//   - it holds at least min_cluster_points (ThresSizeRegion).
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/radix_sort.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/pipelines/tabletop/region.hpp>
#include <shapesac/pipelines/tabletop/solids.hpp>
#include <shapesac/spatial/euclidean_clustering.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace shapesac::pipelines {

/// An object on the table that is neither a cuboid nor a cylinder.
struct UnidentifiedObject {
    /// Camera frame, metres: the middle of its footprint's box, half way up
    /// from the table to its top.
    Eigen::Vector3f center = Eigen::Vector3f::Zero();
    /// Extents along the columns of `rotation`: the footprint's two principal
    /// directions on the table, then the table normal (its height).
    Eigen::Vector3f size = Eigen::Vector3f::Zero();
    Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();  ///< camera from object
    float height = 0.f;          ///< its top above the table
    std::vector<Index> indices;  ///< its points, ascending indices into the input cloud
    std::string why;             ///< why its largest piece is neither a cuboid nor a cylinder
};

namespace tabletop {

/// A group of refused pieces: its points in the objects' cloud and on the table.
struct FootprintGroup {
    std::vector<std::int32_t> members;
    std::vector<std::uint64_t> cells;  ///< footprint cells, sorted, unique
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity());
    double bottom = std::numeric_limits<double>::infinity();
    std::string why;
    std::size_t largest_piece = 0;

    double width() const { return (hi - lo).maxCoeff(); }
};

namespace detail {

/// A footprint cell's key: its two 32-bit cell coordinates (wrapped, as
/// unsigned) packed into 64 bits.
inline std::uint64_t pack_cell(std::int64_t cx, std::int64_t cy) {
    return (std::uint64_t(std::uint32_t(cx)) << 32) | std::uint64_t(std::uint32_t(cy));
}

inline std::int64_t unpack_coordinate(std::uint32_t u) { return u >= 0x80000000u ? std::int64_t(u) - 0x100000000LL : std::int64_t(u); }

inline std::uint64_t footprint_cell(const Eigen::Vector3d& q, double cell) {
    // Clamped to 32 bits before the conversion: a cell beyond is as far from the table as any.
    const auto coordinate = [cell](double v) { return std::int64_t(std::clamp(std::floor(v / cell), -2147483648.0, 2147483647.0)); };
    return pack_cell(coordinate(q.x()), coordinate(q.y()));
}

inline std::uint64_t cell_moved(std::uint64_t c, int dx, int dy) {
    return pack_cell(unpack_coordinate(std::uint32_t(c >> 32)) + dx, unpack_coordinate(std::uint32_t(c & 0xffffffffu)) + dy);
}

inline double box_area(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    const Eigen::Vector2d e = (hi - lo).cwiseMax(0.0);
    return e.x() * e.y();
}

/// The refused pieces' free points grouped by touching footprints.
inline std::vector<FootprintGroup> touching_groups(const std::vector<RefusedSolid>& refused, const std::vector<char>& owned,
                                                   const std::vector<Eigen::Vector3d>& q, double cell) {
    spatial::detail::DisjointSets pieces(refused.size());
    std::unordered_map<std::uint64_t, Index> cell_piece;
    for (std::size_t g = 0; g < refused.size(); ++g)
        for (const std::int32_t i : refused[g].members) {
            if (owned[std::size_t(i)]) continue;
            const std::uint64_t c = footprint_cell(q[std::size_t(i)], cell);
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    if (const auto it = cell_piece.find(cell_moved(c, dx, dy)); it != cell_piece.end()) pieces.unite(Index(g), it->second);
            cell_piece[c] = Index(g);
        }
    std::vector<int> group_of(refused.size(), -1);
    std::vector<FootprintGroup> groups;
    std::vector<char> seen(owned.size(), 0);
    for (std::size_t g = 0; g < refused.size(); ++g) {
        const auto root = pieces.find(Index(g));
        if (group_of[std::size_t(root)] < 0) group_of[std::size_t(root)] = int(groups.size()), groups.emplace_back();
        FootprintGroup& G = groups[std::size_t(group_of[std::size_t(root)])];
        std::size_t added = 0;
        for (const std::int32_t i : refused[g].members) {
            if (owned[std::size_t(i)] || seen[std::size_t(i)]) continue;
            seen[std::size_t(i)] = 1;
            ++added;
            const Eigen::Vector3d& p = q[std::size_t(i)];
            G.members.push_back(i);
            G.cells.push_back(footprint_cell(p, cell));
            G.lo = G.lo.cwiseMin(p.head<2>());
            G.hi = G.hi.cwiseMax(p.head<2>());
            G.bottom = std::min(G.bottom, p.z());
        }
        if (added > G.largest_piece) G.largest_piece = added, G.why = refused[g].why;
    }
    groups.erase(std::remove_if(groups.begin(), groups.end(), [](const FootprintGroup& G) { return G.members.empty(); }), groups.end());
    for (FootprintGroup& G : groups) {
        std::sort(G.cells.begin(), G.cells.end());
        G.cells.erase(std::unique(G.cells.begin(), G.cells.end()), G.cells.end());
    }
    return groups;
}

/// Groups whose union is no wider than the wider one (up to `slack`) joined:
/// the parts of one round or boxy object seen across its width.
inline void join_within_width(std::vector<FootprintGroup>& groups, double slack) {
    for (bool joined = true; joined;) {
        joined = false;
        for (std::size_t a = 0; a < groups.size() && !joined; ++a)
            for (std::size_t b = a + 1; b < groups.size() && !joined; ++b) {
                FootprintGroup& A = groups[a];
                const FootprintGroup& B = groups[b];
                const Eigen::Vector2d lo = A.lo.cwiseMin(B.lo), hi = A.hi.cwiseMax(B.hi);
                if ((hi - lo).maxCoeff() > std::max(A.width(), B.width()) + slack) continue;
                A.members.insert(A.members.end(), B.members.begin(), B.members.end());
                A.cells.insert(A.cells.end(), B.cells.begin(), B.cells.end());
                std::sort(A.cells.begin(), A.cells.end());
                A.cells.erase(std::unique(A.cells.begin(), A.cells.end()), A.cells.end());
                A.lo = lo, A.hi = hi, A.bottom = std::min(A.bottom, B.bottom);
                if (B.largest_piece > A.largest_piece) A.largest_piece = B.largest_piece, A.why = B.why;
                groups.erase(groups.begin() + std::ptrdiff_t(b));
                joined = true;
            }
    }
}

/// More than half of the group over or under a found object: by its
/// footprint cells against the objects' (grown by a cell), or by its
/// footprint box inside one object's.
inline bool under_or_over_an_object(const FootprintGroup& G, const std::unordered_set<std::uint64_t>& object_cells,
                                    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& object_boxes) {
    std::size_t inside = 0;
    for (const std::uint64_t c : G.cells) inside += object_cells.count(c);
    if (2 * inside > G.cells.size()) return true;
    const double area = box_area(G.lo, G.hi);
    if (area <= 0) return false;
    for (const auto& [lo, hi] : object_boxes)
        if (2 * box_area(G.lo.cwiseMax(lo), G.hi.cwiseMin(hi)) > area) return true;
    return false;
}

/// The group in the sensor's frame: its footprint's principal directions,
/// extents and height above the table.
inline UnidentifiedObject as_unidentified(const FootprintGroup& G, const std::vector<Eigen::Vector3d>& q, double top,
                                          const Eigen::Isometry3d& sensor_from_table, const std::vector<Index>& object_points) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const std::int32_t i : G.members) mean += q[std::size_t(i)].head<2>();
    mean /= double(G.members.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const std::int32_t i : G.members) {
        const Eigen::Vector2d d = q[std::size_t(i)].head<2>() - mean;
        cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const Eigen::Vector2d u = eig.eigenvectors().col(1), v(-u.y(), u.x());  // major axis, then its right-handed normal
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const std::int32_t i : G.members) {
        const Eigen::Vector2d p = q[std::size_t(i)].head<2>();
        const Eigen::Vector2d c(p.dot(u), p.dot(v));
        lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
    }
    const Eigen::Vector2d mid = 0.5 * (lo + hi);
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    rotation.col(0) << u, 0.0;
    rotation.col(1) << v, 0.0;
    UnidentifiedObject out;
    const Eigen::Vector3d centre(mid.x() * u.x() + mid.y() * v.x(), mid.x() * u.y() + mid.y() * v.y(), 0.5 * top);
    out.center = (sensor_from_table * centre).cast<float>();
    out.rotation = (sensor_from_table.linear() * rotation).cast<float>();
    out.size = Eigen::Vector3f(float(hi.x() - lo.x()), float(hi.y() - lo.y()), float(top));
    out.height = float(top);
    out.why = G.why;
    out.indices.reserve(G.members.size());
    for (const std::int32_t i : G.members) out.indices.push_back(object_points[std::size_t(i)]);
    shapesac::detail::sort_indices(out.indices);
    return out;
}

}  // namespace detail

/// The objects that are neither cuboid nor cylinder (see the file's comment),
/// from the refused solids' pieces no object in `objects` took. `tr`, `tt`:
/// table from sensor.
inline std::vector<UnidentifiedObject> unidentified_objects(const PointCloud& objects_cloud, const std::vector<RefusedSolid>& refused,
                                                            const std::vector<SolidObject>& objects, const Eigen::Matrix3d& tr,
                                                            const Eigen::Vector3d& tt, const Eigen::Isometry3d& sensor_from_table,
                                                            const std::vector<Index>& object_points, const TabletopObjectsOptions& o) {
    std::vector<UnidentifiedObject> out;
    if (refused.empty()) return out;
    const double cell = 0.5 * double(o.cluster_tolerance);
    std::vector<Eigen::Vector3d> q(std::size_t(objects_cloud.size()));
    for (Index i = 0; i < objects_cloud.size(); ++i) q[std::size_t(i)] = tr * objects_cloud.point(i).cast<double>() + tt;
    std::vector<char> owned(q.size(), 0);
    for (const SolidObject& s : objects)
        for (const std::int32_t i : s.members) owned[std::size_t(i)] = 1;
    std::vector<FootprintGroup> groups = detail::touching_groups(refused, owned, q, cell);
    detail::join_within_width(groups, double(o.cluster_tolerance));
    // The tests that need no other object first.
    std::vector<double> tops;
    std::vector<std::size_t> kept;
    for (std::size_t g = 0; g < groups.size(); ++g) {
        const FootprintGroup& G = groups[g];
        if (G.members.size() < o.min_cluster_points || G.bottom > o.support_tolerance || G.width() > o.object_edge_max) continue;
        std::vector<double> z(G.members.size());
        for (std::size_t k = 0; k < z.size(); ++k) z[k] = q[std::size_t(G.members[k])].z();
        const double top = quantile_pair(z, 0.01, 0.99).second;
        if (top > o.object_height_max + 0.5 * o.height_slack) continue;
        kept.push_back(g);
        tops.push_back(top);
    }
    if (kept.empty()) return out;
    // The found objects' footprints: their cells grown by one, and their boxes.
    std::unordered_set<std::uint64_t> seen_cells, object_cells;
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> object_boxes;
    for (const SolidObject& s : objects) {
        Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
        for (const std::int32_t i : s.members) {
            const Eigen::Vector3d& p = q[std::size_t(i)];
            lo = lo.cwiseMin(p.head<2>()), hi = hi.cwiseMax(p.head<2>());
            seen_cells.insert(detail::footprint_cell(p, cell));
        }
        if (!s.members.empty()) object_boxes.emplace_back(lo, hi);
    }
    for (const std::uint64_t c : seen_cells)
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy) object_cells.insert(detail::cell_moved(c, dx, dy));
    for (std::size_t k = 0; k < kept.size(); ++k) {
        const FootprintGroup& G = groups[kept[k]];
        if (detail::under_or_over_an_object(G, object_cells, object_boxes)) continue;
        out.push_back(detail::as_unidentified(G, q, tops[k], sensor_from_table, object_points));
    }
    return out;
}

}  // namespace tabletop

}  // namespace shapesac::pipelines
