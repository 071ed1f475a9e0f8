// shapesac/sim/primitive.hpp — the analytic shapes a simulated scene is made of.
//
// Three shapes cover the papers' scenes: planes (unbounded, or bounded
// rectangles: floors, walls, ramps), boxes (table tops, chairs, boxes on the
// table, hands) and cylinders (cups of paper 003, table legs, the tunnel of
// paper 002 experiment H, a hill as a huge lying cylinder). Every shape is
// defined in its local frame and placed by `pose` (world_from_local), so the
// ray intersection is exact and closed form: no meshes, no tolerance.
#pragma once

#include <shapesac/core/error.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace shapesac::sim {

/// What a primitive is in the scene; labels map to these through the ids.
/// `hand` and `shell` are the spurious returns of paper 002 (Fig. 2).
enum class ObjectClass : std::uint8_t {
    Floor,
    Wall,
    Ceiling,
    Table,
    Chair,
    Cup,
    Box,
    Hand,
    Shell,
    Other,
    // The earlier spellings, kept for existing code (the strings of to_string are unchanged).
    floor [[deprecated("use ObjectClass::Floor")]] = Floor,
    wall [[deprecated("use ObjectClass::Wall")]] = Wall,
    ceiling [[deprecated("use ObjectClass::Ceiling")]] = Ceiling,
    table [[deprecated("use ObjectClass::Table")]] = Table,
    chair [[deprecated("use ObjectClass::Chair")]] = Chair,
    cup [[deprecated("use ObjectClass::Cup")]] = Cup,
    box [[deprecated("use ObjectClass::Box")]] = Box,
    hand [[deprecated("use ObjectClass::Hand")]] = Hand,
    shell [[deprecated("use ObjectClass::Shell")]] = Shell,
    other [[deprecated("use ObjectClass::Other")]] = Other
};

inline const char* to_string(ObjectClass c) noexcept {
    switch (c) {
        case ObjectClass::Floor: return "floor";
        case ObjectClass::Wall: return "wall";
        case ObjectClass::Ceiling: return "ceiling";
        case ObjectClass::Table: return "table";
        case ObjectClass::Chair: return "chair";
        case ObjectClass::Cup: return "cup";
        case ObjectClass::Box: return "box";
        case ObjectClass::Hand: return "hand";
        case ObjectClass::Shell: return "shell";
        case ObjectClass::Other: return "other";
    }
    return "other";
}

/// Inverse of to_string; throws InvalidArgument naming the unknown class.
inline ObjectClass object_class_from_string(const std::string& name) {
    for (int c = 0; c <= int(ObjectClass::Other); ++c)
        if (name == to_string(ObjectClass(c))) return ObjectClass(c);
    shapesac::detail::throw_invalid("unknown object class '" + name + "'");
}

enum class Shape : std::uint8_t {
    Plane,
    Box,
    Cylinder,
    Sphere,
    Cone,
    // The earlier spellings, kept for existing code.
    plane [[deprecated("use Shape::Plane")]] = Plane,
    box [[deprecated("use Shape::Box")]] = Box,
    cylinder [[deprecated("use Shape::Cylinder")]] = Cylinder,
    sphere [[deprecated("use Shape::Sphere")]] = Sphere
};

/// Label of a pixel or point that saw nothing of the scene.
constexpr std::int32_t kNoLabel = -1;
/// Label of a LiDAR return from the rolling sphere's shell (no scene primitive; see lidar.hpp).
constexpr std::int32_t kShellLabel = -2;

/// One analytic shape with a pose. Local frames:
///  - plane: the local z axis is the normal, the surface is z = 0; a bounded
///    plane is the rectangle |x| <= half_extents.x, |y| <= half_extents.y
///    (infinite half extents = unbounded);
///  - box: |x|, |y|, |z| <= half_extents;
///  - cylinder: axis = local z, |z| <= half_extents.z, radius half_extents.x;
///  - sphere: |p| = half_extents.x (a ball, or one lobe of an irregular blob);
///  - cone: apex at the local origin, axis = local z into the cone, the
///    surface rho = z tan(half-angle) for cone_near <= z <= half_extents.z,
///    base radius half_extents.x (= half_extents.y: the bounding box);
///    `capped` closes a cylinder with two discs (a cup; uncapped it is a tube,
///    a tunnel) and a cone with its base disc.
struct Primitive {
    Shape shape = Shape::Plane;
    std::int32_t id = kNoLabel;  // set by Scene::add (the index in the scene)
    ObjectClass object_class = ObjectClass::Other;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world_from_local
    Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    bool capped = true;
    double cone_near = 0.0;  ///< a cone's cut below the apex, along its axis (0: pointed)

