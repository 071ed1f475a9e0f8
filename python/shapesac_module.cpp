// shapesac_module.cpp — the `shapesac` Python module (pybind11): the
// sample-consensus engine on NumPy arrays without copying them, constraints
// composed with & | ~, the three pipelines, the readers and the simulator.
//
// One translation unit on purpose: the engine's templates are instantiated
// once here for one view type (StridedCloudView, which sees C- and
// Fortran-ordered arrays in place) and two constraint types, so the module
// compiles in one step. The C++ headers stay free of Python; everything
// Python-specific lives in this file.
#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/refinement/refiners.hpp>
#include <shapesac/consensus/registry.hpp>
#include <shapesac/consensus/whole_cloud_fit.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/height_range.hpp>
#include <shapesac/constraints/inlier_support.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/io/read_input.hpp>
#include <shapesac/io/result_json.hpp>
#include <shapesac/kernels/finite_scan.hpp>
#include <shapesac/kernels/narrow_columns.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/pipelines/ground_normal.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/pipelines/tabletop_objects.hpp>
#include <shapesac/sim/dataset.hpp>
#include <shapesac/sim/ground_truth_json.hpp>
#include <shapesac/spatial/normal_estimation.hpp>

#include <pybind11/numpy.h>
#include <pybind11/operators.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace py = pybind11;
using namespace shapesac;

namespace {

// ---------------------------------------------------------------------------
// JSON documents (shapesac/io/result_json.hpp) as Python objects.

py::object to_python(const nlohmann::json& j) {
    switch (j.type()) {
        case nlohmann::json::value_t::null: return py::none();
        case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
        case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
        case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
        case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
        case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
        case nlohmann::json::value_t::array: {
            py::list l;
            for (const auto& e : j) l.append(to_python(e));
            return std::move(l);
        }
        case nlohmann::json::value_t::object: {
            py::dict d;
            for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = to_python(it.value());
            return std::move(d);
        }
        default: return py::none();
    }
}

// ---------------------------------------------------------------------------
// NumPy arrays out: copies of small vectors, views of owned buffers.

py::array_t<double> vec3(const Eigen::Vector3d& v) {
    py::array_t<double> a(3);
    auto m = a.mutable_unchecked<1>();
    for (int k = 0; k < 3; ++k) m(k) = v(k);
    return a;
}
template <class Derived>
py::array_t<double> matrix(const Eigen::MatrixBase<Derived>& src) {
    py::array_t<double> a({py::ssize_t(src.rows()), py::ssize_t(src.cols())});
    auto m = a.mutable_unchecked<2>();
    for (Eigen::Index r = 0; r < src.rows(); ++r)
        for (Eigen::Index c = 0; c < src.cols(); ++c) m(r, c) = double(src(r, c));
    return a;
}
template <class T, class U>
py::array_t<T> array_of(const std::vector<U>& v) {
    py::array_t<T> a(py::ssize_t(v.size()));
    T* out = a.mutable_data();
    for (std::size_t k = 0; k < v.size(); ++k) out[k] = T(v[k]);
    return a;
}

// ---------------------------------------------------------------------------
// Clouds: what read() and simulate() return; accepted wherever points are.

struct PyCloud {
    io::CloudData data;
    std::optional<io::DepthImage> depth;
    io::PinholeIntrinsics intrinsics;
    double depth_scale = io::depth_scale_millimetres;
    std::string path;
    std::string format;
    std::optional<nlohmann::json> truth;  // simulate(): the ground truth
    std::vector<std::int32_t> sim_labels;  // simulate(): per-point labels (signed)

    const PointCloud& cloud() const { return data.cloud; }
};

/// An N x 3 float32 NumPy view of a column-major Eigen matrix owned by
/// `owner`, read-only: the cloud's points are known finite, and the engines
/// trust that without checking again.
py::array points_view(const PointMatrix& m, py::handle owner) {
    const auto n = py::ssize_t(m.rows());
    py::array a(py::dtype::of<float>(), {n, py::ssize_t(3)}, {py::ssize_t(sizeof(float)), py::ssize_t(sizeof(float)) * n}, m.data(), owner);
    a.attr("setflags")(py::arg("write") = false);
    return a;
}

// ---------------------------------------------------------------------------
// Points in: N x 3 or H x W x 3, float32 in place, float64 converted once.

/// Not movable: `cloud` and `view` may point into `owned`.
struct Input {
    Input() = default;
    Input(const Input&) = delete;
    Input& operator=(const Input&) = delete;
    py::object keep;                     // the array the view reads
    std::optional<PointCloud> owned;     // when rows had to be dropped (or a Cloud was given: then `cloud` points there)
    const PointCloud* cloud = nullptr;   // set when the points live in a PointCloud
    std::optional<StridedCloudView> view;
    /// The same points as contiguous x, y, z columns (a PointCloud, a
    /// Fortran-ordered array), when they are: the vectorised plane kernels.
    std::optional<CloudView> columns;
    std::size_t rows = 0;                // rows the caller gave
    std::size_t dropped = 0;             // non-finite rows dropped
    int width = 0, height = 0;           // organized input (H x W x 3)
    bool map_rows = false;               // `owned` dropped rows of the caller's array: map back through source_index
    /// The engine reads a copy that only this Input holds (a conversion, or
    /// `owned`), not memory the caller can still write.
    bool private_points = false;

