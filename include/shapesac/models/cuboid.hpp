// shapesac/models/cuboid.hpp — the bounded box {c + R q : |q_k| <= h_k}: a
// centre, a rotation (columns = the box's axes) and three extents 2 h_k,
// 9 degrees of freedom.
//
// Paper 003 represents a box by its visible planar faces (one, two or three,
// Fig. 6): "a point belongs to the cuboid model if it belongs to the nearest
// plane", and two faces must be perpendicular. The paper writes n1 x n2 = 0;
// perpendicular means n1 · n2 = 0 (an erratum), which is what is tested here.
//
// Hypotheses and models:
//  - a minimal sample gives three mutually perpendicular planes through a
//    corner, unbounded (the sample cannot tell where the faces end); its
//    residual is the distance to the nearest of the three planes (paper 003);
//  - the refit assigns every inlier to its nearest face, re-estimates the
//    rotation by Gauss-Newton on SO(3) over all seen faces at once (the
//    constrained least squares: one rotation for all faces, so they stay
//    exactly perpendicular), the face offsets as the faces' mean positions,
//    and the extents from the inliers' projections; the result is bounded and
//    its residual is the distance to the nearest face of the box's surface.
// Minimal solvers (the Solver parameter):
//  - SixPointFaces: 3 points on face 1, 2 on face 2, 1 on face 3 (no normals;
//    face 2's points must lie off face 1's plane, so every hypothesis shows
//    two faces at least; a box showing a single face is a plane: fit Plane and
//    take Cuboid::from_face of its inliers);
//  - ThreeNormalFaces: 3 points with normals, one per face (or two per face
//    for a box showing two faces), normals tested for n1 · n2 ~ 0;
//  - RestingOnTable: the box stands on the table, in the table frame
//    (models/table_frame.hpp): one axis is z, leaving the yaw, the centre and
//    the extents; 4 points (2 on a side face, 1 on the other, 1 on top).
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/kernels/exact_sqrt.hpp>
#include <shapesac/models/cuboid/box_from_faces.hpp>    // detail::min_area_rectangle_angle, the refit's later steps
#include <shapesac/models/cuboid/face_assignment.hpp>  // the refit's first steps
#include <shapesac/models/cylinder.hpp>  // Points3d, detail::complete_basis, detail::float_resolution
#include <shapesac/models/plane.hpp>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <type_traits>
#include <vector>

namespace shapesac {

/// 3 + 2 + 1 points on three perpendicular faces.
struct SixPointFaces {
    static constexpr std::size_t kSampleSize = 6;
    static constexpr bool kNeedsNormals = false;
    static constexpr bool kUpright = false;
};
/// 3 points with normals on perpendicular faces.
struct ThreeNormalFaces {
    static constexpr std::size_t kSampleSize = 3;
    static constexpr bool kNeedsNormals = true;
    static constexpr bool kUpright = false;
};
/// Standing on the table, in the table frame (z up).
struct RestingOnTable {
    static constexpr std::size_t kSampleSize = 4;
    static constexpr bool kNeedsNormals = false;
    static constexpr bool kUpright = true;
};

template <class T, class Solver = SixPointFaces>
class Cuboid {
public:
    using Scalar = T;
    using SolverType = Solver;
    static constexpr std::size_t kSampleSize = Solver::kSampleSize;
    static constexpr std::size_t kMaxSolutions = 1;
    static constexpr bool kNeedsNormals = Solver::kNeedsNormals;
    /// Sine of the smallest angle between the two face-2 points' edge and
    /// face 1's normal (scale-free): below it face 2 is undetermined.
    static constexpr double kMinSampleSine = 0.05;
    /// The points of a second face must lie off the first face's plane by at
    /// least this share of the sample's diameter (scale-free), so that a
    /// hypothesis always explains two faces: a one-face hypothesis would win
    /// the early iterations of a two-face box and stop the adaptive loop.
    static constexpr double kMinOffFace = 0.03;
    /// Normals of different faces must be perpendicular within this (radians):
    /// |n1 · n2| <= sin(tolerance).
    static constexpr double kPerpendicularTolerance = 10.0 * 3.14159265358979323846 / 180.0;
    /// A face is "seen" when it holds at least this many inliers and this
    /// share of them (stray points near an unseen face are no face) ...
    static constexpr std::size_t kMinFacePoints = 10;
    static constexpr double kMinFaceFraction = 0.02;
    /// ... and its points spread in both in-plane directions by at least this
    /// multiple of their distance to the plane (a strip along an edge is not a face).
    static constexpr double kMinFaceSpread = 4.0;
    /// ... and, along each in-plane axis, by at least this share of the spread
    /// of all the inliers (a face spans the box; a strip spans one edge).
    static constexpr double kMinFaceShare = 0.25;