    /// Unbounded plane n . p + d = 0 (n need not be unit; it is normalised).
    static Primitive plane(const Eigen::Vector3d& normal, double offset, ObjectClass c) {
        const double len = normal.norm();
        if (!(len > 0.0) || !std::isfinite(len) || !std::isfinite(offset))
            shapesac::detail::throw_invalid("plane needs a finite non-zero normal and a finite offset");
        const Eigen::Vector3d n = normal / len;
        Primitive p;
        p.shape = Shape::Plane;
        p.object_class = c;
        p.pose = frame_with_z(n, -(offset / len) * n);
        return p;
    }

    /// Rectangle width x depth (along the pose's local x and y) centred at pose.translation(); normal = local z.
    static Primitive rectangle(const Eigen::Isometry3d& pose, double width, double depth, ObjectClass c) {
        require_positive(width, "rectangle width");
        require_positive(depth, "rectangle depth");
        Primitive p;
        p.shape = Shape::Plane;
        p.object_class = c;
        p.pose = pose;
        p.half_extents = Eigen::Vector3d(width / 2, depth / 2, 0.0);
        return p;
    }

    /// Box of full extents `size` centred at pose.translation().
    static Primitive box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, ObjectClass c) {
        require_positive(size.x(), "box size x");
        require_positive(size.y(), "box size y");
        require_positive(size.z(), "box size z");
        Primitive p;
        p.shape = Shape::Box;
        p.object_class = c;
        p.pose = pose;
        p.half_extents = size / 2;
        return p;
    }

    /// Cylinder of `radius` and `height` centred at pose.translation(), axis = pose's local z.
    static Primitive cylinder(const Eigen::Isometry3d& pose, double radius, double height, ObjectClass c, bool capped = true) {
        require_positive(radius, "cylinder radius");
        require_positive(height, "cylinder height");
        Primitive p;
        p.shape = Shape::Cylinder;
        p.object_class = c;
        p.pose = pose;
        p.half_extents = Eigen::Vector3d(radius, radius, height / 2);
        p.capped = capped;
        return p;
    }

    /// Sphere of `radius` centred at `centre` (a ball; overlapping spheres make an irregular blob).
    static Primitive sphere(const Eigen::Vector3d& centre, double radius, ObjectClass c) {
        require_positive(radius, "sphere radius");
        Primitive p;
        p.shape = Shape::Sphere;
        p.object_class = c;
        p.pose = Eigen::Isometry3d::Identity();
        p.pose.translation() = centre;
        p.half_extents = Eigen::Vector3d::Constant(radius);
        return p;
    }

    /// Cone with its apex at `apex` opening along `axis` (unit) with
    /// `half_angle` radians, its surface from `near` to `far` metres along
    /// the axis (a traffic cone: apex up, cut a few centimetres below it).
    static Primitive cone(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double half_angle, double near, double far, ObjectClass c,
                          bool capped = false) {
        require_positive(half_angle, "cone half-angle");
        require_positive(far, "cone far extent");
        if (!(half_angle < 1.5) || !(near >= 0.0) || !(near < far)) shapesac::detail::require(false, "cone extents", "0 <= near < far, half-angle < 1.5 rad", near);
        Primitive p;
        p.shape = Shape::Cone;
        p.object_class = c;
        p.pose = frame_with_z(axis.normalized(), apex);
        p.half_extents = Eigen::Vector3d(far * std::tan(half_angle), far * std::tan(half_angle), far);
        p.cone_near = near;
        p.capped = capped;
        return p;
    }
    /// A cone's half-angle (radians).
    double half_angle() const noexcept { return std::atan2(half_extents.x(), half_extents.z()); }

    bool bounded() const noexcept {
        return shape != Shape::Plane || (std::isfinite(half_extents.x()) && std::isfinite(half_extents.y()));
    }
    double radius() const noexcept { return half_extents.x(); }
    double height() const noexcept { return 2 * half_extents.z(); }
    Eigen::Vector3d centre() const { return pose.translation(); }
    Eigen::Vector3d axis() const { return pose.linear().col(2); }

    /// Distance of a world point to the primitive's surface (what a rendered
    /// point labelled with this primitive must be close to).
    double surface_distance(const Eigen::Vector3d& world_point) const {
        const Eigen::Vector3d q = pose.inverse(Eigen::Isometry) * world_point;
        const Eigen::Vector3d& h = half_extents;
        switch (shape) {
            case Shape::Plane: {
                const double ex = std::max(std::abs(q.x()) - h.x(), 0.0);
                const double ey = std::max(std::abs(q.y()) - h.y(), 0.0);
                return std::sqrt(q.z() * q.z() + (std::isfinite(ex) ? ex * ex : 0.0) + (std::isfinite(ey) ? ey * ey : 0.0));
            }
            case Shape::Box: {
                const Eigen::Vector3d a = q.cwiseAbs() - h;
                const Eigen::Vector3d outside = a.cwiseMax(0.0);
                const double inside = std::min(a.maxCoeff(), 0.0);
                return std::abs(outside.norm() + inside);
            }
            case Shape::Cylinder: {
                const double rho = std::hypot(q.x(), q.y());
                const double dr = rho - h.x();                    // > 0 outside the tube
                const double dz = std::abs(q.z()) - h.z();        // > 0 beyond a cap plane
                const double lateral = std::hypot(dr, std::max(dz, 0.0));
                if (!capped) return lateral;
                const double cap = std::hypot(std::max(rho - h.x(), 0.0), dz);
                return std::min(lateral, cap);
            }
            case Shape::Sphere: return std::abs(q.norm() - h.x());
            case Shape::Cone: {
                // In the half-plane (rho, z): the lateral segment, and the base disc if capped.
                const double rho = std::hypot(q.x(), q.y()), k = h.x() / h.z();
                const Eigen::Vector2d a(cone_near * k, cone_near), b(h.x(), h.z()), x(rho, q.z());
                const double t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
                const double lateral = (x - (a + t * (b - a))).norm();
                if (!capped) return lateral;
                return std::min(lateral, std::hypot(std::max(rho - h.x(), 0.0), q.z() - h.z()));
            }
        }
        return std::numeric_limits<double>::infinity();
    }

    /// Outward unit normal at a surface point given in the local frame.
    Eigen::Vector3d local_normal(const Eigen::Vector3d& q) const {
        const Eigen::Vector3d& h = half_extents;
        switch (shape) {
            case Shape::Plane: return Eigen::Vector3d::UnitZ();
            case Shape::Box: {
                const Eigen::Vector3d r = q.cwiseAbs().cwiseQuotient(h);
                Eigen::Index axis = 0;
                r.maxCoeff(&axis);
                Eigen::Vector3d n = Eigen::Vector3d::Zero();
                n[axis] = q[axis] >= 0 ? 1.0 : -1.0;
                return n;
            }
            case Shape::Cylinder: {
                const double rho = std::hypot(q.x(), q.y());
                if (capped && std::abs(std::abs(q.z()) - h.z()) < std::abs(rho - h.x()))
                    return Eigen::Vector3d(0, 0, q.z() >= 0 ? 1.0 : -1.0);
                if (rho <= 0) return Eigen::Vector3d::UnitX();
                return Eigen::Vector3d(q.x() / rho, q.y() / rho, 0.0);
            }
            case Shape::Sphere: return q.norm() > 0 ? Eigen::Vector3d(q.normalized()) : Eigen::Vector3d::UnitZ();
            case Shape::Cone: {
                const double rho = std::hypot(q.x(), q.y()), alpha = half_angle();
                const double lateral = std::abs(rho * std::cos(alpha) - q.z() * std::sin(alpha));
                if (capped && std::abs(q.z() - h.z()) < lateral) return Eigen::Vector3d::UnitZ();
                if (rho <= 0) return Eigen::Vector3d(std::cos(alpha), 0.0, -std::sin(alpha));
                return Eigen::Vector3d(std::cos(alpha) * q.x() / rho, std::cos(alpha) * q.y() / rho, -std::sin(alpha));
            }
        }
        return Eigen::Vector3d::UnitZ();
    }

    /// A right-handed frame whose z axis is `z` (unit), placed at `origin`.
    static Eigen::Isometry3d frame_with_z(const Eigen::Vector3d& z, const Eigen::Vector3d& origin) {
        const Eigen::Vector3d helper = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
        const Eigen::Vector3d x = helper.cross(z).normalized();
        const Eigen::Vector3d y = z.cross(x);
        Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
        t.linear().col(0) = x;
        t.linear().col(1) = y;
        t.linear().col(2) = z;
        t.translation() = origin;
        return t;
    }

