// shapesac/pipelines/tabletop/options.hpp — the thresholds of paper 003's
// tabletop-object pipeline (Sec. IV.A) and the limits of Algorithm 2.
//
// Paper 003 uses: objects at most T = 30 cm high (ThreHeObject), cups at most
// 10 cm high (ThreHeObjectCup) with radius at most 5 cm (r_c), boxes at most
// 20 cm wide (w_b) with the biggest visible face at most 40 x 30 cm and the
// second at most 40 x 10 cm, and an inlier rate of 80 %. The defaults below
// keep these and add, where a measured size is noisy, the slack a Kinect's
// depth noise needs (stated per field), never more.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/pipelines/tabletop/surface_graph.hpp>
#include <shapesac/pipelines/tabletop/surface_segments.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace shapesac::pipelines {

struct TabletopObjectsOptions {
    TablePlaneOptions table;  ///< Step 2: the table plane (paper 000's pipeline)

    // Step 4: separating objects, table and the rest (table frame, z up).
    double object_height_max = 0.30;  ///< T: object points have 0 < z < T (paper 003: 30 cm)
    double table_band = 0.012;        ///< t: points with z < t belong to the table
    /// Noise allowance on T: object points are cropped at T + height_slack, and
    /// a region whose robust top exceeds T + height_slack / 2 reaches the crop
    /// and so is taller than T (a chair's back, a wall, a person).
    double height_slack = 0.03;
    /// Object points lie at least this far inside the table's outline. Where the
    /// table stands against a wall, the wall rises from the outline's edge, and
    /// its noisy points fall half inside; a margin a few times the depth noise
    /// keeps them out (objects stand on the table, not on its edge).
    double outline_margin = 0.015;
    /// The band grows with the depth noise: a point at depth d is on the table
    /// while z < max(t, band_sigmas * sigma(d)), sigma(d) = depth_noise * d^2
    /// (the Kinect's random error, Khoshelham & Elberink 2012), so the far
    /// table's noise does not rise into the object set.
    double band_sigmas = 2.5;
    double depth_noise = 1.425e-3;      ///< sigma(d) = depth_noise * d^2, metres (Kinect v1); 0 disables
    float cluster_tolerance = 0.02f;    ///< Algorithm 1's Radius, metres
    std::size_t min_cluster_points = 40;  ///< Algorithm 1's ThresSizeRegion
    /// Depth frames: image neighbours up to this many pixels apart are linked
    /// (spatial/euclidean_clustering.hpp), bridging the one- or two-pixel
    /// dropouts a Kinect leaves on a glossy cup.
    int cluster_pixel_window = 2;

    // Algorithm 2, cups: an upright cylinder standing on the table.
    double cup_height_min = 0.03;   ///< below this a region is table clutter
    double cup_height_max = 0.11;   ///< ThreHeObjectCup = 10 cm, + 1 cm for the noise of the top
    double cup_radius_min = 0.02;
    double cup_radius_max = 0.055;  ///< r_c = 5 cm, + 0.5 cm for the circle fit's noise
    double cup_min_arc_deg = 120.0; ///< the wall seen around at least this much of the circle (a camera sees ~180)
    double cup_threshold = 0.004;   ///< inlier distance floor; grows as fit_sigmas * sigma(depth)

    // Algorithm 2, boxes: one to three perpendicular faces.
    double box_side_min = 0.05;     ///< every edge at least this long
    double box_width_max = 0.22;    ///< the shorter horizontal edge (w_b = 20 cm, + 2 cm noise)
    double box_length_max = 0.42;   ///< the longer horizontal edge (biggest face 40 cm, + 2 cm)
    double box_height_min = 0.02;
    /// The top's convex hull fills at least this share of its minimum-area
    /// rectangle (a rectangle 1, a disc pi / 4 = 0.785).
    double box_min_top_fill = 0.83;
    double box_threshold = 0.005;   ///< inlier distance floor; grows as fit_sigmas * sigma(depth)
    double face_angle_tolerance_deg = 12.0;  ///< faces horizontal / vertical / perpendicular within this
    std::size_t min_face_points = 15;

