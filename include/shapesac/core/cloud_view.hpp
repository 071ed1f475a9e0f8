// shapesac/core/cloud_view.hpp — non-owning views of points in user memory.
//
// Engines and models read points through a view so that they can run on our
// own PointCloud, on a user's Eigen matrix, or on an array of structs (PCL's
// 16-byte PointXYZ, a PointCloud2 buffer) without copying. A view over
// contiguous columns (CloudView) is what the vectorised kernels want; a view
// with a byte stride (StridedCloudView) works everywhere, only slower.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

namespace shapesac {

/// Contiguous x, y, z columns (structure of arrays); the column stride may be
/// larger than the number of points (a block of a bigger matrix).
using PointsMap = Eigen::Map<const PointMatrix, Eigen::Unaligned, Eigen::OuterStride<>>;
/// Any layout: inner stride between points, outer stride between x, y and z.
using StridedPointsMap = Eigen::Map<const PointMatrix, Eigen::Unaligned, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;

/// Points (and optionally normals, in the same layout) seen in place.
/// `known_finite` is true when the producer guarantees every coordinate is
/// finite (our PointCloud does); otherwise engines check once per call.
template <class Map>
class BasicCloudView {
public:
    using MapType = Map;

    explicit BasicCloudView(Map points, std::optional<Map> normals = std::nullopt, bool known_finite = false)
        : points_(points), normals_(normals), known_finite_(known_finite) {
        if (normals_ && normals_->rows() != points_.rows())
            detail::throw_invalid("normals have " + std::to_string(normals_->rows()) + " rows but points have " +
                                  std::to_string(points_.rows()));
        if (points_.rows() > Eigen::Index(std::numeric_limits<Index>::max()))
            detail::throw_invalid("a cloud holds at most 2^32 - 1 points");
    }

    Index size() const noexcept { return static_cast<Index>(points_.rows()); }
    bool empty() const noexcept { return points_.rows() == 0; }
    const Map& points() const noexcept { return points_; }
    bool has_normals() const noexcept { return normals_.has_value(); }
    const Map& normals() const {
        if (!normals_) detail::throw_invalid("this cloud has no normals; estimate them first (shapesac/spatial)");
        return *normals_;
    }
    bool known_finite() const noexcept { return known_finite_; }

    Eigen::Vector3f point(Index i) const { return points_.row(i).transpose(); }
    Eigen::Vector3f normal(Index i) const { return normals().row(i).transpose(); }

private:
    Map points_;
    std::optional<Map> normals_;
    bool known_finite_;
};

using CloudView = BasicCloudView<PointsMap>;
using StridedCloudView = BasicCloudView<StridedPointsMap>;

/// View of an N x 3 column-major Eigen matrix (no copy).
inline CloudView view_of(const PointMatrix& points) {
    return CloudView(PointsMap(points.data(), points.rows(), 3, Eigen::OuterStride<>(points.rows())));
}

inline CloudView view_of(const PointMatrix& points, const PointMatrix& normals) {
    return CloudView(PointsMap(points.data(), points.rows(), 3, Eigen::OuterStride<>(points.rows())),
                     PointsMap(normals.data(), normals.rows(), 3, Eigen::OuterStride<>(normals.rows())));
}

/// View of `count` structs of `stride_bytes` each whose x, y, z floats start at
/// `xyz_offset_bytes` (PCL PointXYZ: stride 16, offset 0). Normals, if any,
/// live in the same structs at `normal_offset_bytes`. The stride and offsets
/// must be multiples of sizeof(float) and `base` float-aligned; for other
/// layouts (packed PointCloud2 buffers, big-endian data) use the adapters,
/// which copy.
inline StridedCloudView view_of_structs(const void* base, std::size_t count, std::size_t stride_bytes,
                                        std::size_t xyz_offset_bytes = 0,
                                        std::optional<std::size_t> normal_offset_bytes = std::nullopt) {
    constexpr std::size_t f = sizeof(float);
    if (count > 0 && base == nullptr) detail::throw_invalid("view_of_structs: base pointer is null");
    if (stride_bytes % f != 0 || xyz_offset_bytes % f != 0 || (normal_offset_bytes && *normal_offset_bytes % f != 0))
        detail::throw_invalid("view_of_structs: stride and offsets must be multiples of 4 bytes (got stride " +
                              std::to_string(stride_bytes) + ", offset " + std::to_string(xyz_offset_bytes) + ")");
    if (reinterpret_cast<std::uintptr_t>(base) % alignof(float) != 0)
        detail::throw_invalid("view_of_structs: base pointer is not float-aligned");
    if (stride_bytes < 3 * f || xyz_offset_bytes + 3 * f > stride_bytes ||
        (normal_offset_bytes && *normal_offset_bytes + 3 * f > stride_bytes))
        detail::throw_invalid("view_of_structs: x, y, z (and normals) must fit inside one stride of " +
                              std::to_string(stride_bytes) + " bytes");
    const auto* bytes = static_cast<const unsigned char*>(base);
    const Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic> stride(1, Eigen::Index(stride_bytes / f));
    const auto n = Eigen::Index(count);
    StridedPointsMap points(reinterpret_cast<const float*>(bytes + xyz_offset_bytes), n, 3, stride);
    if (!normal_offset_bytes) return StridedCloudView(points);
    return StridedCloudView(points, StridedPointsMap(reinterpret_cast<const float*>(bytes + *normal_offset_bytes), n, 3, stride));
}

namespace detail {
/// A float is NaN or +-inf exactly when its exponent bits are all set; as an
/// integer test it is branch-free, so the counting loop vectorises.
inline std::uint32_t non_finite_bit(float v) noexcept {
    std::uint32_t b;
    std::memcpy(&b, &v, sizeof b);
    return (b & 0x7f800000u) == 0x7f800000u ? 1u : 0u;
}

/// 1 when a point has a NaN or infinite coordinate, branch-free.
inline std::size_t non_finite_row(float x, float y, float z) noexcept {
    return non_finite_bit(x) | non_finite_bit(y) | non_finite_bit(z);
}
}  // namespace detail

/// Number of points with a non-finite coordinate, and the first such index.
template <class Map>
inline std::pair<std::size_t, Index> count_non_finite(const Map& points) {
    std::size_t bad = 0;
    for (Eigen::Index i = 0; i < points.rows(); ++i)
        bad += detail::non_finite_row(points(i, 0), points(i, 1), points(i, 2));
    Index first = 0;
    if (bad)
        for (Eigen::Index i = 0; i < points.rows(); ++i)
            if (!(std::isfinite(points(i, 0)) && std::isfinite(points(i, 1)) && std::isfinite(points(i, 2)))) {
                first = static_cast<Index>(i);
                break;
            }
    return {bad, first};
}

namespace detail {
/// The estimators' check of a view whose producer does not promise finite
/// points: a non-finite row throws, naming how many and the first.
template <class View>
void require_finite(const View& view) {
    if (view.known_finite()) return;
    const auto [bad, first] = count_non_finite(view.points());
    if (bad)
        throw_invalid("points contain " + std::to_string(bad) + " non-finite rows (first at index " + std::to_string(first) +
                      "); build a PointCloud from them, which drops such rows");
}
}  // namespace detail

}  // namespace shapesac
