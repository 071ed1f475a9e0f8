// shapesac/sim/lidar_scene.hpp — paper 002's environments A - H and a rolling sphere in them.
//
// Paper 002 Sec. V: A hallway (ground as dominant as the walls), B hall (ground
// dominant), C wall (a wall dominates), D / E ramp at slow / fast speed (a base
// floor and a narrow ramp between dominant walls), F / G outside hill moving
// up / down (no walls, continuously changing inclination), H tunnel (no planar
// ground, a narrow cylindrical tunnel). Slow is about 2 rad/s, fast about
// 5 rad/s; the LiDAR runs at 20 Hz.
//
// The sphere (radius r_s = 0.145 m, paper 002 Table I) rolls without slipping:
// the centre stays r_s away from the ground along the contact normal n, and
// the orientation turns by |dc| / r_s about n x dc per step (v = w x r_s n).
// The LiDAR sits at the sphere's centre, so the ground plane in the sensor
// frame is n_s . p + r_s = 0 with n_s = R^T n (paper 002 Eq. 1: p_q = r_s n
// with their n pointing down). The start orientation is uniformly random.
// The hill (F, G) is a lying cylinder of radius 12 - 25 m: its inclination
// changes continuously and the ground normal at the contact is radial.
#pragma once

#include <shapesac/core/random.hpp>
#include <shapesac/sim/ground_truth.hpp>
#include <shapesac/sim/scene.hpp>

#include <functional>
#include <string>
#include <vector>

namespace shapesac::sim {

enum class LidarEnvironment : std::uint8_t {
    Hallway,
    Hall,
    Wall,
    RampSlow,
    RampFast,
    HillUp,
    HillDown,
    Tunnel,
    // The earlier spellings, kept for existing code (the strings of to_string are unchanged).
    hallway [[deprecated("use LidarEnvironment::Hallway")]] = Hallway,
    hall [[deprecated("use LidarEnvironment::Hall")]] = Hall,
    wall [[deprecated("use LidarEnvironment::Wall")]] = Wall,
    ramp_slow [[deprecated("use LidarEnvironment::RampSlow")]] = RampSlow,
    ramp_fast [[deprecated("use LidarEnvironment::RampFast")]] = RampFast,
    hill_up [[deprecated("use LidarEnvironment::HillUp")]] = HillUp,
    hill_down [[deprecated("use LidarEnvironment::HillDown")]] = HillDown,
    tunnel [[deprecated("use LidarEnvironment::Tunnel")]] = Tunnel
};

constexpr int kLidarEnvironmentCount = 8;

/// "A_hallway" ... "H_tunnel" (paper 002's experiment letter and a name).
inline const char* to_string(LidarEnvironment e) noexcept {
    switch (e) {
        case LidarEnvironment::Hallway: return "A_hallway";
        case LidarEnvironment::Hall: return "B_hall";
        case LidarEnvironment::Wall: return "C_wall";
        case LidarEnvironment::RampSlow: return "D_ramp_slow";
        case LidarEnvironment::RampFast: return "E_ramp_fast";
        case LidarEnvironment::HillUp: return "F_hill_up";
        case LidarEnvironment::HillDown: return "G_hill_down";
        case LidarEnvironment::Tunnel: return "H_tunnel";
    }
    return "A_hallway";
}

/// Accepts "A".."H", the full name ("C_wall") or the name without the letter ("wall").
inline LidarEnvironment lidar_environment_from_string(const std::string& s) {
    for (int k = 0; k < kLidarEnvironmentCount; ++k) {
        const std::string full = to_string(LidarEnvironment(k));
        if (s == full || s == full.substr(0, 1) || s == full.substr(2)) return LidarEnvironment(k);
    }
    shapesac::detail::throw_invalid("unknown LiDAR environment '" + s + "' (expected A..H or e.g. C_wall)");
}

struct LidarSequenceParams {
    int frames = 100;
    double rate_hz = 20.0;       // Hesai XT32 (paper 002 Sec. III)
    double angular_speed = 0.0;  // rad/s; 0 = the experiment's (2 slow, 5 for E)
    bool hands = true;           // the operator's hands (paper 002 Fig. 2)
    double sphere_radius = 0.145;