    // Solids in any pose (beyond paper 003's upright cups and boxes on the table).
    /// Cylinders (cans, mugs, tins, bottles, lying or upright): the thinnest a
    /// Kinect resolves as curved at 1 m (1.5 cm: 8 pixels across the
    /// diameter, the normal turning 15 degrees a pixel)...
    double cylinder_radius_min = 0.015;
    /// ... to the widest a hand or a parallel gripper encloses (a 24 cm tin or pot).
    double cylinder_radius_max = 0.12;
    /// The least arc of a cylinder's wall seen (degrees): a camera sees
    /// about half a cylinder's wall, an occluder can hide some; a narrower
    /// strip is as well a plane.
    double cylinder_min_arc_deg = 60.0;
    /// No edge of a tabletop object is longer (a tray, a shoebox); a longer
    /// solid is furniture, a wall or the table's own rim.
    double object_edge_max = 0.5;
    /// A solid stands on a surface (the table, or an object's top) when its
    /// lowest points are within this of it: the table band, plus the Kinect's
    /// noise and the lower edge its shadow hides.
    double support_tolerance = 0.03;
    tabletop::SurfaceGraphOptions surface_graph;   ///< the neighbours of the object points (depth discontinuities)
    tabletop::SegmentationOptions segmentation;    ///< surfaces and solids

    double fit_sigmas = 2.5;           ///< inlier thresholds are max(floor, fit_sigmas * sigma(depth))
    /// ... but at most this: beyond it a cup's wall (3 cm radius) and a box's
    /// corner blur into each other, and far regions stay unlabelled.
    double threshold_max = 0.015;
    /// Hypotheses are generated from at most this many points of a region
    /// (an even stride through it); shares, extents and costs use all of them.
    std::size_t max_fit_points = 400;
    double min_inlier_share = 0.80;    ///< t_inlier (paper 003: 80 %)
    std::size_t max_iterations = 400;  ///< per fit (cylinder, each face)
    double confidence = 0.995;
    std::uint64_t seed = 1;

