// shapesac/models/upright_cylinder.hpp — a cylinder whose axis is the z axis
// of the cloud's frame: a cup standing on a table, in the table frame.
//
// Paper 003 (Fig. 4, GetLocationCup): with the cloud in the table frame
// (models/table_frame.hpp) a standing cup is a circle in x, y (its location B
// on the table and its radius r) extruded from the table up to the highest
// point A. The known axis removes two degrees of freedom, so the minimal
// sample is 3 points without normals (a circle in the plane orthogonal to the
// axis) and the model needs no normals at all. A hypothesis is unbounded (its
// residual ignores z); the refit is the geometric circle fit of the inliers
// plus the densest run of their heights, and the bounded cylinder's residual
// is the distance to its finite lateral surface.
#pragma once

#include <shapesac/models/circle2.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/kernels/exact_sqrt.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>
#include <optional>
#include <vector>

namespace shapesac {

template <class T>
class UprightCylinder {
public:
    using Scalar = T;
    static constexpr std::size_t kSampleSize = 3;
    static constexpr std::size_t kMaxSolutions = 1;
    static constexpr bool kNeedsNormals = false;

    UprightCylinder() = default;
    explicit UprightCylinder(const Circle2<T>& circle) : circle_(circle) {}
    UprightCylinder(const Circle2<T>& circle, T z_min, T z_max) : circle_(circle), bounded_(true), z_min_(z_min), z_max_(z_max) {
        if (!(z_min <= z_max) || !std::isfinite(double(z_min)) || !std::isfinite(double(z_max)))
            detail::throw_invalid("UprightCylinder: need finite z_min <= z_max");
    }

    const Circle2<T>& circle() const noexcept { return circle_; }
    T radius() const noexcept { return circle_.radius(); }
    /// The location on the table (paper 003's point B, at z = 0).
    Vector3<T> location() const noexcept { return Vector3<T>(circle_.center().x(), circle_.center().y(), T(0)); }
    Vector3<T> axis() const noexcept { return Vector3<T>::UnitZ(); }
    bool bounded() const noexcept { return bounded_; }
    T z_min() const noexcept { return z_min_; }
    T z_max() const noexcept { return z_max_; }
    /// Height above the table (z = 0) of the highest inlier: paper 003's z1.
    T height() const noexcept { return z_max_; }

    /// The same cylinder as a general Cylinder in this frame, or moved into
    /// another (e.g. frame.sensor_from_table()).
    Cylinder<T> to_cylinder() const {
        const auto c = Cylinder<T>::from_raw(location(), axis(), radius());
        return bounded_ ? c.with_extents(z_min_, z_max_) : c;
    }
    template <class Isometry>
    Cylinder<T> to_cylinder(const Isometry& motion) const {
        return to_cylinder().transformed(motion);
    }

    template <class View>
    static std::size_t solve(const View& view, const Index* sample, UprightCylinder* out) {
        Circle2<T> c;
        if (Circle2<T>::solve(view, sample, &c) == 0) return 0;
        out[0] = UprightCylinder(c);
        return 1;
    }

    /// Distance to the circle in x, y; when bounded, to the finite lateral surface.
    template <class View>
    void residuals(const View& view, Index begin, Index count, float* out) const {
        circle_.residuals(view, begin, count, out);
        if (!bounded_) return;
        Eigen::Map<Eigen::ArrayXf> o(out, Eigen::Index(count));
        const auto z = view.points().col(2).segment(begin, count).array();
        const auto beyond = (float(z_min_) - z).max(z - float(z_max_)).max(0.f);
        o = o.square() + beyond.square();
        kernels::sqrt_in_place(out, count);  // exact: the same bits wherever `out` lies
    }

    SHAPESAC_FUSED_SCORING_FROM_RESIDUALS

    template <class View>
    static std::optional<UprightCylinder> refit(const View& view, const std::vector<Index>& inliers, const UprightCylinder& hint) {
        const auto f = Circle2<T>::fit_geometric(Circle2<T>::gather_xy(view, inliers), hint.circle_.template cast<double>());
        if (!f) return std::nullopt;
        const auto& pts = view.points();
        std::vector<double> z(inliers.size());
        for (std::size_t k = 0; k < inliers.size(); ++k) z[k] = double(pts(inliers[k], 2));
        const auto [lo, hi] = detail::dense_range(z);
        return UprightCylinder(f->circle, T(lo), T(hi));
    }

private:
    Circle2<T> circle_;
    bool bounded_ = false;
    T z_min_ = T(0), z_max_ = T(0);
};

}  // namespace shapesac