    /// The caller's row of engine point i (for a Cloud: its index in Cloud.points).
    std::int64_t row_of(Index i) const { return map_rows ? cloud->source_index(i) : std::int64_t(i); }
};

std::string shape_text(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtype_text(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

StridedCloudView view_over(const PointCloud& c) {
    const auto n = Eigen::Index(c.size());
    const Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic> s(std::max<Eigen::Index>(n, 1), 1);
    StridedPointsMap p(c.points().data(), n, 3, s);
    if (c.has_normals()) return StridedCloudView(p, StridedPointsMap(c.normals().data(), n, 3, s), true);
    return StridedCloudView(p, std::nullopt, true);
}

/// Contiguous columns of a PointCloud (CloudView), for the vectorised kernels.
void add_columns(Input& in) {
    if (in.cloud) in.columns.emplace(in.cloud->view());
}

/// A float64 coordinate as float32, by IEEE 754's conversion: a value beyond
/// float's range becomes +-inf (as NumPy's cast makes it), so that its row is
/// dropped as non-finite, and NaN stays NaN (kernels/narrow_columns.hpp rounds
/// the same way).
static_assert(std::numeric_limits<float>::is_iec559 && std::numeric_limits<double>::is_iec559,
              "the float64 -> float32 conversion relies on IEEE 754 semantics");
inline float narrow(double v) noexcept { return static_cast<float>(v); }

/// An N x 3 float64 array as a new float32 one with contiguous x, y, z
/// columns (Fortran order): one pass, C order (NumPy's default) by the
/// kernel layer's vectorised conversion, any other layout through strides.
/// The rows that are not finite as float32 are counted on the way into `non_finite`.
py::array columns_of_doubles(const py::array& a, std::size_t& non_finite) {
    const py::ssize_t n = a.shape(0);
    py::array_t<float, py::array::f_style> out({n, py::ssize_t(3)});
    float* x = out.mutable_data();
    float* y = x + n;
    float* z = y + n;
    if (a.strides(1) == py::ssize_t(sizeof(double)) && a.strides(0) == py::ssize_t(3 * sizeof(double)) &&
        reinterpret_cast<std::uintptr_t>(a.data()) % alignof(double) == 0) {
        // The kernel layer's conversion (AVX2 where the CPU has it; the module
        // itself is built for baseline x86-64).
        non_finite = kernels::narrow_columns(static_cast<const double*>(a.data()), std::ptrdiff_t(n), x, y, z);
    } else {
        const auto* base = static_cast<const char*>(a.data());
        const py::ssize_t s0 = a.strides(0), s1 = a.strides(1);
        const auto at = [&](py::ssize_t i, int k) {
            double v;
            std::memcpy(&v, base + i * s0 + k * s1, sizeof v);
            return narrow(v);
        };
        std::size_t bad = 0;
        for (py::ssize_t i = 0; i < n; ++i) {
            x[i] = at(i, 0);
            y[i] = at(i, 1);
            z[i] = at(i, 2);
            bad += detail::non_finite_row(x[i], y[i], z[i]);
        }
        non_finite = bad;
    }
    return std::move(out);
}

/// The float32 array `obj` as (rows, 3) with its strides in floats, or a
/// float32 copy when its layout cannot be seen in place. Where the copy
/// already counted the rows that are not finite, `non_finite` holds the count.
py::array float_points(py::handle obj, const char* what, int& width, int& height, std::optional<std::size_t>* non_finite = nullptr) {
    if (!py::isinstance<py::array>(obj))
        throw py::value_error(std::string("shapesac: ") + what + " must be a NumPy array (N x 3 or H x W x 3), got " +
                              py::str(py::type::of(obj).attr("__name__")).cast<std::string>());
    py::array a = py::reinterpret_borrow<py::array>(obj);
    const char kind = a.dtype().kind();
    if (kind != 'f')
        throw py::value_error(std::string("shapesac: ") + what + " must be float32 or float64 (got " + dtype_text(a) + ")");
    const bool organized = a.ndim() == 3 && a.shape(2) == 3;
    if (!((a.ndim() == 2 && a.shape(1) == 3) || organized))
        throw py::value_error(std::string("shapesac: ") + what + " must be an N x 3 or H x W x 3 array (got shape " + shape_text(a) + ")");
    if (organized) {
        height = int(a.shape(0));
        width = int(a.shape(1));
        if (a.shape(0) > std::numeric_limits<int>::max() || a.shape(1) > std::numeric_limits<int>::max())
            throw py::value_error(std::string("shapesac: ") + what + " is too large an image (shape " + shape_text(a) + ")");
    }
    if (a.dtype().itemsize() != sizeof(float) || kind != 'f') {
        // float64 (or float16): one conversion to float32. An N x 3 array is
        // written as contiguous x, y, z columns (Fortran order), the layout the
        // vectorised plane kernels read; an image keeps C order, so that its two
        // pixel axes collapse into one stride.
        if (a.ndim() == 2 && a.dtype().is(py::dtype::of<double>())) {
            std::size_t bad = 0;
            a = columns_of_doubles(a, bad);
            if (non_finite) *non_finite = bad;
        } else if (a.ndim() == 2)
            a = py::array_t<float, py::array::f_style | py::array::forcecast>::ensure(a);
        else
            a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
        if (!a) throw py::error_already_set();
    }
    // The engine sees (rows, 3) with strides in whole floats; an H x W x 3
    // image needs its two pixel axes to collapse into one stride.
    const auto fits = [&]() {
        if (!a.dtype().is(py::dtype::of<float>())) return false;
        if (reinterpret_cast<std::uintptr_t>(a.data()) % alignof(float) != 0) return false;
        for (py::ssize_t k = 0; k < a.ndim(); ++k)
            if (a.strides(k) % py::ssize_t(sizeof(float)) != 0 || a.strides(k) < 0) return false;
        if (a.ndim() == 3 && a.shape(0) > 1 && a.strides(0) != a.strides(1) * a.shape(1)) return false;
        return true;
    };
    if (!fits()) a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
    return a;
}

/// Rows of the float32 array `a` (seen as `pm`) with a NaN or infinite
/// coordinate: one vectorised test of the whole block when it is contiguous
/// (nearly always all finite), the rows counted only when it is not.
std::size_t non_finite_rows(const py::array& a, const StridedPointsMap& pm) {
    const bool contiguous = (a.flags() & (py::array::c_style | py::array::f_style)) != 0;
    if (contiguous && !kernels::any_non_finite(static_cast<const float*>(a.data()), std::ptrdiff_t(a.size()))) return 0;
    return count_non_finite(pm).first;
}

/// Points (and optional normals) for an engine. Rows with a NaN or an
/// infinite coordinate are dropped and counted, as PointCloud does; then the
/// points are copied once into a PointCloud. Otherwise the array is seen in place.
std::unique_ptr<Input> make_input(py::handle points, py::handle normals) {
    auto holder = std::make_unique<Input>();
    Input& in = *holder;
    if (py::isinstance<PyCloud>(points)) {
        const PyCloud& c = points.cast<const PyCloud&>();
        in.keep = py::reinterpret_borrow<py::object>(points);
        in.cloud = &c.cloud();
        in.rows = std::size_t(c.cloud().size()) + c.cloud().dropped_non_finite();
        in.dropped = c.cloud().dropped_non_finite();
        if (!normals.is_none()) {
            int w = 0, h = 0;
            py::array na = float_points(normals, "normals", w, h);
            if (na.size() / 3 != py::ssize_t(c.cloud().size()))
                throw py::value_error("shapesac: normals have " + std::to_string(na.size() / 3) + " rows but the cloud has " +
                                      std::to_string(c.cloud().size()) + " points");
            PointMatrix nm(Eigen::Index(c.cloud().size()), 3);
            auto r = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(na);
            const float* src = r.data();
            for (Eigen::Index i = 0; i < nm.rows(); ++i)
                for (int k = 0; k < 3; ++k) nm(i, k) = src[i * 3 + k];
            in.owned = c.cloud();
            in.owned->set_normals(std::move(nm));
            in.cloud = &*in.owned;
        }
        in.view.emplace(view_over(*in.cloud));
        add_columns(in);
        return holder;
    }
    std::optional<std::size_t> counted;
    py::array a = float_points(points, "points", in.width, in.height, &counted);
    in.keep = a;
    in.private_points = !a.is(points);
    const py::ssize_t n = a.size() / 3;
    in.rows = std::size_t(n);
    if (n == 0) throw py::value_error("shapesac: points is empty (shape " + shape_text(a) + "); give at least one point");
    if (n > py::ssize_t(std::numeric_limits<std::int32_t>::max()))
        throw py::value_error("shapesac: a cloud holds at most 2^31 - 1 points (got " + std::to_string(n) + ")");
    const py::ssize_t point_stride = a.strides(a.ndim() - 2) / py::ssize_t(sizeof(float));
    const py::ssize_t coord_stride = a.strides(a.ndim() - 1) / py::ssize_t(sizeof(float));
    const Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic> s(coord_stride, point_stride);
    StridedPointsMap pm(static_cast<const float*>(a.data()), Eigen::Index(n), 3, s);

    std::optional<py::array> na;
    if (!normals.is_none()) {
        int w = 0, h = 0;
        na = float_points(normals, "normals", w, h);
        if (na->size() / 3 != n)
            throw py::value_error("shapesac: normals have " + std::to_string(na->size() / 3) + " rows but points have " + std::to_string(n));
    }
    const std::size_t bad = counted ? *counted : non_finite_rows(a, pm);
    if (bad == 0) {
        if (na) {
            const Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic> ns(na->strides(na->ndim() - 1) / py::ssize_t(sizeof(float)),
                                                                   na->strides(na->ndim() - 2) / py::ssize_t(sizeof(float)));
            in.view.emplace(pm, StridedPointsMap(static_cast<const float*>(na->data()), Eigen::Index(n), 3, ns), true);
            in.keep = py::make_tuple(a, *na);
        } else {
            in.view.emplace(pm, std::nullopt, true);
            if (coord_stride > 0 && point_stride == 1)  // Fortran order: contiguous columns
                in.columns.emplace(PointsMap(static_cast<const float*>(a.data()), Eigen::Index(n), 3, Eigen::OuterStride<>(coord_stride)),
                                   std::nullopt, true);
        }
        return holder;
    }
    // Non-finite rows: copy once, dropping them (PointCloud's own rule).
    PointMatrix copy = pm;
    if (na) {
        const Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic> ns(na->strides(na->ndim() - 1) / py::ssize_t(sizeof(float)),
                                                               na->strides(na->ndim() - 2) / py::ssize_t(sizeof(float)));
        PointMatrix ncopy = StridedPointsMap(static_cast<const float*>(na->data()), Eigen::Index(n), 3, ns);
        in.owned.emplace(copy, ncopy);
    } else {
        in.owned.emplace(copy);
    }
    in.cloud = &*in.owned;
    in.private_points = true;
    in.map_rows = true;
    in.dropped = in.owned->dropped_non_finite();
    in.view.emplace(view_over(*in.owned));
    add_columns(in);
    return holder;
}

/// A PointCloud for the pipelines (they take an owning cloud): a Cloud as it
/// is, an H x W x 3 array as an organized frame, an N x 3 array as a cloud.
/// Filled in place (not movable): `cloud` may point into `owned`.
struct PipelineCloud {
    PipelineCloud() = default;
    PipelineCloud(const PipelineCloud&) = delete;
    const PointCloud* cloud = nullptr;
    std::optional<PointCloud> owned;
    py::object keep;
};

void pipeline_cloud(PipelineCloud& out, py::handle obj, const std::optional<std::vector<double>>& intrinsics, double depth_scale) {
    if (py::isinstance<PyCloud>(obj)) {
        out.cloud = &obj.cast<const PyCloud&>().cloud();
        out.keep = py::reinterpret_borrow<py::object>(obj);
        return;
    }
    if (py::isinstance<py::array>(obj)) {
        py::array a = py::reinterpret_borrow<py::array>(obj);
        if (a.ndim() == 2 && a.dtype().kind() == 'u' && a.dtype().itemsize() == 2) {
            // A 16-bit depth image: back-projected as the readers do (paper 000, Eq. 2).
            io::DepthImage img;
            img.height = int(a.shape(0));
            img.width = int(a.shape(1));
            auto c = py::array_t<std::uint16_t, py::array::c_style | py::array::forcecast>::ensure(a);
            img.pixels.assign(c.data(), c.data() + c.size());
            io::PinholeIntrinsics k;
            if (intrinsics) {
                if (intrinsics->size() != 4)
                    throw py::value_error("shapesac: intrinsics must be (fx, fy, cx, cy) (got " + std::to_string(intrinsics->size()) + " values)");
                k = io::PinholeIntrinsics{(*intrinsics)[0], (*intrinsics)[1], (*intrinsics)[2], (*intrinsics)[3]};
            }
            out.owned = io::depth_to_cloud(img, k, depth_scale);
            out.cloud = &*out.owned;
            return;
        }
    }
    int w = 0, h = 0;
    py::array a = float_points(obj, "cloud", w, h);
    const py::ssize_t n = a.size() / 3;
    if (n == 0) throw py::value_error("shapesac: cloud is empty (shape " + shape_text(a) + ")");
    const Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic> s(a.strides(a.ndim() - 1) / py::ssize_t(sizeof(float)),
                                                          a.strides(a.ndim() - 2) / py::ssize_t(sizeof(float)));
    const PointMatrix m = StridedPointsMap(static_cast<const float*>(a.data()), Eigen::Index(n), 3, s);
    out.owned = w > 0 ? PointCloud::organized(w, h, m) : PointCloud(m);
    out.cloud = &*out.owned;
    return;
}

/// Cups are cylinders whose points' normals agree with the surface: a point
/// whose normal is more than 20 degrees off the radial direction is an
/// outlier (the same model as `shapesac fit --model cylinder`).
using CylinderModel = Cylinder<float, NormalAngleWithinDeg<20>>;
using BoxModel = Cuboid<float>;

// ---------------------------------------------------------------------------
// Constraints: a tree built in Python, judged with the algebra of
// shapesac/constraints/constraint.hpp (AllOf, AnyOf, NoneOf).

/// One box axis within `max_angle` of `axis`: a box has three directions, so
/// "normal within" means any of them (the `shapesac fit --axis` rule for cuboids).
struct BoxAxisNear {
    Eigen::Vector3d axis;
    double max_angle;
    template <class M>
    bool accept_hypothesis(const M& box) const {
        for (int k = 0; k < 3; ++k)
            if (shapesac::detail::line_angle(box.rotation().col(k).template cast<double>(), axis) <= max_angle) return true;
        return false;
    }
};

using Leaf = std::variant<DirectionNearAxis, DirectionPerpendicularToAxis, PlaneHeightRange, PlaneDistanceRange, RadiusRange, MinInliers,
                          MinInlierShare>;

struct Node {
    enum Kind { LeafNode, And, Or, Not } kind = LeafNode;
    std::optional<Leaf> leaf;
    std::shared_ptr<const Node> a, b;
    std::string text;  // repr
};

struct PyConstraint {
    std::shared_ptr<const Node> node;
};

PyConstraint make_leaf(Leaf leaf, std::string text) {
    auto n = std::make_shared<Node>();
    n->leaf = std::move(leaf);
    n->text = std::move(text);
    return {n};
}
PyConstraint combine(Node::Kind kind, const PyConstraint& a, const PyConstraint* b) {
    auto n = std::make_shared<Node>();
    n->kind = kind;
    n->a = a.node;
    if (b) n->b = b->node;
    n->text = kind == Node::Not ? "~" + a.node->text : "(" + a.node->text + (kind == Node::And ? " & " : " | ") + b->node->text + ")";
    return {n};
}

bool has_consensus_leaf(const Node& n) {
    if (n.kind == Node::Not) return true;  // a negation is decided on the whole candidate
    if (n.kind == Node::LeafNode) return std::holds_alternative<MinInliers>(*n.leaf) || std::holds_alternative<MinInlierShare>(*n.leaf);
    return has_consensus_leaf(*n.a) || has_consensus_leaf(*n.b);
}

/// Which models a leaf applies to ("" when all).
const char* leaf_models(const Leaf& l) {
    if (std::holds_alternative<PlaneHeightRange>(l) || std::holds_alternative<PlaneDistanceRange>(l)) return "plane";
    if (std::holds_alternative<RadiusRange>(l)) return "cylinder";
    if (std::holds_alternative<DirectionPerpendicularToAxis>(l)) return "plane|cylinder";
    return "";
}
void check_applies(const Node& n, const std::string& model) {
    if (n.kind != Node::LeafNode) {
        check_applies(*n.a, model);
        if (n.b) check_applies(*n.b, model);
        return;
    }
    const std::string allowed = leaf_models(*n.leaf);
    if (allowed.empty()) return;
    if (allowed.find(model) == std::string::npos)
        throw py::value_error("shapesac: constraint " + n.text + " applies to model " + allowed + ", not " + model);
}

template <class M>
bool leaf_hypothesis(const Leaf& l, const M& m) {
    constexpr bool plane = std::is_same_v<M, Plane<float>>, box = std::is_same_v<M, BoxModel>, cylinder = !plane && !box;
    return std::visit(
        [&](const auto& c) -> bool {
            using C = std::decay_t<decltype(c)>;
            // Leaves that do not apply to M were refused by check_applies before the fit.
            if constexpr (std::is_same_v<C, DirectionNearAxis>) {
                if constexpr (box) return BoxAxisNear{c.axis, c.max_angle}.accept_hypothesis(m);
                else return check_hypothesis(c, m);
            } else if constexpr (std::is_same_v<C, DirectionPerpendicularToAxis>) {
                if constexpr (box) return true;
                else return check_hypothesis(c, m);
            } else if constexpr (std::is_same_v<C, PlaneHeightRange> || std::is_same_v<C, PlaneDistanceRange>) {
                if constexpr (plane) return check_hypothesis(c, m);
                else return true;
            } else if constexpr (std::is_same_v<C, RadiusRange>) {
                if constexpr (cylinder) return check_hypothesis(c, m);
                else return true;
            } else {
                return check_hypothesis(c, m);  // consensus-stage leaves accept here
            }
        },
        l);
}

template <class M, class View>
bool leaf_consensus(const Leaf& l, const M& m, const Consensus<View>& cs) {
    return std::visit([&](const auto& c) -> bool { return check_consensus(c, m, cs); }, l);
}

template <class M>
bool node_hypothesis(const Node& n, const M& m) {
    switch (n.kind) {
        case Node::LeafNode: return leaf_hypothesis(*n.leaf, m);
        case Node::And: return node_hypothesis(*n.a, m) && node_hypothesis(*n.b, m);
        case Node::Or: return node_hypothesis(*n.a, m) || node_hypothesis(*n.b, m);
        case Node::Not: return true;  // no early rejection is sound for a negation
    }
    return true;
}
template <class M, class View>
bool node_accepts(const Node& n, const M& m, const Consensus<View>& c);
template <class M, class View>
bool node_consensus(const Node& n, const M& m, const Consensus<View>& c) {
    switch (n.kind) {
        case Node::LeafNode: return leaf_consensus(*n.leaf, m, c);
        case Node::And: return node_consensus(*n.a, m, c) && node_consensus(*n.b, m, c);
        case Node::Or: return node_accepts(*n.a, m, c) || node_accepts(*n.b, m, c);
        case Node::Not: return !node_accepts(*n.a, m, c);
    }
    return true;
}
template <class M, class View>
bool node_accepts(const Node& n, const M& m, const Consensus<View>& c) {
    return node_hypothesis(n, m) && node_consensus(n, m, c);
}

/// The tree as an engine constraint with a hypothesis stage only: the
/// engine then skips the inlier lists a consensus stage would need, as it
/// does for the C++ constraints of the same kind. An empty tree accepts all.
struct TreeHypothesis : Constraint<TreeHypothesis> {
    const Node* root = nullptr;
    template <class M>
    bool accept_hypothesis(const M& m) const {
        return !root || node_hypothesis(*root, m);
    }
};
/// The tree with a consensus stage (inlier counts and shares, negations).
struct TreeConsensus : Constraint<TreeConsensus> {
    const Node* root = nullptr;
    template <class M>
    bool accept_hypothesis(const M& m) const {
        return node_hypothesis(*root, m);
    }
    template <class M, class View>
    bool accept_consensus(const M& m, const Consensus<View>& c) const {
        return node_consensus(*root, m, c);
    }
};

// ---------------------------------------------------------------------------
// The engine.

struct PyFitResult {
    std::string model_type;
    bool found = false;
    std::optional<Plane<float>> plane;
    std::optional<CylinderModel> cylinder;
    std::optional<BoxModel> box;
    py::array_t<std::int64_t> inliers;
    std::string stop_reason, message, engine, refiner;
    std::size_t iterations = 0;
    double score = 0, time_ms = 0;
    std::size_t dropped_non_finite = 0;
    std::optional<double> sigma;  // MAGSAC++'s noise estimate
    py::object covariance = py::none();
    /// Planes: computes `covariance` on first read (a pass over the final
    /// inliers that a caller who never reads it does not pay for).
    std::function<py::object()> covariance_later;
    nlohmann::json doc;  // fit_result_json + engine, refiner, time_ms
};

/// PROSAC's quality without a sensor confidence: 1/range^2, because depth
/// noise grows with the square of the distance (Khoshelham & Elberink 2012),
/// as `shapesac fit --engine prosac` ranks points.
std::vector<float> range_quality(const StridedCloudView& v) {
    std::vector<float> q(std::size_t(v.size()));
    for (Index i = 0; i < v.size(); ++i) {
        const float r2 = v.point(i).squaredNorm();
        q[i] = r2 > 0 ? 1.0f / r2 : 0.0f;
    }
    return q;
}

/// A sample-consensus engine by name: one of the five of fit_with, or
/// MAGSAC++ (`builtin` empty), which brings its own refiner (sigma-consensus++).
struct ConsensusEngine {
    std::string name;
    std::optional<Estimator> builtin;
};

/// Every model refined by `Refiner`: by default as the library refines it
/// (LeastSquares: one least-squares refit of the final inliers), as
/// `Msac<Plane<float>>(o)` and `shapesac fit --refiner least_squares` do.
template <class Model, class Refiner, class View, class C>
Result<Model> run_engine(const ConsensusEngine& engine, const View& view, const ConsensusOptions& o, std::uint64_t seed, const C& constraint) {
    if (!engine.builtin) {
        // MAGSAC++ alone (MagsacEntry), not the run-time policy facade, so that
        // the module instantiates one engine per model and constraint.
        typename MagsacEntry::template Engine<Model, Refiner> magsac(o);
        return magsac.fit(view, seed, constraint);
    }
    const Estimator e = *engine.builtin;
    if constexpr (std::is_same_v<View, CloudView>) {
        // Contiguous columns (planes): RANSAC and MSAC only, the engines whose
        // fused kernels vectorise there; the caller sends the others the strided view.
        if (e == Estimator::Ransac) return Ransac<Model, Refiner>(o).fit(view, seed, constraint);
        return Msac<Model, Refiner>(o).fit(view, seed, constraint);
    } else {
        const std::vector<float> quality = e == Estimator::Prosac ? range_quality(view) : std::vector<float>{};
        return fit_with<Model, Refiner>(e, view, o, seed, constraint, EstimatorInputs{&quality});
    }
}

/// The engine on the fastest view the input offers; the result is the same on either.
template <class Model, class Refiner, class C>
Result<Model> run_on_input(const Input& in, const ConsensusEngine& e, const ConsensusOptions& o, std::uint64_t seed, const C& constraint) {
    if constexpr (std::is_same_v<Model, Plane<float>>)
        if (in.columns && (e.builtin == Estimator::Ransac || e.builtin == Estimator::Msac))
            return run_engine<Model, Refiner>(e, *in.columns, o, seed, constraint);
    return run_engine<Model, Refiner>(e, *in.view, o, seed, constraint);
}

/// The engine with the refiner named by `refiner` (planes: "least_squares",
/// "local_optimization" or "none", as `shapesac fit --refiner`; the other
/// models are refined by least squares, as the tool refines them).
template <class Model, class C>
Result<Model> run_refined(const Input& in, const ConsensusEngine& e, const std::string& refiner, const ConsensusOptions& o, std::uint64_t seed,
                          const C& constraint) {
    if (!e.builtin) return run_on_input<Model, LeastSquares>(in, e, o, seed, constraint);  // refined by sigma-consensus++
    if constexpr (std::is_same_v<Model, Plane<float>>) {
        if (refiner == LocalOptimization::kName) return run_on_input<Model, LocalOptimization>(in, e, o, seed, constraint);
        if (refiner == NoRefit::kName) return run_on_input<Model, NoRefit>(in, e, o, seed, constraint);
    }
    return run_on_input<Model, LeastSquares>(in, e, o, seed, constraint);
}

/// The least-squares Fit of a plane's final inliers (its covariance). Over
/// contiguous columns, from their streamed moments within t (one vectorised
/// pass) when that set is the inlier list (same count: RANSAC's and MSAC's
/// inliers are exactly the points within t); else from the list.
std::optional<Plane<float>::Fit> plane_fit_of_inliers(const Input& in, const Plane<float>& model, const std::vector<Index>& inliers,
                                                      float t) {
    if (in.columns) {
        const auto moments = model.inlier_moments(*in.columns, 0, in.columns->size(), t);
        if (moments.count == inliers.size()) return Plane<float>::fit_from_moments(moments, model);
    }
    return Plane<float>::fit(*in.view, inliers);
}

/// The result of `run()` (called without the GIL: a Result<Model> of the
/// points of `in`) as Python sees it. `shared` owns `in` where a plane's
/// covariance may wait until it is read.
template <class Model, class Run>
PyFitResult fit_result(const std::shared_ptr<const Input>& shared, const Input& in, const std::string& engine, const std::string& refiner,
                       const ConsensusOptions& o, const std::string& type, Run&& run) {
    Result<Model> r;
    const bool lazy_covariance = shared && shared->private_points;
    std::optional<py::object> covariance;
    Eigen::MatrixXd cov;
    bool have_cov = false;
    double ms = 0;
    {
        py::gil_scoped_release unlocked;
        const Stopwatch clock;
        r = run();
        ms = clock.elapsed_ms();
        // The covariance of the least-squares fit of the final inliers (the
        // C++ models' Fit): planes (n, d), cylinders (tilt u, v, shift u, v,
        // radius). A plane's waits until it is read where the points are a
        // private copy (below); memory the caller may overwrite is read now.
        if (r.found()) {
            if constexpr (std::is_same_v<Model, Plane<float>>) {
                if (!lazy_covariance) {
                    if (const auto f = plane_fit_of_inliers(in, *r.model, r.inliers, float(o.threshold))) {
                        cov = f->covariance;
                        have_cov = true;
                    }
                }
            } else if constexpr (std::is_same_v<Model, CylinderModel>) {
                if (const auto f = CylinderModel::fit(*in.view, r.inliers, *r.model)) {
                    cov = f->covariance;
                    have_cov = true;
                }
            }
        }
    }
    PyFitResult out;
    out.model_type = type;
    out.found = r.found();
    if constexpr (std::is_same_v<Model, Plane<float>>) out.plane = r.model;
    else if constexpr (std::is_same_v<Model, CylinderModel>) out.cylinder = r.model;
    else out.box = r.model;
    out.inliers = py::array_t<std::int64_t>(py::ssize_t(r.inliers.size()));
    std::int64_t* dst = out.inliers.mutable_data();
    if (in.map_rows)
        for (std::size_t k = 0; k < r.inliers.size(); ++k) dst[k] = in.row_of(r.inliers[k]);
    else
        std::copy(r.inliers.begin(), r.inliers.end(), dst);  // engine point i is the caller's row i
    out.stop_reason = to_string(r.stop_reason);
    out.message = r.message;
    out.iterations = r.iterations;
    out.score = r.score;
    out.sigma = r.sigma;
    out.time_ms = ms;
    out.dropped_non_finite = in.dropped;
    out.engine = engine;
    out.refiner = refiner;
    if (have_cov) out.covariance = matrix(cov);
    out.doc = io::fit_result_json(r);
    out.doc["engine"] = out.engine;
    out.doc["refiner"] = out.refiner;
    out.doc["threshold"] = o.threshold;  // as the tool's "threshold": the value the fit ran at
    out.doc["time_ms"] = ms;
    if (in.dropped) out.doc["dropped_non_finite"] = in.dropped;
    if constexpr (std::is_same_v<Model, Plane<float>>) {
        if (r.found() && lazy_covariance) {
            // Keeps the private points (and the engine's inlier list) until
            // then; runs with the GIL held, so two threads reading it compute it once.
            out.covariance_later = [shared, model = *r.model, inliers = std::move(r.inliers), t = float(o.threshold)]() -> py::object {
                const auto f = plane_fit_of_inliers(*shared, model, inliers, t);
                return f ? py::object(matrix(f->covariance)) : py::object(py::none());
            };
        }
    }
    return out;
}

/// A sample-consensus engine's fit, the constraint tree as its constraint.
template <class Model>
PyFitResult fit_model(const std::shared_ptr<const Input>& shared, const Input& in, const ConsensusEngine& e, const std::string& refiner,
                      const ConsensusOptions& o, std::uint64_t seed, const Node* root, const std::string& type) {
    return fit_result<Model>(shared, in, e.name, refiner, o, type, [&]() {
        if (root && has_consensus_leaf(*root)) return run_refined<Model>(in, e, refiner, o, seed, TreeConsensus{{}, root});
        return run_refined<Model>(in, e, refiner, o, seed, TreeHypothesis{{}, root});
    });
}

/// The points of `in` (and its normals) copied into a PointCloud (engine
/// point i stays point i); used where `in` is not a PointCloud already.
PointCloud cloud_of(const Input& in) {
    if (in.view->has_normals()) return PointCloud(PointMatrix(in.view->points()), PointMatrix(in.view->normals()));
    return PointCloud(PointMatrix(in.view->points()));
}

/// `rht` (planes) and `lsq` (planes, cylinders): the engines that draw no
/// minimal samples (consensus/whole_cloud_fit.hpp), as `shapesac fit --engine`.
template <class Model>
PyFitResult fit_whole_cloud(const Input& in, const std::string& engine, const ConsensusOptions& o, std::uint64_t seed, const Node* root,
                            const std::string& type) {
    // What refines the result, as the tool reports it: RHT's own two PCA
    // refits; the least-squares fit is the result.
    const std::string refiner = engine == "rht" ? "pca" : NoRefit::kName;
    return fit_result<Model>(nullptr, in, engine, refiner, o, type, [&]() -> Result<Model> {
        PointCloud copy;
        const PointCloud& cloud = in.cloud ? *in.cloud : (copy = cloud_of(in));
        if constexpr (std::is_same_v<Model, Plane<float>>) {
            if (engine == "lsq") return least_squares_plane_result(cloud, o.threshold);
            if (root && has_consensus_leaf(*root)) return randomized_hough_plane(cloud, o.threshold, o.max_iterations, seed, TreeConsensus{{}, root});
            return randomized_hough_plane(cloud, o.threshold, o.max_iterations, seed, TreeHypothesis{{}, root});
        } else {
            return least_squares_cylinder_result<Model>(cloud, o.threshold);
        }
    });
}

PyFitResult fit(py::handle points, const std::string& model, const std::string& engine, double threshold, double confidence,
                std::size_t max_iterations, std::uint64_t seed, std::optional<PyConstraint> constraint, unsigned threads,
                std::optional<double> time_budget_ms, py::handle normals, std::optional<std::string> refiner_name) {
    if (model != "plane" && model != "cylinder" && model != "cuboid")
        throw py::value_error("shapesac: unknown model '" + model + "' (choose plane, cylinder or cuboid)");
    // The library's default refiner unless one is named (planes only, as the tool's --refiner).
    std::string refiner = refiner_name.value_or(LeastSquares::kName);
    if (refiner != LeastSquares::kName && refiner != LocalOptimization::kName && refiner != NoRefit::kName)
        throw py::value_error("shapesac: unknown refiner '" + refiner + "' (choose least_squares, local_optimization or none)");
    if (refiner != LeastSquares::kName && model != "plane")
        throw py::value_error("shapesac: refiner='" + refiner + "' applies to planes; cylinders and cuboids are refined by least squares");
    const std::string name = detail::lower_case(engine);
    const bool whole_cloud = name == "rht" || name == "lsq";
    ConsensusEngine e{name, std::nullopt};
    if (!whole_cloud && name != MagsacEntry::kName) {
        if (!BuiltinEstimators::contains(name)) {
            std::string choices;
            for (const std::string& n : BuiltinEstimators::names()) choices += n + ", ";
            throw py::value_error("shapesac: unknown estimator '" + engine + "' (choose " + choices + "magsac, rht or lsq)");
        }
        e.builtin = estimator_from_string(name);
    }
    if (name == "rht" && model != "plane") throw py::value_error("shapesac: engine='rht' fits planes only (paper 002's plane identifier)");
    if (name == "lsq" && model == "cuboid")
        throw py::value_error("shapesac: engine='lsq' fits planes and cylinders; a cuboid needs a sample-consensus engine to tell its faces apart");
    if (name == "lsq" && constraint) throw py::value_error("shapesac: engine='lsq' fits every point and takes no constraint");
    if (refiner_name && (whole_cloud || name == MagsacEntry::kName))
        throw py::value_error("shapesac: engine='" + name + "' brings its own refinement; refiner= applies to the other engines");
    if (name == MagsacEntry::kName) refiner = SigmaConsensus::kName;  // part of MAGSAC++, as the tool reports it
    ConsensusOptions o(threshold, confidence, max_iterations);
    o.threads = threads;
    o.time_budget_ms = time_budget_ms;
    o.validate();
    if (constraint) check_applies(*constraint->node, model);
    const std::shared_ptr<const Input> holder = make_input(points, normals);
    const Input& in = *holder;
    const Node* root = constraint ? constraint->node.get() : nullptr;
    if (model == "plane" && whole_cloud) return fit_whole_cloud<Plane<float>>(in, name, o, seed, root, model);
    if (model == "plane") return fit_model<Plane<float>>(holder, in, e, refiner, o, seed, root, model);
    if (model == "cuboid") return fit_model<BoxModel>(nullptr, in, e, refiner, o, seed, root, model);
    // Cylinders need normals: estimated as `shapesac fit` does when none are given
    // (k = 16 nearest neighbours, PCA, facing the sensor at the origin). Fewer
    // than 3 points have none (NaN), and the engine says there are too few.
    if (!in.view->has_normals()) {
        Input with;
        with.keep = in.keep;
        with.rows = in.rows;
        with.dropped = in.dropped;
        with.width = in.width;
        with.height = in.height;
        with.map_rows = in.map_rows;
        // A copy keeps the map to the caller's rows (source_index) of a cloud that dropped rows.
        with.owned = in.cloud ? *in.cloud : PointCloud(PointMatrix(in.view->points()));
        spatial::KnnNormalOptions kn;
        kn.k = std::min<Index>(16, with.owned->size());
        if (kn.k >= 3) {
            py::gil_scoped_release unlocked;
            with.owned->set_normals(spatial::estimate_normals(*with.owned, kn).normals);
        } else {
            with.owned->set_normals(PointMatrix::Constant(with.owned->size(), 3, std::numeric_limits<float>::quiet_NaN()));
        }
        with.cloud = &*with.owned;
        with.view.emplace(view_over(*with.owned));
        add_columns(with);
        if (whole_cloud) return fit_whole_cloud<CylinderModel>(with, name, o, seed, root, model);
        return fit_model<CylinderModel>(nullptr, with, e, refiner, o, seed, root, model);
    }
    if (whole_cloud) return fit_whole_cloud<CylinderModel>(in, name, o, seed, root, model);
    return fit_model<CylinderModel>(nullptr, in, e, refiner, o, seed, root, model);
}

std::string fmt(double v, int decimals = 4) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(decimals);
    s << v;
    return s.str();
}
std::string fmt3(const Eigen::Vector3d& v) { return "(" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + ")"; }

std::string fit_repr(const PyFitResult& r) {
    std::string s = "FitResult(model='" + r.model_type + "', ";
    if (r.plane) s += "normal=" + fmt3(r.plane->normal().cast<double>()) + ", offset=" + fmt(r.plane->offset()) + ", ";
    if (r.cylinder) s += "axis=" + fmt3(r.cylinder->axis().cast<double>()) + ", radius=" + fmt(r.cylinder->radius()) + ", ";
    if (r.box) s += "center=" + fmt3(r.box->center().cast<double>()) + (r.box->bounded() ? ", size=" + fmt3(r.box->extents().cast<double>()) : "") + ", ";
    if (!r.found) s += "found=False, ";
    s += "inliers=" + std::to_string(r.inliers.size()) + ", iterations=" + std::to_string(r.iterations) + ", stop_reason='" + r.stop_reason + "'";
    if (!r.message.empty()) s += ", message=" + py::repr(py::str(r.message)).cast<std::string>();
    return s + ", time_ms=" + fmt(r.time_ms, 3) + ")";
}

// ---------------------------------------------------------------------------
// Pipelines: the C++ result kept, its JSON document (result_json.hpp) as
// attributes and .to_dict().

struct PyDoc {
    std::string kind;  // TablePlane, TabletopObjects, GroundNormal
    nlohmann::json doc;
    py::dict extra;    // index arrays not in the JSON (inliers, object points)
};

/// Indices into what the caller passed: a Cloud's points as they are; for an
/// array or a depth image, its rows or pixels (row * width + col).
py::array_t<std::int64_t> source_rows(const std::vector<Index>& idx, const PipelineCloud& pc) {
    py::array_t<std::int64_t> a(py::ssize_t(idx.size()));
    std::int64_t* d = a.mutable_data();
    for (std::size_t k = 0; k < idx.size(); ++k) d[k] = pc.owned ? pc.cloud->source_index(idx[k]) : std::int64_t(idx[k]);
    return a;
}

py::object doc_attr(const PyDoc& d, const std::string& name) {
    if (d.extra.contains(name)) return d.extra[py::str(name)];
    if (d.doc.is_object() && d.doc.contains(name)) return to_python(d.doc.at(name));
    throw py::attribute_error("'" + d.kind + "' has no attribute '" + name + "'");
}

/// Compact: numbers to 4 decimals, vectors inline, lists of objects by label.
std::string json_brief(const nlohmann::json& j) {
    if (j.is_number_float()) return fmt(j.get<double>());
    if (j.is_array()) {
        if (!j.empty() && j.front().is_object()) {
            std::string s = "[" + std::to_string(j.size()) + ":";
            for (const auto& e : j) s += " " + (e.contains("label") ? e["label"].get<std::string>() : std::string("{...}"));
            return s + "]";
        }
        std::string s = "[";
        for (std::size_t k = 0; k < j.size(); ++k) s += (k ? ", " : "") + json_brief(j[k]);
        return s + "]";
    }
    if (j.is_object()) {
        std::string s = "{";
        bool first = true;
        for (auto it = j.begin(); it != j.end(); ++it) {
            s += (first ? "" : ", ") + it.key() + ": " + json_brief(it.value());
            first = false;
        }
        return s + "}";
    }
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string doc_repr(const PyDoc& d) {
    std::string s = d.kind + "(";
    bool first = true;
    for (auto it = d.doc.begin(); it != d.doc.end(); ++it) {
        s += (first ? "" : ", ") + it.key() + "=" + json_brief(it.value());
        first = false;
    }
    return s + ")";
}

pipelines::TablePlaneOptions table_options(const std::string& engine, double threshold, std::uint64_t seed,
                                           const std::optional<std::vector<double>>& gravity, double pitch_min_deg, double pitch_max_deg,
                                           double height_min, double height_max) {
    pipelines::TablePlaneOptions o;
    o.estimator = estimator_from_string(engine);
    o.threshold = threshold;
    o.seed = seed;
    if (gravity) {
        if (gravity->size() != 3) throw py::value_error("shapesac: gravity must be (x, y, z)");
        o.gravity = Eigen::Vector3d((*gravity)[0], (*gravity)[1], (*gravity)[2]);
    }
    o.pitch_min_deg = pitch_min_deg;
    o.pitch_max_deg = pitch_max_deg;
    o.height_min = height_min;
    o.height_max = height_max;
    o.validate();
    return o;
}

PyDoc table_plane(py::handle cloud, std::optional<std::vector<double>> intrinsics, double depth_scale, const std::string& engine, double threshold,
                  std::uint64_t seed, std::optional<std::vector<double>> gravity, double pitch_min_deg, double pitch_max_deg, double height_min,
                  double height_max) {
    const auto o = table_options(engine, threshold, seed, gravity, pitch_min_deg, pitch_max_deg, height_min, height_max);
    PipelineCloud pc;
    pipeline_cloud(pc, cloud, intrinsics, depth_scale);
    pipelines::TablePlaneResult r;
    {
        py::gil_scoped_release unlocked;
        r = pipelines::detect_table_plane(*pc.cloud, o);
    }
    PyDoc d{"TablePlane", io::table_result_json(r), py::dict()};
    d.extra["inliers"] = source_rows(r.inliers, pc);
    return d;
}

PyDoc tabletop_objects(py::handle cloud, std::optional<std::vector<double>> intrinsics, double depth_scale, const std::string& engine,
                       double threshold, std::uint64_t seed, std::optional<std::vector<double>> gravity, double pitch_min_deg, double pitch_max_deg,
                       double height_min, double height_max, double object_height_max, double min_inlier_share) {
    pipelines::TabletopObjectsOptions o;
    o.table = table_options(engine, threshold, seed, gravity, pitch_min_deg, pitch_max_deg, height_min, height_max);
    o.seed = seed;  // one seed for the whole pipeline, as `shapesac objects --seed`
    o.object_height_max = object_height_max;
    o.min_inlier_share = min_inlier_share;
    o.validate();
    PipelineCloud pc;
    pipeline_cloud(pc, cloud, intrinsics, depth_scale);
    pipelines::TabletopObjectsResult r;
    {
        py::gil_scoped_release unlocked;
        r = pipelines::detect_tabletop_objects(*pc.cloud, o);
    }
    PyDoc d{"TabletopObjects", io::objects_result_json(r), py::dict()};
    d.extra["inliers"] = source_rows(r.table.inliers, pc);
    py::list pts;
    for (const auto& obj : r.objects) pts.append(source_rows(obj.indices, pc));
    d.extra["object_points"] = pts;
    py::list unidentified_pts;
    for (const auto& obj : r.unidentified) unidentified_pts.append(source_rows(obj.indices, pc));
    d.extra["unidentified_points"] = unidentified_pts;
    return d;
}

Eigen::Vector3d vec_arg(const std::vector<double>& v, const char* name) {
    if (v.size() != 3) throw py::value_error(std::string("shapesac: ") + name + " must be (x, y, z) (got " + std::to_string(v.size()) + " values)");
    return {v[0], v[1], v[2]};
}

PyDoc ground_normal(py::handle cloud, double sphere_radius, std::optional<std::vector<double>> prev_normal,
                    std::optional<std::vector<double>> gravity, const std::string& method, const std::string& filter, const std::string& sub_cloud,
                    double subcloud_radius, double subcloud_height, double max_inclination_deg, double threshold, std::uint64_t seed) {
    pipelines::GroundNormalOptions o;
    o.method = pipelines::from_string<pipelines::GroundMethod>(method);
    o.filter = pipelines::from_string<pipelines::GroundFilter>(filter);
    o.subcloud = pipelines::from_string<pipelines::GroundSubCloud>(sub_cloud);
    o.sphere_radius = sphere_radius;
    o.subcloud_radius = subcloud_radius;
    o.subcloud_height = subcloud_height;
    o.max_inclination_deg = max_inclination_deg;
    o.ransac_threshold = threshold;
    o.seed = seed;
    if (prev_normal) o.prev_normal = vec_arg(*prev_normal, "prev_normal");
    if (gravity) o.gravity = vec_arg(*gravity, "gravity");
    // As `shapesac ground`: without gravity the previous normal is the only
    // reference a rolling sphere's frame has (paper 002's tracker).
    o.reference = !gravity && prev_normal ? pipelines::InclinationReference::PreviousNormal : pipelines::InclinationReference::Gravity;
    o.validate();
    PipelineCloud pc;
    pipeline_cloud(pc, cloud, std::nullopt, io::depth_scale_millimetres);
    pipelines::GroundNormalResult r;
    {
        py::gil_scoped_release unlocked;
        r = pipelines::estimate_ground_normal(*pc.cloud, o);
    }
    return PyDoc{"GroundNormal", io::ground_result_json(r, o.method, io::ground_reference_name(gravity.has_value(), prev_normal.has_value())),
                 py::dict()};
}

// ---------------------------------------------------------------------------
// Readers and the simulator.

const char* format_name(io::InputFormat f) {
    switch (f) {
        case io::InputFormat::Pcd: return "pcd";
        case io::InputFormat::Ply: return "ply";
        case io::InputFormat::KittiBin: return "kitti";
        case io::InputFormat::DepthPng: return "png";
        case io::InputFormat::DepthPgm: return "pgm";
    }
    return "unknown";
}

PyCloud read_cloud(const std::string& path, std::optional<std::vector<double>> intrinsics, double depth_scale) {
    io::PinholeIntrinsics k;
    if (intrinsics) {
        if (intrinsics->size() != 4)
            throw py::value_error("shapesac: intrinsics must be (fx, fy, cx, cy) (got " + std::to_string(intrinsics->size()) + " values)");
        k = io::PinholeIntrinsics{(*intrinsics)[0], (*intrinsics)[1], (*intrinsics)[2], (*intrinsics)[3]};
    }
    std::error_code ec;
    const io::InputFormat format = io::input_format_of(path);  // unknown extension: ValueError
    if (!std::filesystem::is_regular_file(path, ec)) {
        // The C++ reader's message, as the OSError Python raises for a missing file.
        try {
            (void)io::read_input(path, k, depth_scale);
        } catch (const std::exception& e) {
            PyErr_SetObject(PyExc_FileNotFoundError, py::make_tuple(ENOENT, py::str(e.what()), py::str(path)).ptr());
            throw py::error_already_set();
        }
    }
    PyCloud c;
    {
        py::gil_scoped_release unlocked;
        io::InputFrame in = io::read_input(path, k, depth_scale);
        c.data = std::move(in.data);
        c.depth = std::move(in.depth);
    }
    c.intrinsics = k;
    c.depth_scale = depth_scale;
    c.path = path;
    c.format = format_name(format);
    return c;
}

PyCloud simulate(const std::string& kind, std::uint64_t seed, std::uint64_t index, std::uint64_t count) {
    const sim::DatasetKind k = sim::dataset_kind_from_string(kind);
    sim::DatasetSample s;
    {
        py::gil_scoped_release unlocked;
        s = sim::make_sample(k, seed, index, count);
    }
    PyCloud c;
    c.data.cloud = std::move(s.cloud);
    c.data.fields.label.resize(s.point_labels.size());
    for (std::size_t i = 0; i < s.point_labels.size(); ++i) c.data.fields.label[i] = static_cast<std::uint32_t>(s.point_labels[i]);
    c.sim_labels = std::move(s.point_labels);
    if (!s.depth_mm.empty()) c.depth = io::DepthImage{s.width, s.height, std::move(s.depth_mm)};
    if (const auto& in = s.truth.intrinsics) c.intrinsics = io::PinholeIntrinsics{(*in)(0), (*in)(1), (*in)(2), (*in)(3)};
    c.truth = sim::to_json(s.truth);
    c.path = "";
    c.format = "simulated " + std::string(sim::to_string(k));
    return c;
}

// Docstrings ----------------------------------------------------------------

constexpr const char* kFitDoc = R"doc(fit(points, model="plane", engine="msac", threshold=0.02, confidence=0.99, max_iterations=10000, seed=1, constraint=None, threads=1, time_budget_ms=None, normals=None, refiner=None) -> FitResult

Fit one plane, cylinder or cuboid by sample consensus.

points: an N x 3 array (float32 is used in place, C- or Fortran-ordered;
float64 is converted to float32 once, into x, y, z columns, the layout the
plane kernels read fastest), an H x W x 3 organized image (pixel
(r, c) is row r * W + c), or a Cloud from read() / simulate(). Rows with a
NaN or infinite coordinate are dropped and counted (result.dropped_non_finite);
result.inliers are always indices into the rows you passed.

model: "plane", "cylinder" (needs normals: given as `normals`, else estimated
from the 16 nearest neighbours as `shapesac fit` does) or "cuboid".
engine: "ransac", "msac", "mlesac", "lmeds" or "prosac" (PROSAC ranks points
by 1/range^2). The winner is refined by one least-squares refit of its
inliers, the library's default: the same array and seed give the C++
engine's result (`shapesac fit --refiner least_squares` for planes).
"magsac" (MAGSAC++: `threshold` is the largest noise sigma expected, and
result.sigma the one estimated; refined by sigma-consensus++), "rht" (planes:
paper 002's randomized Hough transform) and "lsq" (planes and cylinders: the
least-squares model of every point, no constraint) bring their own
refinement and take no `refiner`; they equal `shapesac fit --engine NAME`.
refiner (planes): None or "least_squares" (that default), "local_optimization"
(LO-RANSAC: every new best reselected and refitted, then the final refit;
the `shapesac fit` tool's default for planes) or "none" (the minimal-sample
plane as drawn). Cylinders and cuboids are always refined by least squares.
threshold: inlier distance in metres (> 0). confidence: in (0, 1).
max_iterations: the hypothesis cap. seed: the same seed gives the same result
on any machine and with any number of threads. constraint: a Constraint
(normal_within_deg(...) & plane_height_range(...) | ...). time_budget_ms:
optional deadline (stop_reason "deadline").

The GIL is released while the engine runs. Bad input (wrong dtype or shape,
an empty array, a threshold <= 0) raises ValueError with the library's message;
finding nothing is a result with found == False and a message.)doc";

constexpr const char* kReadDoc = R"doc(read(path, intrinsics=None, depth_scale=0.001) -> Cloud

Read a PCD, PLY, KITTI Velodyne .bin or 16-bit PNG/PGM depth image. Depth
images are back-projected with intrinsics (fx, fy, cx, cy; Kinect v1 defaults)
and depth_scale metres per unit (TUM PNGs: 1/5000). NaN points are dropped and
counted (Cloud.dropped_non_finite); Cloud.pixels maps an organized cloud's
points to their pixels. A missing file raises FileNotFoundError, an unknown
extension ValueError, a file that is not a cloud OSError, each with the
reader's message.)doc";

}  // namespace

PYBIND11_MODULE(shapesac, m) {
    m.doc() = "shapesac: robust geometric estimators for robotics point clouds (sample consensus with constraints, "
              "table plane, tabletop objects, ground normal) on NumPy arrays.";
    m.attr("__version__") = SHAPESAC_VERSION;

    // ParseError (a file that is not what it says) -> OSError; InvalidArgument is a
    // std::invalid_argument, which pybind11 raises as ValueError.
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const ParseError& e) {
            PyErr_SetString(PyExc_OSError, e.what());
        }
    });

    // --- Constraints --------------------------------------------------------
    py::class_<PyConstraint>(m, "Constraint",
                             "A predicate on candidate models; compose with & (all), | (any) and ~ (not). Checked at the earliest "
                             "stage that can judge it: directions and heights before scoring, inlier counts after.")
        .def("__and__", [](const PyConstraint& a, const PyConstraint& b) { return combine(Node::And, a, &b); }, py::is_operator())
        .def("__or__", [](const PyConstraint& a, const PyConstraint& b) { return combine(Node::Or, a, &b); }, py::is_operator())
        .def("__invert__", [](const PyConstraint& a) { return combine(Node::Not, a, nullptr); })
        .def("__repr__", [](const PyConstraint& c) { return c.node->text; });

    const auto vec = [](const std::vector<double>& v, const char* who) { return vec_arg(v, who); };
    m.def(
        "normal_within_deg",
        [vec](const std::vector<double>& axis, double max_deg) {
            return make_leaf(normal_within_deg(vec(axis, "axis"), max_deg),
                             "normal_within_deg((" + fmt(axis[0], 3) + ", " + fmt(axis[1], 3) + ", " + fmt(axis[2], 3) + "), " + fmt(max_deg, 2) + ")");
        },
        py::arg("axis"), py::arg("max_angle_deg"),
        "The plane's normal (a cylinder's axis, one of a cuboid's axes) within max_angle_deg of axis (degrees, 0-90).");
    m.def(
        "normal_perpendicular_deg",
        [vec](const std::vector<double>& axis, double tol) {
            return make_leaf(normal_perpendicular_deg(vec(axis, "axis"), tol),
                             "normal_perpendicular_deg((" + fmt(axis[0], 3) + ", " + fmt(axis[1], 3) + ", " + fmt(axis[2], 3) + "), " + fmt(tol, 2) + ")");
        },
        py::arg("axis"), py::arg("tolerance_deg"), "The normal (or cylinder axis) perpendicular to axis within tolerance_deg (walls: axis = gravity).");
    m.def(
        "plane_height_range",
        [vec](const std::vector<double>& axis, double lo, double hi) {
            return make_leaf(PlaneHeightRange(vec(axis, "axis"), lo, hi), "plane_height_range((" + fmt(axis[0], 3) + ", " + fmt(axis[1], 3) + ", " +
                                                                              fmt(axis[2], 3) + "), " + fmt(lo, 3) + ", " + fmt(hi, 3) + ")");
        },
        py::arg("axis"), py::arg("min_height"), py::arg("max_height"),
        "Planes only: the plane min_height..max_height metres from the origin (the sensor) along axis (e.g. gravity).");
    m.def(
        "plane_distance_range", [](double lo, double hi) { return make_leaf(PlaneDistanceRange(lo, hi), "plane_distance_range(" + fmt(lo, 3) + ", " + fmt(hi, 3) + ")"); },
        py::arg("min_distance"), py::arg("max_distance"), "Planes only: |offset|, the plane's distance from the origin, in [min, max] metres.");
    m.def(
        "radius_range", [](double lo, double hi) { return make_leaf(RadiusRange(lo, hi), "radius_range(" + fmt(lo, 3) + ", " + fmt(hi, 3) + ")"); },
        py::arg("min_radius"), py::arg("max_radius"), "Cylinders only: radius in [min, max] metres.");
    m.def(
        "min_inliers", [](std::size_t n) { return make_leaf(MinInliers(n), "min_inliers(" + std::to_string(n) + ")"); }, py::arg("count"),
        "At least count inliers (judged after scoring).");
    m.def(
        "min_inlier_share", [](double s) { return make_leaf(MinInlierShare(s), "min_inlier_share(" + fmt(s, 3) + ")"); }, py::arg("share"),
        "At least this share (0-1) of the cloud's points as inliers (judged after scoring).");

    // --- fit ----------------------------------------------------------------
    py::class_<PyFitResult>(m, "FitResult", "What fit() returns. Model parameters are NumPy arrays; inliers index the rows passed in.")
        .def_readonly("model", &PyFitResult::model_type, "'plane', 'cylinder' or 'cuboid'")
        .def_readonly("found", &PyFitResult::found)
        .def("__bool__", [](const PyFitResult& r) { return r.found; })
        .def_readonly("inliers", &PyFitResult::inliers, "int64 indices of the inlier rows, ascending")
        .def_readonly("stop_reason", &PyFitResult::stop_reason, "converged, max_iterations, deadline, too_few_points or no_valid_model")
        .def_readonly("message", &PyFitResult::message, "why nothing was found (empty when found)")
        .def_readonly("iterations", &PyFitResult::iterations)
        .def_readonly("score", &PyFitResult::score, "the scorer's cost of the final model (lower is better)")
        .def_readonly("time_ms", &PyFitResult::time_ms, "the engine alone, milliseconds")
        .def_readonly("dropped_non_finite", &PyFitResult::dropped_non_finite, "input rows dropped for a NaN or infinite coordinate")
        .def_readonly("engine", &PyFitResult::engine)
        .def_readonly("sigma", &PyFitResult::sigma, "engine='magsac': the noise sigma of the fitted surface, metres; None otherwise")
        .def_readonly("refiner", &PyFitResult::refiner)
        .def_property_readonly(
            "covariance",
            [](PyFitResult& r) {
                if (r.covariance_later) {
                    r.covariance = r.covariance_later();
                    r.covariance_later = nullptr;  // frees the input it kept
                }
                return r.covariance;
            },
            "planes: 4 x 4 of (n_x, n_y, n_z, d); cylinders: 5 x 5 of (tilt u, tilt v, shift u, shift v, radius); None for cuboids")
        .def_property_readonly("normal", [](const PyFitResult& r) -> py::object { return r.plane ? py::object(vec3(r.plane->normal().cast<double>())) : py::none(); })
        .def_property_readonly("offset", [](const PyFitResult& r) -> py::object { return r.plane ? py::object(py::float_(r.plane->offset())) : py::none(); })
        .def_property_readonly("axis", [](const PyFitResult& r) -> py::object { return r.cylinder ? py::object(vec3(r.cylinder->axis().cast<double>())) : py::none(); })
        .def_property_readonly("axis_point", [](const PyFitResult& r) -> py::object { return r.cylinder ? py::object(vec3(r.cylinder->point().cast<double>())) : py::none(); })
        .def_property_readonly("radius", [](const PyFitResult& r) -> py::object { return r.cylinder ? py::object(py::float_(r.cylinder->radius())) : py::none(); })
        .def_property_readonly("extent", [](const PyFitResult& r) -> py::object {
            if (!r.cylinder || !r.cylinder->bounded()) return py::none();
            return py::make_tuple(double(r.cylinder->extent_min()), double(r.cylinder->extent_max()));
        })
        .def_property_readonly("length", [](const PyFitResult& r) -> py::object { return r.cylinder && r.cylinder->bounded() ? py::object(py::float_(r.cylinder->length())) : py::none(); })
        .def_property_readonly("center", [](const PyFitResult& r) -> py::object { return r.box ? py::object(vec3(r.box->center().cast<double>())) : py::none(); })
        .def_property_readonly("rotation", [](const PyFitResult& r) -> py::object { return r.box ? py::object(matrix(r.box->rotation())) : py::none(); })
        .def_property_readonly("size", [](const PyFitResult& r) -> py::object { return r.box && r.box->bounded() ? py::object(vec3(r.box->extents().cast<double>())) : py::none(); })
        .def_property_readonly("faces_seen", [](const PyFitResult& r) -> py::object { return r.box ? py::object(py::int_(r.box->faces_seen())) : py::none(); })
        .def("to_dict", [](const PyFitResult& r) { return to_python(r.doc); }, "The `shapesac fit --json` document's keys (less input and total_ms).")
        .def("__repr__", &fit_repr);

    m.def("fit", &fit, kFitDoc, py::arg("points"), py::arg("model") = "plane", py::arg("engine") = "msac", py::arg("threshold") = 0.02,
          py::arg("confidence") = 0.99, py::arg("max_iterations") = std::size_t(10000), py::arg("seed") = std::uint64_t(1),
          py::arg("constraint") = py::none(), py::arg("threads") = 1u, py::arg("time_budget_ms") = py::none(), py::arg("normals") = py::none(),
          py::arg("refiner") = py::none());

    // --- pipelines ----------------------------------------------------------
    py::class_<PyDoc>(m, "PipelineResult",
                      "A pipeline's result: the keys of the `shapesac` tool's JSON as attributes and .to_dict(); inliers (and "
                      "object_points) as int64 indices into the cloud's points.")
        .def_readonly("kind", &PyDoc::kind)
        .def("to_dict", [](const PyDoc& d) { return to_python(d.doc); }, "The tool's JSON document (less input and total_ms) as a dict.")
        .def("__getattr__", &doc_attr)
        .def("__dir__", [](const PyDoc& d) {
            py::list l;
            for (auto it = d.doc.begin(); it != d.doc.end(); ++it) l.append(py::str(it.key()));
            for (auto kv : d.extra) l.append(kv.first);
            l.append(py::str("to_dict"));
            l.append(py::str("kind"));
            return l;
        })
        .def("__repr__", &doc_repr);

    m.def("table_plane", &table_plane,
          "table_plane(cloud, intrinsics=None, depth_scale=0.001, engine='msac', threshold=0.02, seed=1, gravity=None, pitch_min_deg=20, "
          "pitch_max_deg=50, height_min=0.3, height_max=1.0) -> PipelineResult\n\n"
          "Paper 000's table plane (the `shapesac table` tool): cloud is a Cloud, an H x W x 3 or N x 3 float array, or an H x W uint16 "
          "depth image (back-projected with intrinsics (fx, fy, cx, cy) and depth_scale metres per unit). Attributes: table (normal, offset, "
          "centroid, inliers; None when none), message, regions, time_ms, and inliers (indices into the cloud's points).",
          py::arg("cloud"), py::kw_only(), py::arg("intrinsics") = py::none(), py::arg("depth_scale") = io::depth_scale_millimetres,
          py::arg("engine") = "msac", py::arg("threshold") = 0.02, py::arg("seed") = std::uint64_t(1), py::arg("gravity") = py::none(),
          py::arg("pitch_min_deg") = 20.0, py::arg("pitch_max_deg") = 50.0, py::arg("height_min") = 0.3, py::arg("height_max") = 1.0);
    m.def("tabletop_objects", &tabletop_objects,
          "tabletop_objects(cloud, intrinsics=None, depth_scale=0.001, ..., object_height_max=0.30, min_inlier_share=0.80) -> PipelineResult\n\n"
          "Paper 003's cups and boxes on the table (the `shapesac objects` tool); the table flags as table_plane(). Attributes: table, objects "
          "(list of dicts: label, shape, center, radius/axis/length or size/rotation, height, support, cut_at_crop, points, inlier_share), message, "
          "regions, time_ms, inliers (the table's) and object_points (one index array per object).",
          py::arg("cloud"), py::kw_only(), py::arg("intrinsics") = py::none(), py::arg("depth_scale") = io::depth_scale_millimetres,
          py::arg("engine") = "msac", py::arg("threshold") = 0.02, py::arg("seed") = std::uint64_t(1), py::arg("gravity") = py::none(),
          py::arg("pitch_min_deg") = 20.0, py::arg("pitch_max_deg") = 50.0, py::arg("height_min") = 0.3, py::arg("height_max") = 1.0,
          py::arg("object_height_max") = 0.30, py::arg("min_inlier_share") = 0.80);
    m.def("ground_normal", &ground_normal,
          "ground_normal(cloud, sphere_radius=0.145, prev_normal=None, gravity=None, method='ransac', filter='geo', sub_cloud='geo', "
          "subcloud_radius=2.0, subcloud_height=0.2, max_inclination_deg=45, threshold=0.01, seed=1) -> PipelineResult\n\n"
          "Paper 002's ground normal of a LiDAR frame (the `shapesac ground` tool). Attributes: normal, offset, inclination_deg, reference "
          "(gravity, previous_normal or sensor_z), failed, inliers (a count), message, method, subcloud_points, time_ms.",
          py::arg("cloud"), py::kw_only(), py::arg("sphere_radius") = 0.145, py::arg("prev_normal") = py::none(), py::arg("gravity") = py::none(),
          py::arg("method") = "ransac", py::arg("filter") = "geo", py::arg("sub_cloud") = "geo", py::arg("subcloud_radius") = 2.0,
          py::arg("subcloud_height") = 0.2, py::arg("max_inclination_deg") = 45.0, py::arg("threshold") = 0.01, py::arg("seed") = std::uint64_t(1));

    // --- clouds, read, simulate ---------------------------------------------
    py::class_<PyCloud>(m, "Cloud", "A cloud read from a file or simulated; pass it to fit() and the pipelines as it is (no copy).")
        .def_property_readonly("points", [](py::object self) { return points_view(self.cast<const PyCloud&>().cloud().points(), self); },
                               "N x 3 float32 view of the valid points (Fortran order, no copy)")
        .def_property_readonly("normals", [](py::object self) -> py::object {
            const PyCloud& c = self.cast<const PyCloud&>();
            return c.cloud().has_normals() ? py::object(points_view(c.cloud().normals(), self)) : py::none();
        })
        .def_property_readonly("rgb", [](const PyCloud& c) -> py::object {
            const auto& v = c.data.fields.rgba;
            if (v.empty()) return py::none();
            py::array_t<std::uint8_t> a({py::ssize_t(v.size()), py::ssize_t(3)});
            auto m = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < v.size(); ++i) {
                m(py::ssize_t(i), 0) = io::red_of(v[i]);
                m(py::ssize_t(i), 1) = io::green_of(v[i]);
                m(py::ssize_t(i), 2) = io::blue_of(v[i]);
            }
            return std::move(a);
        }, "N x 3 uint8 colours, or None")
        .def_property_readonly("label", [](const PyCloud& c) -> py::object {
            if (!c.sim_labels.empty()) return array_of<std::int32_t>(c.sim_labels);
            return c.data.fields.label.empty() ? py::none() : py::object(array_of<std::uint32_t>(c.data.fields.label));
        }, "per-point labels (PCD `label`; simulate(): the ground-truth label), or None")
        .def_property_readonly("intensity", [](const PyCloud& c) -> py::object { return c.data.fields.intensity.empty() ? py::none() : py::object(array_of<float>(c.data.fields.intensity)); })
        .def_property_readonly("curvature", [](const PyCloud& c) -> py::object { return c.data.fields.curvature.empty() ? py::none() : py::object(array_of<float>(c.data.fields.curvature)); })
        .def_property_readonly("width", [](const PyCloud& c) { return c.cloud().width(); }, "image width for organized clouds, else 0")
        .def_property_readonly("height", [](const PyCloud& c) { return c.cloud().height(); }, "image height for organized clouds, else 0")
        .def_property_readonly("pixels", [](const PyCloud& c) -> py::object {
            if (!c.cloud().is_organized()) return py::none();
            py::array_t<std::int64_t> a(py::ssize_t(c.cloud().size()));
            std::int64_t* d = a.mutable_data();
            for (Index i = 0; i < c.cloud().size(); ++i) d[i] = c.cloud().source_index(i);
            return std::move(a);
        }, "organized clouds: the pixel (row * width + col) of each point; else None")
        .def_property_readonly("depth", [](const PyCloud& c) -> py::object {
            if (!c.depth) return py::none();
            py::array_t<std::uint16_t> a({py::ssize_t(c.depth->height), py::ssize_t(c.depth->width)});
            std::copy(c.depth->pixels.begin(), c.depth->pixels.end(), a.mutable_data());
            return std::move(a);
        }, "depth images: the H x W uint16 image; else None")
        .def_property_readonly("intrinsics", [](const PyCloud& c) { return py::make_tuple(c.intrinsics.fx, c.intrinsics.fy, c.intrinsics.cx, c.intrinsics.cy); })
        .def_readonly("depth_scale", &PyCloud::depth_scale)
        .def_readonly("path", &PyCloud::path)
        .def_readonly("format", &PyCloud::format)
        .def_property_readonly("dropped_non_finite", [](const PyCloud& c) { return c.cloud().dropped_non_finite(); })
        .def_property_readonly("truth", [](const PyCloud& c) -> py::object { return c.truth ? to_python(*c.truth) : py::none(); },
                               "simulate(): the ground truth (the dataset's JSON) as a dict; else None")
        .def("__len__", [](const PyCloud& c) { return std::size_t(c.cloud().size()); })
        .def("__repr__", [](const PyCloud& c) {
            std::string s = "Cloud(" + std::to_string(c.cloud().size()) + " points";
            if (c.cloud().is_organized()) s += ", organized " + std::to_string(c.cloud().width()) + " x " + std::to_string(c.cloud().height());
            if (c.cloud().dropped_non_finite()) s += ", " + std::to_string(c.cloud().dropped_non_finite()) + " non-finite dropped";
            if (c.cloud().has_normals()) s += ", normals";
            if (!c.data.fields.rgba.empty()) s += ", rgb";
            if (!c.data.fields.label.empty()) s += ", label";
            s += ", " + c.format + (c.path.empty() ? "" : " '" + c.path + "'");
            return s + ")";
        });

    m.def("read", &read_cloud, kReadDoc, py::arg("path"), py::kw_only(), py::arg("intrinsics") = py::none(),
          py::arg("depth_scale") = io::depth_scale_millimetres);
    m.def("simulate", &simulate,
          "simulate(kind='tabletop', seed=1, index=0, count=1) -> Cloud\n\n"
          "Scene `index` of the simulated dataset (kind, count, seed), exactly as `shapesac simulate` writes it: kind 'tabletop' (Kinect v1, "
          "640 x 480), 'tabletop_tof' (SR-3000) or 'lidar' (Hesai XT32 in a rolling sphere). The Cloud is organized; .depth holds the camera's "
          "depth image (millimetres), .label the ground-truth labels, .truth the ground-truth dict, .intrinsics the camera.",
          py::kw_only(), py::arg("kind") = "tabletop", py::arg("seed") = std::uint64_t(1), py::arg("index") = std::uint64_t(0),
          py::arg("count") = std::uint64_t(1));
}