    void validate() const {
        using shapesac::detail::require;
        table.validate();
        require(object_height_max > 0 && std::isfinite(object_height_max), "object_height_max", "finite and > 0", object_height_max);
        require(table_band >= 0 && table_band < object_height_max, "table_band", "in [0, object_height_max)", table_band);
        require(height_slack >= 0 && std::isfinite(height_slack), "height_slack", "finite and >= 0", height_slack);
        require(outline_margin >= 0 && std::isfinite(outline_margin), "outline_margin", "finite and >= 0", outline_margin);
        require(band_sigmas >= 0 && std::isfinite(band_sigmas), "band_sigmas", "finite and >= 0", band_sigmas);
        require(depth_noise >= 0 && std::isfinite(depth_noise), "depth_noise", "finite and >= 0", depth_noise);
        require(cluster_tolerance > 0 && std::isfinite(cluster_tolerance), "cluster_tolerance", "finite and > 0", cluster_tolerance);
        require(cluster_pixel_window >= 1 && cluster_pixel_window <= 64, "cluster_pixel_window", "in [1, 64]", cluster_pixel_window);
        require(min_cluster_points >= 3, "min_cluster_points", ">= 3", min_cluster_points);
        require(cup_height_min >= 0 && cup_height_min <= cup_height_max && std::isfinite(cup_height_max), "cup height range",
                "finite with 0 <= min <= max", cup_height_max);
        require(cup_radius_min > 0 && cup_radius_min <= cup_radius_max && std::isfinite(cup_radius_max), "cup radius range",
                "finite with 0 < min <= max", cup_radius_max);
        require(cup_min_arc_deg >= 0 && cup_min_arc_deg <= 360, "cup_min_arc_deg", "in [0, 360]", cup_min_arc_deg);
        require(cup_threshold > 0 && std::isfinite(cup_threshold), "cup_threshold", "finite and > 0", cup_threshold);
        require(box_side_min > 0 && box_side_min <= box_width_max && box_width_max <= box_length_max && std::isfinite(box_length_max),
                "box size limits", "finite with 0 < box_side_min <= box_width_max <= box_length_max", box_width_max);
        require(box_height_min >= 0 && box_height_min < object_height_max, "box_height_min", "in [0, object_height_max)", box_height_min);
        require(box_min_top_fill >= 0 && box_min_top_fill <= 1, "box_min_top_fill", "in [0, 1]", box_min_top_fill);
        require(box_threshold > 0 && std::isfinite(box_threshold), "box_threshold", "finite and > 0", box_threshold);
        require(face_angle_tolerance_deg > 0 && face_angle_tolerance_deg < 45, "face_angle_tolerance_deg", "in (0, 45)",
                face_angle_tolerance_deg);
        require(min_face_points >= 3, "min_face_points", ">= 3", min_face_points);
        require(threshold_max >= std::max(cup_threshold, box_threshold) && std::isfinite(threshold_max), "threshold_max",
                "finite and >= cup_threshold and box_threshold", threshold_max);
        require(max_fit_points >= 20, "max_fit_points", ">= 20", max_fit_points);
        require(fit_sigmas >= 0 && std::isfinite(fit_sigmas), "fit_sigmas", "finite and >= 0", fit_sigmas);
        require(min_inlier_share > 0 && min_inlier_share <= 1, "min_inlier_share", "in (0, 1]", min_inlier_share);
        require(max_iterations >= 1, "max_iterations", ">= 1", max_iterations);
        require(confidence > 0 && confidence < 1, "confidence", "in (0, 1)", confidence);
        require(cylinder_radius_min > 0 && cylinder_radius_min <= cylinder_radius_max && std::isfinite(cylinder_radius_max),
                "cylinder radius range", "finite with 0 < min <= max", cylinder_radius_max);
        require(cylinder_min_arc_deg >= 0 && cylinder_min_arc_deg <= 360, "cylinder_min_arc_deg", "in [0, 360]", cylinder_min_arc_deg);
        require(object_edge_max > 0 && std::isfinite(object_edge_max), "object_edge_max", "finite and > 0", object_edge_max);
        require(support_tolerance >= 0 && std::isfinite(support_tolerance), "support_tolerance", "finite and >= 0", support_tolerance);
        require(surface_graph.jump_ratio > 0 && std::isfinite(surface_graph.jump_ratio), "surface_graph.jump_ratio", "finite and > 0",
                surface_graph.jump_ratio);
        require(surface_graph.knn >= 3, "surface_graph.knn", ">= 3", surface_graph.knn);
        require(surface_graph.knn_radius > 0 && std::isfinite(surface_graph.knn_radius), "surface_graph.knn_radius", "finite and > 0",
                surface_graph.knn_radius);
        require(segmentation.plane_threshold > 0 && std::isfinite(segmentation.plane_threshold), "segmentation.plane_threshold",
                "finite and > 0", segmentation.plane_threshold);
        require(segmentation.plane_normal_deg > 0 && segmentation.plane_normal_deg < 90, "segmentation.plane_normal_deg", "in (0, 90)",
                segmentation.plane_normal_deg);
        require(segmentation.plane_max_curvature > 0 && std::isfinite(segmentation.plane_max_curvature), "segmentation.plane_max_curvature",
                "finite and > 0", segmentation.plane_max_curvature);
        require(segmentation.curved_normal_deg > 0 && segmentation.curved_normal_deg < 90, "segmentation.curved_normal_deg",
                "in (0, 90)", segmentation.curved_normal_deg);
        require(segmentation.coplanar_deg >= 0 && segmentation.coplanar_deg < 90, "segmentation.coplanar_deg", "in [0, 90)",
                segmentation.coplanar_deg);
        require(segmentation.min_plane_points >= 3 && segmentation.min_curved_points >= 3, "segmentation piece sizes", ">= 3",
                std::min(segmentation.min_plane_points, segmentation.min_curved_points));
        require(segmentation.absorb_rings >= 0 && segmentation.absorb_rings <= 16, "segmentation.absorb_rings", "in [0, 16]",
                segmentation.absorb_rings);
    }

    /// The depth-dependent noise sigma(d), metres.
    double sigma_at(double depth) const noexcept { return depth_noise * depth * depth; }
    /// The inlier distance of a fit at `depth` with the given floor.
    double threshold_at(double depth, double floor) const noexcept {
        return std::min(threshold_max, std::max(floor, fit_sigmas * sigma_at(depth)));
    }
};

}  // namespace shapesac::pipelines