private:
    static void require_positive(double v, const char* name) {
        if (!(v > 0.0) || !std::isfinite(v)) shapesac::detail::require(false, name, "finite and > 0", v);
    }
};

namespace detail {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

inline double intersect_plane(const Eigen::Vector3d& h, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min) noexcept {
    if (d.z() == 0.0) return kInf;
    const double t = -o.z() / d.z();
    if (!(t > t_min)) return kInf;
    if (std::abs(o.x() + t * d.x()) > h.x() || std::abs(o.y() + t * d.y()) > h.y()) return kInf;
    return t;
}

/// Slab method (Kay & Kajiya 1986).
inline double intersect_box(const Eigen::Vector3d& h, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min) noexcept {
    double t_near = -kInf, t_far = kInf;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (std::abs(o[a]) > h[a]) return kInf;
            continue;
        }
        const double inv = 1.0 / d[a];
        double t0 = (-h[a] - o[a]) * inv, t1 = (h[a] - o[a]) * inv;
        if (t0 > t1) std::swap(t0, t1);
        t_near = std::max(t_near, t0);
        t_far = std::min(t_far, t1);
    }
    if (t_near > t_far) return kInf;
    if (t_near > t_min) return t_near;
    if (t_far > t_min) return t_far;  // origin inside the box
    return kInf;
}