    void validate() const {
        shapesac::detail::require(frames >= 1 && frames <= 1000000, "frames", "in [1, 1e6]", frames);
        shapesac::detail::require(rate_hz > 0 && std::isfinite(rate_hz), "rate_hz", "finite and > 0", rate_hz);
        shapesac::detail::require(angular_speed >= 0 && angular_speed < 1000, "angular_speed", "in [0, 1000) rad/s", angular_speed);
        shapesac::detail::require(sphere_radius > 0 && sphere_radius < 10, "sphere_radius", "in (0, 10) m", sphere_radius);
    }
};

struct LidarFrameState {
    Eigen::Isometry3d world_from_sensor = Eigen::Isometry3d::Identity();
    Eigen::Vector3d ground_normal_world = Eigen::Vector3d::UnitZ();  // at the contact point, pointing up
    Eigen::Vector3d contact_world = Eigen::Vector3d::Zero();
    Eigen::Vector3d heading_world = Eigen::Vector3d::UnitX();        // direction of motion of the centre
};

struct LidarSequence {
    LidarEnvironment environment = LidarEnvironment::Hallway;
    Scene environment_scene;  // static geometry
    std::vector<LidarFrameState> frames;
    double angular_speed = 0.0;
    double sphere_radius = 0.145;
    bool hands = true;

    /// The environment plus the operator's hands for this frame (behind and
    /// above the sphere, 0.23 - 0.32 m from its centre: inside paper 002's r_fil = 0.35 m).
    Scene scene_at(std::size_t frame) const {
        const LidarFrameState& f = frames.at(frame);
        Scene s = environment_scene;
        if (!hands) return s;
        const Eigen::Vector3d c = f.world_from_sensor.translation();
        const Eigen::Vector3d up = f.ground_normal_world;
        const Eigen::Vector3d back = (-f.heading_world + (f.heading_world.dot(up)) * up).normalized();
        const Eigen::Vector3d side = up.cross(back).normalized();
        const double a = 35.0 * detail::kPi / 180.0;
        const Eigen::Vector3d out = (std::cos(a) * back + std::sin(a) * up).normalized();
        for (const double sgn : {-1.0, 1.0}) {
            Eigen::Isometry3d pose = Primitive::frame_with_z(out, c + (sphere_radius + 0.085) * out + sgn * 0.12 * side);
            s.add(Primitive::box(pose, {0.09, 0.08, 0.025}, ObjectClass::Hand));
        }
        return s;
    }

    GroundTruth ground_truth(std::size_t frame, const std::vector<std::int32_t>& point_labels = {}) const {
        const LidarFrameState& f = frames.at(frame);
        GroundTruth gt;
        gt.kind = "lidar";
        gt.sensor = "hesai_xt32";
        gt.environment = to_string(environment);
        gt.frame = frame;
        gt.angular_speed = angular_speed;
        const Scene s = scene_at(frame);
        fill_common_truth(s, f.world_from_sensor, point_labels, gt);
        gt.labels.push_back({kShellLabel, ObjectClass::Shell, Shape::Plane});
        gt.ground_normal = (f.world_from_sensor.linear().transpose() * f.ground_normal_world).normalized();
        PlaneTruth g = plane_in_sensor(f.ground_normal_world, f.contact_world, f.world_from_sensor);
        g.object_class = ObjectClass::Floor;
        g.bounded = false;
        for (const PlaneTruth& p : gt.planes)  // the primitive the sphere stands on, if planar
            if (p.normal.dot(g.normal) > 1 - 1e-9 && std::abs(p.offset - g.offset) < 1e-6) g.id = p.id;
        gt.ground_plane = g;
        return gt;
    }
};

namespace detail {

inline Eigen::Matrix3d random_rotation(Random& rng) {
    // One draw per statement: the order in which a call's arguments are
    // evaluated is unspecified (g++ goes right to left, clang++ left to
    // right), and a seed must give the same frames whatever the compiler.
    const double z = rng.normal(), y = rng.normal(), x = rng.normal(), w = rng.normal();
    Eigen::Quaterniond q(w, x, y, z);
    if (q.norm() < 1e-9) q = Eigen::Quaterniond::Identity();
    return q.normalized().toRotationMatrix();
}

inline Eigen::Isometry3d pose_at(const Eigen::Vector3d& centre, const Eigen::Matrix3d& rot) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = rot;
    p.translation() = centre;
    return p;
}

inline Eigen::Isometry3d wall_pose(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, const Eigen::Vector3d& along) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear().col(0) = along.normalized();
    p.linear().col(2) = normal.normalized();
    p.linear().col(1) = p.linear().col(2).cross(p.linear().col(0));
    p.translation() = centre;
    return p;
}

}  // namespace detail

