// shapesac/pipelines/tabletop/rectangle_fill.hpp — how much of its
// minimum-area rectangle a planar patch's convex hull fills: 1 for a
// rectangle (a box's face), pi / 4 for a disc (a tin's lid, a bowl's rim),
// less for a ragged patch.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/models/cuboid/box_from_faces.hpp>
#include <shapesac/spatial/plane_hull.hpp>

#include <cmath>
#include <optional>
#include <utility>

namespace shapesac::pipelines::tabletop {

/// `flat`: the patch's points in its own plane (x, y; z = 0). Nothing when
/// the hull is degenerate (fewer than three corners, no area).
inline std::optional<double> rectangle_fill(PointMatrix flat) {
    const auto hull = spatial::plane_hull(PointCloud(std::move(flat)), Eigen::Vector3f::UnitZ(), 0.f);
    if (hull.polygon_2d.size() < 3 || !(hull.area > 0)) return std::nullopt;
    Eigen::Matrix<double, Eigen::Dynamic, 2> corners(Eigen::Index(hull.polygon_2d.size()), 2);
    for (std::size_t j = 0; j < hull.polygon_2d.size(); ++j) corners.row(Eigen::Index(j)) = hull.polygon_2d[j].transpose();
    const double th = shapesac::detail::min_area_rectangle_angle(corners);
    const Eigen::Vector2d a(std::cos(th), std::sin(th)), b(-std::sin(th), std::cos(th));
    const Eigen::VectorXd pa = corners * a, pb = corners * b;
    const double rect = (pa.maxCoeff() - pa.minCoeff()) * (pb.maxCoeff() - pb.minCoeff());
    return rect > 0 ? hull.area / rect : 0.0;
}

}  // namespace shapesac::pipelines::tabletop
