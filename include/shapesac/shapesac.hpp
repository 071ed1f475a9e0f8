// shapesac/shapesac.hpp — the header-only core in one include (Eigen only):
// cloud, plane, cylinder, cuboid and circle models, constraints, the sample-consensus estimators and the
// Hough transforms. The spatial toolkit (nanoflann), the simulator and the
// I/O target have their own headers. Include single headers to compile less.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/result.hpp>

#include <shapesac/models/circle2.hpp>
#include <shapesac/models/circle3.hpp>
#include <shapesac/models/cone.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/line3.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/models/sample_defect.hpp>
#include <shapesac/models/sphere.hpp>
#include <shapesac/models/table_frame.hpp>
#include <shapesac/models/upright_cylinder.hpp>

#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/constraints/height_range.hpp>
#include <shapesac/constraints/inlier_support.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/constraints/region_of_interest.hpp>
#include <shapesac/constraints/size_range.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/sequential.hpp>

#include <shapesac/hough/randomized_hough.hpp>
#include <shapesac/hough/standard_hough.hpp>