    Cuboid() = default;

    /// A bounded box; throws on non-finite input, a rotation that is not
    /// orthonormal with det +1, or negative extents.
    Cuboid(const Vector3<T>& center, const Matrix3<T>& rotation, const Vector3<T>& extents) {
        if (!center.allFinite() || !rotation.allFinite() || !extents.allFinite())
            detail::throw_invalid("Cuboid: centre, rotation and extents must be finite");
        const Eigen::Matrix3d r = rotation.template cast<double>();
        if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-5) || !(r.determinant() > 0.0))
            detail::throw_invalid("Cuboid: rotation must be orthonormal with determinant +1");
        if (!(extents.minCoeff() >= T(0))) detail::throw_invalid("Cuboid: extents must be >= 0");
        center_ = center;
        rotation_ = rotation;
        half_ = extents / T(2);
        bounded_ = true;
    }

    /// Three unbounded perpendicular planes through `corner` with normals the
    /// columns of `rotation` (a hypothesis).
    static Cuboid corner(const Vector3<T>& corner, const Matrix3<T>& rotation) noexcept {
        Cuboid c;
        c.center_ = corner;
        c.rotation_ = rotation;
        c.half_.setConstant(std::numeric_limits<T>::infinity());
        c.bounded_ = false;
        return c;
    }

    const Vector3<T>& center() const noexcept { return center_; }  ///< the corner while unbounded
    const Matrix3<T>& rotation() const noexcept { return rotation_; }
    Vector3<T> axis(int k) const { return rotation_.col(k); }
    Vector3<T> extents() const noexcept { return T(2) * half_; }
    const Vector3<T>& half_extents() const noexcept { return half_; }
    bool bounded() const noexcept { return bounded_; }
    /// Faces holding inliers at the last refit (1, 2 or 3 for a single view;
    /// up to 6 for a full scan); 0 for a hypothesis.
    int faces_seen() const noexcept { return faces_seen_; }
    /// Largest deviation from 90 degrees between normals fitted independently
    /// (PCA) to the seen faces at the last refit; 0 with fewer than two axes seen.
    T perpendicularity_error() const noexcept { return perpendicularity_error_; }

    /// Distance to the box's surface (bounded) or to the nearest of the three
    /// planes (unbounded hypothesis).
    T distance(const Vector3<T>& p) const noexcept {
        const Vector3<T> q = rotation_.transpose() * (p - center_);
        if (!bounded_) return q.cwiseAbs().minCoeff();
        const Vector3<T> a = q.cwiseAbs() - half_;
        return std::abs(a.cwiseMax(T(0)).norm() + std::min(a.maxCoeff(), T(0)));
    }
    bool contains(const Vector3<T>& p) const noexcept {
        return bounded_ && ((rotation_.transpose() * (p - center_)).cwiseAbs().array() <= half_.array()).all();
    }

    template <class Isometry>
    Cuboid transformed(const Isometry& motion) const {
        Cuboid c = *this;
        const Matrix3<T> r = motion.rotation().template cast<T>();
        c.center_ = r * center_ + motion.translation().template cast<T>();
        c.rotation_ = r * rotation_;
        return c;
    }

    template <class U, class S2 = Solver>
    Cuboid<U, S2> cast() const {
        Cuboid<U, S2> c;
        c.center_ = center_.template cast<U>();
        c.rotation_ = rotation_.template cast<U>();
        c.half_ = half_.template cast<U>();
        c.bounded_ = bounded_;
        c.faces_seen_ = faces_seen_;
        c.perpendicularity_error_ = U(perpendicularity_error_);
        return c;
    }

    /// Extents of `indices` projected on this box's axes: per axis the span
    /// of the densest run of projections (an unbounded hypothesis's inliers
    /// include stray points anywhere on its infinite planes).
    template <class View>
    Eigen::Vector3d extents_of(const View& view, const std::vector<Index>& indices) const {
        if (indices.empty()) return Eigen::Vector3d::Zero();
        const Eigen::Matrix3d rt = rotation_.template cast<double>().transpose();
        std::array<std::vector<double>, 3> along;
        for (auto& a : along) a.reserve(indices.size());
        for (const Index i : indices) {
            const Eigen::Vector3d q = rt * view.point(i).template cast<double>();
            for (int k = 0; k < 3; ++k) along[std::size_t(k)].push_back(q(k));
        }
        Eigen::Vector3d e;
        for (int k = 0; k < 3; ++k) {
            const auto [lo, hi] = detail::dense_range(along[std::size_t(k)]);
            e(k) = hi - lo;
        }
        return e;
    }

    // ---- minimal solvers -------------------------------------------------

    /// Face 1 through s0, s1, s2; face 2 perpendicular to it through s3, s4;
    /// face 3 perpendicular to both through s5.
    static std::optional<Cuboid> from_six_points(const std::array<Eigen::Vector3d, 6>& s) {
        const auto face1 = Plane<double>::from_points(s[0], s[1], s[2]);
        if (!face1) return std::nullopt;
        const Eigen::Vector3d n1 = face1->normal();
        const Eigen::Vector3d e = s[4] - s[3];
        const double le = e.norm();
        const double magnitude = std::max(s[3].cwiseAbs().maxCoeff(), s[4].cwiseAbs().maxCoeff());
        if (!(le > detail::float_resolution(magnitude)) || !s[5].allFinite()) return std::nullopt;
        const Eigen::Vector3d c = n1.cross(e);
        if (!(c.norm() >= kMinSampleSine * le)) return std::nullopt;
        // Face 2 is another face: its points lie off face 1's plane (else the
        // sample explains one face and any perpendicular plane would do).
        const double off = kMinOffFace * sample_diameter(s.data(), 6);
        if (!(face1->distance(s[3]) >= off) || !(face1->distance(s[4]) >= off)) return std::nullopt;
        const Eigen::Vector3d n2 = c.normalized(), n3 = n1.cross(n2);
        return from_planes(n1, -face1->offset(), n2, n2.dot(0.5 * (s[3] + s[4])), n3, n3.dot(s[5]));
    }

    /// Faces through p0, p1, p2 with the first two normals; n0 · n1 ~ 0 is
    /// required (within kPerpendicularTolerance) and n2 must be near one of the
    /// three axes (the third face, or again face 1 or 2 when only two show).
    static std::optional<Cuboid> from_points_normals(const std::array<Eigen::Vector3d, 3>& p, const std::array<Eigen::Vector3d, 3>& n) {
        for (int k = 0; k < 3; ++k)
            if (!p[std::size_t(k)].allFinite() || !n[std::size_t(k)].allFinite() || !(n[std::size_t(k)].norm() > 0)) return std::nullopt;
        const Eigen::Vector3d n1 = n[0].normalized(), m2 = n[1].normalized(), m3 = n[2].normalized();
        const double sin_tol = std::sin(kPerpendicularTolerance);
        if (!(std::abs(n1.dot(m2)) <= sin_tol)) return std::nullopt;  // the erratum: n1 · n2 = 0, not n1 x n2 = 0
        const Eigen::Vector3d n2 = (m2 - n1.dot(m2) * n1).normalized(), n3 = n1.cross(n2);
        const double best = std::max({std::abs(m3.dot(n1)), std::abs(m3.dot(n2)), std::abs(m3.dot(n3))});
        if (!(best >= std::cos(kPerpendicularTolerance))) return std::nullopt;
        return from_planes(n1, n1.dot(p[0]), n2, n2.dot(p[1]), n3, n3.dot(p[2]));
    }

    /// In the table frame: a vertical face through s0, s1, the perpendicular
    /// vertical face through s2, the top (z = const) through s3.
    static std::optional<Cuboid> resting_from_points(const std::array<Eigen::Vector3d, 4>& s) {
        for (const auto& p : s)
            if (!p.allFinite()) return std::nullopt;
        const Eigen::Vector3d e = s[1] - s[0];
        const double le = e.norm(), lxy = std::hypot(e.x(), e.y());
        const double magnitude = std::max(s[0].cwiseAbs().maxCoeff(), s[1].cwiseAbs().maxCoeff());
        if (!(le > detail::float_resolution(magnitude)) || !(lxy >= kMinSampleSine * le)) return std::nullopt;
        const Eigen::Vector3d n1(-e.y() / lxy, e.x() / lxy, 0.0), z = Eigen::Vector3d::UnitZ(), n2 = z.cross(n1);
        // The side points lie below the top, and s2 off the first side.
        const double off = kMinOffFace * sample_diameter(s.data(), 4);
        if (!(s[3].z() - s[0].z() >= off) || !(s[3].z() - s[1].z() >= off) || !(std::abs(n1.dot(s[2] - s[0])) >= off)) return std::nullopt;
        return from_planes(n1, n1.dot(0.5 * (s[0] + s[1])), n2, n2.dot(s[2]), z, s[3].z());
    }

    /// The flat box (a rectangle, faces_seen() == 1) of points on one face,
    /// e.g. the inliers of a plane fit: its normal by PCA, its edges from the
    /// minimum-area bounding rectangle. A box showing one face has no depth.
    static std::optional<Cuboid> from_face(const Points3d& points) {
        if (points.rows() < 6 || !points.allFinite()) return std::nullopt;
        const Eigen::Vector3d c = points.colwise().mean().transpose();
        const Points3d q = points.rowwise() - c.transpose();
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(q.transpose() * q);
        Eigen::Matrix3d r = eig.eigenvectors();
        if (r.determinant() < 0) r.col(2) = -r.col(2);
        // Axis 0 is the face normal, the in-plane axes are refined by fit().
        return fit(points, corner(c.cast<T>(), r.template cast<T>()));
    }

    template <class View>
    static std::size_t solve(const View& view, const Index* sample, Cuboid* out) {
        std::optional<Cuboid> c;
        const auto pt = [&](std::size_t k) { return view.point(sample[k]).template cast<double>().eval(); };
        if constexpr (std::is_same_v<Solver, ThreeNormalFaces>) {
            const auto nm = [&](std::size_t k) { return view.normal(sample[k]).template cast<double>().eval(); };
            c = from_points_normals({pt(0), pt(1), pt(2)}, {nm(0), nm(1), nm(2)});
        } else if constexpr (std::is_same_v<Solver, RestingOnTable>) {
            c = resting_from_points({pt(0), pt(1), pt(2), pt(3)});
        } else {
            c = from_six_points({pt(0), pt(1), pt(2), pt(3), pt(4), pt(5)});
        }
        if (!c) return 0;
        out[0] = *c;
        return 1;
    }

    // ---- residuals --------------------------------------------------------

    template <class View>
    void residuals(const View& view, Index begin, Index count, float* out) const {
        const auto& pts = view.points();
        const Eigen::Matrix3f r = rotation_.template cast<float>();
        const float cx = float(center_.x()), cy = float(center_.y()), cz = float(center_.z());
        const auto x = pts.col(0).segment(begin, count).array() - cx;
        const auto y = pts.col(1).segment(begin, count).array() - cy;
        const auto z = pts.col(2).segment(begin, count).array() - cz;
        const auto q0 = x * r(0, 0) + y * r(1, 0) + z * r(2, 0);
        const auto q1 = x * r(0, 1) + y * r(1, 1) + z * r(2, 1);
        const auto q2 = x * r(0, 2) + y * r(1, 2) + z * r(2, 2);
        Eigen::Map<Eigen::ArrayXf> o(out, Eigen::Index(count));
        if (!bounded_) {
            o = q0.abs().min(q1.abs()).min(q2.abs());
            return;
        }
        const float h0 = float(half_.x()), h1 = float(half_.y()), h2 = float(half_.z());
        const auto a0 = q0.abs() - h0;
        const auto a1 = q1.abs() - h1;
        const auto a2 = q2.abs() - h2;
        // Signed distance to the solid box: outside part + inside part.
        o = a0.max(0.f).square() + a1.max(0.f).square() + a2.max(0.f).square();
        kernels::sqrt_in_place(out, count);  // exact: the same bits wherever `out` lies
        o = (o + a0.max(a1).max(a2).min(0.f)).abs();
    }

    SHAPESAC_FUSED_SCORING_FROM_RESIDUALS

    // ---- non-minimal refit -----------------------------------------------

    /// Face assignment, rotation, offsets and extents (see the file comment),
    /// `rounds` times. Nothing for fewer than 6 points or no seen face.
    static std::optional<Cuboid> fit(const Points3d& points, const Cuboid& hint, int rounds = 3);

    /// Engine hook. The fit on the inliers, then once more on every point of
    /// the view within the inliers' largest residual of the new bounded box:
    /// a hypothesis (three planes through a corner) explains at most the
    /// three faces around that corner, the box it yields explains all six.
    /// A flat box (one face seen) also looks for a perpendicular face along
    /// each of its edges among all the view's points, and grows into it: a
    /// one-face hypothesis can win the early iterations of a two-face box.
    template <class View>
    static std::optional<Cuboid> refit(const View& view, const std::vector<Index>& inliers, const Cuboid& hint) {
        auto box = fit(Cylinder<double>::gather(view, inliers), hint);
        if (!box || inliers.empty()) return box;
        double band = 0.0;
        for (const Index i : inliers) band = std::max(band, double(hint.distance(view.point(i).template cast<T>())));
        if (box->faces_seen_ == 1) {
            if (auto deeper = grow_flat(view, *box, band, inliers.size())) box = deeper;
        }
        std::vector<Index> grown;
        const Index n = view.size();
        std::vector<float> r(std::min<Index>(n, 4096));
        for (Index begin = 0; begin < n; begin += Index(r.size())) {
            const Index count = std::min<Index>(Index(r.size()), n - begin);
            box->residuals(view, begin, count, r.data());
            for (Index k = 0; k < count; ++k)
                if (double(r[k]) <= band) grown.push_back(begin + k);
        }
        if (grown.size() < inliers.size() / 2) return box;
        auto again = fit(Cylinder<double>::gather(view, grown), *box);
        return again ? again : box;
    }

