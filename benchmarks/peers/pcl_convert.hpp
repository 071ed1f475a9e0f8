// Our cloud as a PCL XYZ cloud (copied once per input, outside the timing).
#pragma once

#include <shapesac/core/point_cloud.hpp>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace shapesac::peers {

inline pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl_xyz(const PointCloud& c) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
    out->points.resize(c.size());
    for (Index i = 0; i < c.size(); ++i) {
        const auto p = c.point(i);
        out->points[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
    }
    out->width = std::uint32_t(c.size());
    out->height = 1;
    out->is_dense = true;
    return out;
}

}  // namespace shapesac::peers
