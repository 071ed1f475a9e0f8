// shapesac/core/types.hpp — the few type names every header shares.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace shapesac {

/// Index of a point in a cloud. 32 bits keep inlier lists compact; clouds are
/// limited to 2^32 - 1 points (checked at construction).
using Index = std::uint32_t;

/// N x 3 float, column-major: x, y and z are each contiguous (structure of
/// arrays), which is what lets the residual kernels vectorise.
using PointMatrix = Eigen::Matrix<float, Eigen::Dynamic, 3>;

template <class T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <class T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;

}  // namespace shapesac