private:
    template <class, class>
    friend class Cuboid;

    /// The flat box grown into the best perpendicular face along one of its
    /// four edges (points within `band` of the edge's perpendicular plane,
    /// inside the edge's span, on one side of the face, at most the face's
    /// larger size away), or nothing when no edge has one.
    template <class View>
    static std::optional<Cuboid> grow_flat(const View& view, const Cuboid& flat, double band, std::size_t inliers) {
        const Eigen::Matrix3d r = flat.rotation_.template cast<double>();
        const Eigen::Vector3d c = flat.center_.template cast<double>(), h = flat.half_.template cast<double>();
        Eigen::Index k = 0;
        h.minCoeff(&k);  // the flat axis: the face normal
        const double depth = 2.0 * h.maxCoeff();
        std::vector<Index> best;
        int best_m = -1;
        double best_side = 0.0;
        for (int m : {int(k + 1) % 3, int(k + 2) % 3}) {
            const int other = 3 - int(k) - m;
            for (const double end : {-h(m), h(m)})
                for (const double side : {-1.0, 1.0}) {
                    std::vector<Index> hits;
                    for (Index i = 0; i < view.size(); ++i) {
                        const Eigen::Vector3d q = r.transpose() * (view.point(i).template cast<double>() - c);
                        const double d = side * (q(k) - h(k));
                        if (std::abs(q(m) - end) < band && std::abs(q(other)) <= h(other) && d > band && d <= depth) hits.push_back(i);
                    }
                    if (hits.size() > best.size()) {
                        best.swap(hits);
                        best_m = m;
                        best_side = side;
                    }
                }
        }
        if (best_m < 0 || best.size() < std::max(kMinFacePoints, std::size_t(kMinFaceFraction * double(inliers)))) return std::nullopt;
        std::vector<double> along;
        for (const Index i : best) along.push_back(best_side * ((r.transpose() * (view.point(i).template cast<double>() - c))(k) - h(k)));
        const double reach = detail::dense_range(along).second;
        if (!(reach > band)) return std::nullopt;
        Cuboid grown = flat;
        grown.half_(k) = T(0.5 * reach);
        grown.center_ = (c + r.col(k) * (best_side * 0.5 * reach)).template cast<T>();
        return grown;
    }

    static double sample_diameter(const Eigen::Vector3d* p, std::size_t m) {
        double d = 0.0;
        for (std::size_t a = 0; a < m; ++a)
            for (std::size_t b = a + 1; b < m; ++b) d = std::max(d, (p[a] - p[b]).squaredNorm());
        return std::sqrt(d);
    }

    static std::optional<Cuboid> from_planes(const Eigen::Vector3d& n1, double d1, const Eigen::Vector3d& n2, double d2,
                                             const Eigen::Vector3d& n3, double d3) {
        Eigen::Matrix3d r;
        r << n1, n2, n3;
        const Eigen::Vector3d corner = n1 * d1 + n2 * d2 + n3 * d3;
        if (!corner.allFinite() || !r.allFinite()) return std::nullopt;
        return Cuboid::corner(corner.cast<T>(), r.cast<T>());
    }

    Vector3<T> center_ = Vector3<T>::Zero();
    Matrix3<T> rotation_ = Matrix3<T>::Identity();
    Vector3<T> half_ = Vector3<T>::Constant(T(0.5));
    bool bounded_ = true;
    int faces_seen_ = 0;
    T perpendicularity_error_ = T(0);
};

