// shapesac/pipelines/table_plane/labelled_truth.hpp — the true table plane of
// a frame whose points carry labels (mOSD: 1-9 = table), for judging
// detect_table_plane on real frames by paper 000's rule (Sec. IV.B: normal
// within 5 degrees, the true centre of the top within 2 cm of the plane).
#pragma once

#include <shapesac/core/point_cloud.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace shapesac::pipelines {

struct LabelledTable {
    Eigen::Vector3d normal;  ///< unit, toward the camera (the origin on its positive side)
    double offset = 0;       ///< n . p + offset = 0
    Eigen::Vector3d centre;  ///< centroid of the labelled points on the plane (the visible top's centre)
    std::size_t points = 0;  ///< labelled points used (within `band` of the plane)
};

/// The least-squares plane of the points labelled in [first, last], refit twice
/// on those within `band` of it: a hand-drawn label also covers some points of
/// the objects' feet and of the table's edge, which the first fit alone would
/// tilt toward. nullopt with fewer than 100 labelled finite points.
inline std::optional<LabelledTable> labelled_table_truth(const PointCloud& cloud, const std::vector<std::uint32_t>& labels,
                                                         std::uint32_t first = 1, std::uint32_t last = 9, double band = 0.01) {
    std::vector<Index> members;
    for (Index i = 0; i < cloud.size() && std::size_t(i) < labels.size(); ++i) {
        const auto l = labels[std::size_t(i)];
        if (l >= first && l <= last && cloud.point(i).allFinite()) members.push_back(i);
    }
    if (members.size() < 100) return std::nullopt;
    LabelledTable t;
    std::vector<Index> used = members;
    for (int pass = 0; pass < 3; ++pass) {
        if (used.size() < 3) return std::nullopt;
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const Index i : used) mean += cloud.point(i).cast<double>();
        mean /= double(used.size());
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (const Index i : used) {
            const Eigen::Vector3d d = cloud.point(i).cast<double>() - mean;
            cov += d * d.transpose();
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
        Eigen::Vector3d n = eig.eigenvectors().col(0);
        double d = -n.dot(mean);
        if (d < 0) {
            n = -n;
            d = -d;
        }
        t.normal = n;
        t.offset = d;
        t.centre = mean;
        t.points = used.size();
        if (pass == 2) break;
        std::vector<Index> near;
        for (const Index i : members)
            if (std::abs(n.dot(cloud.point(i).cast<double>()) + d) <= band) near.push_back(i);
        used.swap(near);
    }
    return t;
}

}  // namespace shapesac::pipelines
