// shapesac/shapesac.hpp — everything in the header-only core (Eigen and
// nanoflann only). Include the individual headers to compile less.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/result.hpp>

#include <shapesac/models/plane.hpp>

#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/constraints/height_range.hpp>
#include <shapesac/constraints/inlier_support.hpp>
#include <shapesac/constraints/region_of_interest.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/sequential.hpp>