namespace detail {

/// Where the sphere rolls in an environment: its centre c(u) and the ground
/// normal n(u) at the contact along a path parameter u, the start u0 and du
/// per frame.
struct LidarPath {
    std::function<void(double, Eigen::Vector3d&, Eigen::Vector3d&)> at;
    double u0 = 0.0;
    double du = 0.0;
};

/// A level straight run: the sphere's centre at start + u t over flat ground.
inline LidarPath level_run(const Eigen::Vector3d& start, const Eigen::Vector3d& t, double step) {
    LidarPath path;
    path.at = [=](double u, Eigen::Vector3d& c, Eigen::Vector3d& n) {
        c = start + u * t;
        n = Eigen::Vector3d::UnitZ();
    };
    path.du = step;
    return path;
}

/// A: a hallway 1.8 - 2.6 m wide, walls and ceiling; a straight run along it.
inline LidarPath hallway_environment(Scene& sc, Random& rng, double r, double step) {
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
    const double w = rng.uniform(1.8, 2.6), h = rng.uniform(2.6, 3.2);
    sc.add(Primitive::plane(Z, 0.0, ObjectClass::Floor));
    for (const double sgn : {-1.0, 1.0})
        sc.add(Primitive::rectangle(wall_pose({0, sgn * w / 2, h / 2}, -sgn * Y, X), 60.0, h, ObjectClass::Wall));
    for (const double sgn : {-1.0, 1.0})
        sc.add(Primitive::rectangle(wall_pose({sgn * 30, 0, h / 2}, -sgn * X, Y), w, h, ObjectClass::Wall));
    sc.add(Primitive::rectangle(wall_pose({0, 0, h}, -Z, X), 60.0, w, ObjectClass::Ceiling));
    const double y0 = rng.uniform(-0.2, 0.2) * w, x0 = rng.uniform(-3.0, 3.0);
    const double jitter = rng.uniform(-0.05, 0.05);  // before the next draw: the operands of + are unsequenced
    const double hd = jitter + (rng.uniform01() < 0.5 ? 0.0 : kPi);
    const Eigen::Vector3d t(std::cos(hd), std::sin(hd), 0.0);
    return level_run(Eigen::Vector3d(x0, y0, r), t, step);
}

/// B: a hall 15 - 25 m by 10 - 20 m (the ground dominates); a run in any direction.
inline LidarPath hall_environment(Scene& sc, Random& rng, double r, double step) {
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
    const double lx = rng.uniform(15, 25), ly = rng.uniform(10, 20), h = rng.uniform(5, 8);
    sc.add(Primitive::plane(Z, 0.0, ObjectClass::Floor));
    for (const double sgn : {-1.0, 1.0}) {
        sc.add(Primitive::rectangle(wall_pose({0, sgn * ly / 2, h / 2}, -sgn * Y, X), lx, h, ObjectClass::Wall));
        sc.add(Primitive::rectangle(wall_pose({sgn * lx / 2, 0, h / 2}, -sgn * X, Y), ly, h, ObjectClass::Wall));
    }
    sc.add(Primitive::rectangle(wall_pose({0, 0, h}, -Z, X), lx, ly, ObjectClass::Ceiling));
    const double x0 = rng.uniform(-0.2, 0.2) * lx, y0 = rng.uniform(-0.2, 0.2) * ly, hd = rng.uniform(-kPi, kPi);
    const Eigen::Vector3d t(std::cos(hd), std::sin(hd), 0.0);
    return level_run(Eigen::Vector3d(x0, y0, r), t, step);
}

/// C: a wall 0.25 - 0.5 m from the centre (it fills half the view); a run along it.
inline LidarPath wall_environment(Scene& sc, Random& rng, double r, double step) {
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
    const double d = rng.uniform(0.25, 0.5);
    sc.add(Primitive::plane(Z, 0.0, ObjectClass::Floor));
    sc.add(Primitive::rectangle(wall_pose({0, d, 2.5}, -Y, X), 60.0, 5.0, ObjectClass::Wall));
    const double x0 = rng.uniform(-3.0, 3.0);
    return level_run(Eigen::Vector3d(x0, 0.0, r), Eigen::Vector3d::UnitX(), step);
}

/// D, E: a base floor, a narrow ramp of 5 - 10 degrees between dominant
/// walls and a landing; a run up the ramp.
inline LidarPath ramp_environment(Scene& sc, Random& rng, double r, double step) {
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
    const double beta = rng.uniform(5.0, 10.0) * kPi / 180, len = rng.uniform(4.0, 8.0), w = rng.uniform(1.5, 2.5);
    const double rise = len * std::sin(beta), run = len * std::cos(beta);
    sc.add(Primitive::plane(Z, 0.0, ObjectClass::Floor));
    const Eigen::Vector3d nr(-std::sin(beta), 0.0, std::cos(beta)), along(std::cos(beta), 0.0, std::sin(beta));
    sc.add(Primitive::rectangle(wall_pose({run / 2, 0, rise / 2}, nr, along), len, w, ObjectClass::Floor));
    sc.add(Primitive::rectangle(wall_pose({run + 5.0, 0, rise}, Z, X), 10.0, w, ObjectClass::Floor));
    const double wh = 3.0 + rise;
    for (const double sgn : {-1.0, 1.0})
        sc.add(Primitive::rectangle(wall_pose({5.0, sgn * w / 2, wh / 2}, -sgn * Y, X), 30.0, wh, ObjectClass::Wall));
    const double x0 = -rng.uniform(0.3, 1.0);
    const double cb = std::cos(beta), sb = std::sin(beta);
    LidarPath path;
    // u = the centre's x. Concave foot: the centre keeps r_s from the floor
    // and from the ramp (the larger height wins). Convex top edge E: the
    // sphere pivots about E while the normal turns from the ramp's to up.
    path.at = [=](double u, Eigen::Vector3d& c, Eigen::Vector3d& n) {
        if (u >= run) {
            c = Eigen::Vector3d(u, 0, rise + r);
            n = Z;
        } else if (u >= run - r * sb) {
            const double s_phi = (run - u) / r;
            n = Eigen::Vector3d(-s_phi, 0.0, std::sqrt(std::max(0.0, 1 - s_phi * s_phi)));
            c = Eigen::Vector3d(run, 0, rise) + r * n;
        } else if ((r + sb * u) / cb > r) {
            c = Eigen::Vector3d(u, 0, (r + sb * u) / cb);
            n = nr;
        } else {
            c = Eigen::Vector3d(u, 0, r);
            n = Z;
        }
    };
    path.u0 = x0;
    path.du = step * std::cos(beta);
    return path;
}

/// F, G: a hill, a lying cylinder of radius 12 - 25 m; a run up to or down
/// from its top.
inline LidarPath hill_environment(Scene& sc, Random& rng, double r, double step, bool up) {
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX();
    const double big_r = rng.uniform(12.0, 25.0);
    Eigen::Isometry3d axis = Eigen::Isometry3d::Identity();
    axis.linear() = Eigen::AngleAxisd(kPi / 2, X).toRotationMatrix();  // local z = world -y
    axis.translation() = Eigen::Vector3d(0, 0, -big_r);
    sc.add(Primitive::cylinder(axis, big_r, 60.0, ObjectClass::Floor, false));
    LidarPath path;
    // u = the angle from the top; moving +x climbs for u < 0 and descends for u > 0.
    path.at = [=](double u, Eigen::Vector3d& c, Eigen::Vector3d& n) {
        n = Eigen::Vector3d(std::sin(u), 0.0, std::cos(u));
        c = Eigen::Vector3d(0, 0, -big_r) + (big_r + r) * n;
    };
    path.u0 = up ? -rng.uniform(8.0, 15.0) * kPi / 180 : rng.uniform(0.0, 2.0) * kPi / 180;
    path.du = step / (big_r + r);
    return path;
}

/// H: a tunnel of radius 0.8 - 1.2 m (no planar ground); a run along it.
inline LidarPath tunnel_environment(Scene& sc, Random& rng, double r, double step) {
    const Eigen::Vector3d Y = Eigen::Vector3d::UnitY();
    const double rt = rng.uniform(0.8, 1.2);
    Eigen::Isometry3d axis = Eigen::Isometry3d::Identity();
    axis.linear() = Eigen::AngleAxisd(kPi / 2, Y).toRotationMatrix();  // local z = world x
    axis.translation() = Eigen::Vector3d(0, 0, rt);
    sc.add(Primitive::cylinder(axis, rt, 40.0, ObjectClass::Wall, false));
    const double x0 = rng.uniform(-3.0, 3.0);
    return level_run(Eigen::Vector3d(x0, 0.0, r), Eigen::Vector3d::UnitX(), step);
}

/// The static geometry of `env` added to `sc`, and the sphere's path in it.
inline LidarPath lidar_environment(LidarEnvironment env, Scene& sc, Random& rng, double r, double step) {
    switch (env) {
        case LidarEnvironment::Hallway: return hallway_environment(sc, rng, r, step);
        case LidarEnvironment::Hall: return hall_environment(sc, rng, r, step);
        case LidarEnvironment::Wall: return wall_environment(sc, rng, r, step);
        case LidarEnvironment::RampSlow:
        case LidarEnvironment::RampFast: return ramp_environment(sc, rng, r, step);
        case LidarEnvironment::HillUp:
        case LidarEnvironment::HillDown: return hill_environment(sc, rng, r, step, env == LidarEnvironment::HillUp);
        case LidarEnvironment::Tunnel: return tunnel_environment(sc, rng, r, step);
    }
    LidarPath none;
    none.du = step;
    return none;
}

/// `frames` states of a sphere of radius r rolling without slipping along
/// `path` from orientation `rot`: v = w x (r n), so w = n x v / r.
inline std::vector<LidarFrameState> roll_along(const LidarPath& path, Eigen::Matrix3d rot, double r, int frames) {
    std::vector<LidarFrameState> out;
    Eigen::Vector3d c, n, c_next, n_next;
    double u = path.u0;
    path.at(u, c, n);
    out.reserve(std::size_t(frames));
    for (int k = 0; k < frames; ++k) {
        path.at(u + path.du, c_next, n_next);
        const Eigen::Vector3d dc = c_next - c;
        LidarFrameState f;
        f.world_from_sensor = pose_at(c, rot);
        f.ground_normal_world = n;
        f.contact_world = c - r * n;
        f.heading_world = dc.norm() > 0 ? dc.normalized() : Eigen::Vector3d(Eigen::Vector3d::UnitX());
        out.push_back(f);
        const Eigen::Vector3d w_axis = n.cross(dc);
        if (w_axis.norm() > 1e-15) rot = Eigen::AngleAxisd(dc.norm() / r, w_axis.normalized()).toRotationMatrix() * rot;
        u += path.du;
        c = c_next;
        n = n_next;
    }
    return out;
}

}  // namespace detail

/// A random instance of environment `env` and a rolling sequence in it: the
/// environment's draws, then the start orientation's (uniformly random).
inline LidarSequence make_lidar_sequence(LidarEnvironment env, Random& rng, const LidarSequenceParams& prm = {}) {
    prm.validate();
    LidarSequence seq;
    seq.environment = env;
    seq.sphere_radius = prm.sphere_radius;
    seq.hands = prm.hands;
    seq.angular_speed = prm.angular_speed > 0 ? prm.angular_speed : (env == LidarEnvironment::RampFast ? 5.0 : 2.0);
    const double r = prm.sphere_radius;
    const double step = seq.angular_speed * r / prm.rate_hz;  // centre travel per frame
    const detail::LidarPath path = detail::lidar_environment(env, seq.environment_scene, rng, r, step);
    const Eigen::Matrix3d rot = detail::random_rotation(rng);
    seq.frames = detail::roll_along(path, rot, r, prm.frames);
    return seq;
}

}  // namespace shapesac::sim