inline double intersect_cylinder(const Eigen::Vector3d& h, bool capped, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                 double t_min) noexcept {
    double best = kInf;
    const double a = d.x() * d.x() + d.y() * d.y();
    if (a > 0.0) {
        const double b = o.x() * d.x() + o.y() * d.y();
        const double c = o.x() * o.x() + o.y() * o.y() - h.x() * h.x();
        const double disc = b * b - a * c;
        if (disc >= 0.0) {
            const double s = std::sqrt(disc);
            // Numerically stable roots (no cancellation).
            const double q = b >= 0 ? -(b + s) : -(b - s);
            double r0 = q / a, r1 = q != 0.0 ? c / q : r0;
            if (r0 > r1) std::swap(r0, r1);
            if (r0 > t_min && std::abs(o.z() + r0 * d.z()) <= h.z()) best = r0;
            else if (r1 > t_min && std::abs(o.z() + r1 * d.z()) <= h.z()) best = r1;
        }
    }
    if (capped && d.z() != 0.0) {
        for (const double zc : {-h.z(), h.z()}) {
            const double t = (zc - o.z()) / d.z();
            if (t > t_min && t < best) {
                const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
                if (x * x + y * y <= h.x() * h.x()) best = t;
            }
        }
    }
    return best;
}

inline double intersect_sphere(const Eigen::Vector3d& h, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min) noexcept {
    const double a = d.squaredNorm(), b = o.dot(d), c = o.squaredNorm() - h.x() * h.x();
    const double disc = b * b - a * c;
    if (!(a > 0.0) || disc < 0.0) return kInf;
    const double s = std::sqrt(disc);
    const double q = b >= 0 ? -(b + s) : -(b - s);  // numerically stable roots
    double r0 = q / a, r1 = q != 0.0 ? c / q : r0;
    if (r0 > r1) std::swap(r0, r1);
    if (r0 > t_min) return r0;
    if (r1 > t_min) return r1;
    return kInf;
}

/// The cone x^2 + y^2 = k^2 z^2 (k = h.x / h.z) for near <= z <= h.z, and
/// its base disc when capped.
inline double intersect_cone(const Eigen::Vector3d& h, double near, bool capped, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                             double t_min) noexcept {
    const double k2 = (h.x() / h.z()) * (h.x() / h.z());
    const double a = d.x() * d.x() + d.y() * d.y() - k2 * d.z() * d.z();
    const double b = o.x() * d.x() + o.y() * d.y() - k2 * o.z() * d.z();
    const double c = o.x() * o.x() + o.y() * o.y() - k2 * o.z() * o.z();
    double best = kInf;
    const auto consider = [&](double t) {
        const double z = o.z() + t * d.z();
        if (t > t_min && t < best && z >= near && z <= h.z()) best = t;
    };
    if (std::abs(a) > 1e-12 * (d.squaredNorm() + 1.0)) {
        const double disc = b * b - a * c;
        if (disc >= 0.0) {
            const double s = std::sqrt(disc);
            const double q = b >= 0 ? -(b + s) : -(b - s);  // numerically stable roots
            consider(q / a);
            if (q != 0.0) consider(c / q);
        }
    } else if (b != 0.0) {
        consider(-c / (2.0 * b));  // a ray parallel to a generator: one root
    }
    if (capped && d.z() != 0.0) {
        const double t = (h.z() - o.z()) / d.z();
        const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
        if (t > t_min && t < best && x * x + y * y <= h.x() * h.x()) best = t;
    }
    return best;
}

/// Smallest ray parameter t > t_min where origin + t * dir (both in the
/// primitive's local frame) meets its surface, or +inf. `dir` need not be unit;
/// t is then in units of |dir| (a pinhole ray with dir.z = 1 gives t = depth).
inline double intersect_local(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min) noexcept {
    switch (p.shape) {
        case Shape::Plane: return intersect_plane(p.half_extents, o, d, t_min);
        case Shape::Box: return intersect_box(p.half_extents, o, d, t_min);
        case Shape::Cylinder: return intersect_cylinder(p.half_extents, p.capped, o, d, t_min);
        case Shape::Sphere: return intersect_sphere(p.half_extents, o, d, t_min);
        case Shape::Cone: return intersect_cone(p.half_extents, p.cone_near, p.capped, o, d, t_min);
    }
    return kInf;
}

}  // namespace detail
}  // namespace shapesac::sim