template <class T>
using CuboidFromNormals = Cuboid<T, ThreeNormalFaces>;
template <class T>
using RestingCuboid = Cuboid<T, RestingOnTable>;

template <class T, class Solver>
std::optional<Cuboid<T, Solver>> Cuboid<T, Solver>::fit(const Points3d& points, const Cuboid& hint, int rounds) {
    const Eigen::Index n = points.rows();
    if (n < 6 || !points.allFinite()) return std::nullopt;
    constexpr bool upright = Solver::kUpright;
    Eigen::Matrix3d r = hint.rotation_.template cast<double>();
    Eigen::Vector3d origin = hint.center_.template cast<double>();
    if (!r.allFinite() || !origin.allFinite()) return std::nullopt;
    // Candidate face planes in the box frame (origin, r).
    Eigen::Vector3d half = hint.half_.template cast<double>();
    detail::BoxFaces faces;
    faces.set_planes(hint.bounded_, half);
    faces.label.assign(std::size_t(n), -1);
    const detail::SeenFaceLimits limits{kMinFacePoints, kMinFaceFraction, kMinFaceSpread, kMinFaceShare};
    Points3d local(n, 3);
    Cuboid result;
    for (int round = 0; round < rounds; ++round) {
        // 1. Nearest face plane per point, within the densest runs.
        detail::box_local_coordinates(points, origin, r, local);
        detail::assign_nearest_faces(local, faces);
        detail::drop_beyond_dense_runs(local, faces);
        // 2. Which faces are seen.
        const int axes = detail::mark_seen_faces(local, faces, limits);
        if (axes == 0) return std::nullopt;
        // 3. Rotation: one for all seen faces, or from a face seen alone.
        const bool vertical_seen = faces.axis_seen[0] || faces.axis_seen[1];
        if ((!upright && axes >= 2) || (upright && vertical_seen))
            detail::refine_rotation_over_faces(points, origin, faces, upright, r, local);
        else
            detail::rotation_from_one_face(points, faces, upright, r);
        if (upright) detail::keep_third_axis_vertical(r);
        // 4. Offsets of the seen faces and the extents; the independent-normal
        //    perpendicularity check.
        detail::box_local_coordinates(points, origin, r, local);
        Eigen::Vector3d lo, hi;
        detail::box_span(local, faces, lo, hi);
        const std::pair<int, double> seen = detail::seen_faces_perpendicularity(points, faces);
        // 5. The bounded box, and its faces for the next round.
        origin += r * (0.5 * (lo + hi));
        half = 0.5 * (hi - lo);
        faces.set_planes(true, half);
        result.center_ = origin.cast<T>();
        result.rotation_ = r.cast<T>();
        result.half_ = half.cast<T>();
        result.bounded_ = true;
        result.faces_seen_ = seen.first;
        result.perpendicularity_error_ = T(seen.second);
    }
    if (!result.center_.allFinite() || !result.rotation_.allFinite() || !result.half_.allFinite()) return std::nullopt;
    return result;
}

}  // namespace shapesac
