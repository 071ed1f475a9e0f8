// Tests of the `shapesac` program itself: each case writes an input with
// known truth (a generated plane / cylinder / box, a simulated Kinect or
// LiDAR frame with its ground-truth JSON), runs the binary, and checks the
// exit code, stderr and the JSON it prints against that truth.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>
#include <support/real_data.hpp>

#include <shapesac/consensus/registry.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/ply.hpp>
#include <shapesac/testing/plane_scene.hpp>
#include <shapesac/testing/shape_scenes.hpp>

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace shapesac;

namespace {

/// A scratch folder for the whole run, removed at exit.
struct Scratch {
    fs::path dir = fs::temp_directory_path() / ("shapesac_cli_test_" + std::to_string(::getpid()));
    Scratch() { fs::create_directories(dir); }
    ~Scratch() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
};
const fs::path& scratch() {
    static Scratch s;
    return s.dir;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> lines_of(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string line;
    while (std::getline(ss, line))
        if (!line.empty()) out.push_back(line);
    return out;
}

struct Run {
    int code = -1;
    std::string out, err;
    json doc() const {
        const auto lines = lines_of(out);
        REQUIRE_MESSAGE(lines.size() == 1, "expected one JSON line, got: " << out << " / stderr: " << err);
        return json::parse(lines.front());
    }
};

/// Runs `shapesac <args>` (args are shell words, already quoted where needed).
Run shapesac_run(const std::string& args) {
    static int counter = 0;
    const fs::path out = scratch() / ("out" + std::to_string(counter) + ".txt"), err = scratch() / ("err" + std::to_string(counter) + ".txt");
    ++counter;
    const std::string cmd = std::string("'") + SHAPESAC_CLI_BINARY + "' " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    Run r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

Eigen::Vector3d vec(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

double line_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))) * 180.0 / 3.14159265358979323846;
}

void write_cloud(const fs::path& file, const PointMatrix& points) { io::write_ply(file, PointCloud(points)); }

/// A usage or input error: non-zero exit, nothing on stdout, one line on stderr.
void check_clean_failure(const Run& r, int code, const std::string& must_mention) {
    CHECK(r.code == code);
    CHECK(r.out.empty());
    const auto lines = lines_of(r.err);
    CHECK_MESSAGE(lines.size() == 1, "stderr: " << r.err);
    CHECK_MESSAGE(r.err.find(must_mention) != std::string::npos, "stderr: " << r.err);
}

}  // namespace

TEST_CASE("fit: --engine offers the registry's estimators, and --sampler and --verify each recover a plane") {
    Random rng(12);
    const Plane<double> truth(Eigen::Vector3d(-0.2, 0.6, 0.77).normalized(), 0.9);
    testing::PlaneSceneSpec spec;
    spec.points = 6000;
    spec.inlier_share = 0.6;
    spec.noise_sigma = 0.003;
    const auto scene = testing::make_plane_scene(rng, truth, Eigen::Vector3d(0.1, -0.3, 1.5), spec);
    const fs::path file = scratch() / "plane_policies.ply";
    write_cloud(file, scene.points);
    const auto check_plane = [&](const Run& r) {
        REQUIRE_MESSAGE(r.code == 0, r.err);
        const json d = r.doc();
        REQUIRE(d["model"].is_object());
        CHECK(line_angle_deg(vec(d["model"]["normal"]), truth.normal()) < 1.0);
        CHECK(d["inliers"].get<std::size_t>() >= std::size_t(0.9 * double(scene.inlier_count)));
        CHECK(d["inliers"].get<std::size_t>() <= std::size_t(1.1 * double(scene.inlier_count)));
        return d;
    };
    // Every name the registry holds is accepted and named in --help, so an
    // estimator added to the registry reaches the command line by itself.
    const Run help = shapesac_run("fit --help");
    REQUIRE(help.code == 0);
    for (const std::string& engine : RobustEstimators::names()) {
        CAPTURE(engine);
        CHECK(help.out.find(engine) != std::string::npos);
        const json d = check_plane(shapesac_run("fit --model plane --engine " + engine + " --threshold 0.01 --seed 3 --json " + q(file)));
        CHECK(d["engine"] == engine);
        // MAGSAC++ estimates the noise scale and says so; the others have none.
        CHECK(d.contains("sigma") == (engine == "magsac"));
        if (engine == "magsac") {
            CHECK(d["refiner"] == SigmaConsensus::kName);
            CHECK(d["sigma"].get<double>() > 0.0005);
            CHECK(d["sigma"].get<double>() < 0.01);
        }
    }
    for (const char* sampler : {"uniform", "napsac", "pnapsac", "prosac"}) {
        CAPTURE(sampler);
        const std::string engine = std::string(sampler) == "prosac" ? "ransac" : "msac";
        check_plane(shapesac_run("fit --model plane --engine " + engine + " --sampler " + sampler + " --threshold 0.01 --seed 3 --json " + q(file)));
    }
    for (const char* verify : {"none", "bailout", "sprt"}) {
        CAPTURE(verify);
        check_plane(shapesac_run(std::string("fit --model plane --engine ransac --verify ") + verify + " --threshold 0.01 --seed 3 --json " + q(file)));
    }
    // The threshold a fit ran at is in the JSON: the flag's, else 0.02, and
    // for magsac its default bound on the noise, 5 cm.
    CHECK(shapesac_run("fit --model plane --engine msac --seed 5 --json " + q(file)).doc()["threshold"].get<double>() == 0.02);
    CHECK(shapesac_run("fit --model plane --engine msac --threshold 0.01 --seed 5 --json " + q(file)).doc()["threshold"].get<double>() == 0.01);
    {
        const json d = check_plane(shapesac_run("fit --model plane --engine magsac --seed 5 --json " + q(file)));
        CHECK(d["threshold"].get<double>() == MagsacScore::kDefaultMaxSigma);
        CHECK(d["sigma"].get<double>() > 0.0005);
        CHECK(d["sigma"].get<double>() < 0.01);
    }
    // The defaults are the named defaults: the same result, bit for bit.
    const json plain = shapesac_run("fit --model plane --engine msac --seed 5 --json " + q(file)).doc();
    const json named = shapesac_run("fit --model plane --engine msac --verify bailout --seed 5 --json " + q(file)).doc();
    CHECK(plain["model"] == named["model"]);
    CHECK(plain["iterations"] == named["iterations"]);
    check_clean_failure(shapesac_run("fit --model plane --engine magsac --refiner none " + q(file)), 2, "sigma-consensus");
    check_clean_failure(shapesac_run("fit --model plane --engine msac --sampler prosac " + q(file)), 2, "--sampler prosac");
    check_clean_failure(shapesac_run("fit --model plane --engine rht --verify sprt " + q(file)), 2, "--verify");
    check_clean_failure(shapesac_run("fit --model plane --engine bogus " + q(file)), 2, "--engine");
}

TEST_CASE("fit: every engine recovers a generated plane's normal and offset") {
    Random rng(11);
    const Plane<double> truth(Eigen::Vector3d(0.3, -0.5, 0.81).normalized(), -1.2);
    testing::PlaneSceneSpec spec;
    spec.points = 6000;
    spec.inlier_share = 0.7;  // LMedS needs a majority
    spec.noise_sigma = 0.003;
    const auto scene = testing::make_plane_scene(rng, truth, Eigen::Vector3d(0.5, 0.2, 1.0), spec);
    const fs::path file = scratch() / "plane.ply";
    write_cloud(file, scene.points);
    for (const char* engine : {"ransac", "msac", "mlesac", "lmeds", "prosac", "rht"}) {
        CAPTURE(engine);
        const Run r = shapesac_run(std::string("fit --model plane --engine ") + engine + " --threshold 0.01 --seed 3 --json " + q(file));
        REQUIRE_MESSAGE(r.code == 0, r.err);
        const json d = r.doc();
        REQUIRE(d["model"].is_object());
        CHECK(d["model"]["type"] == "plane");
        const Eigen::Vector3d n = vec(d["model"]["normal"]);
        const double offset = d["model"]["offset"].get<double>();
        CHECK(n.norm() == doctest::Approx(1.0).epsilon(1e-5));
        CHECK(line_angle_deg(n, truth.normal()) < 1.0);
        // normal·p + offset = 0 with the sign of the returned normal.
        const double expected = n.dot(truth.normal()) > 0 ? truth.offset() : -truth.offset();
        CHECK(std::abs(offset - expected) < 0.01);
        CHECK(d["inliers"].get<std::size_t>() >= std::size_t(0.9 * double(scene.inlier_count)));
        CHECK(d["inliers"].get<std::size_t>() <= std::size_t(1.1 * double(scene.inlier_count)));
        CHECK(d["iterations"].get<std::size_t>() >= 1);
        CHECK(d["stop_reason"].is_string());
        // time_ms is the fit alone; total_ms adds reading the file and the JSON.
        REQUIRE(d["time_ms"].is_number());
        REQUIRE(d["total_ms"].is_number());
        CHECK(d["time_ms"].get<double>() > 0.0);
        CHECK(d["total_ms"].get<double>() >= d["time_ms"].get<double>());
        CHECK(d["refiner"] == (std::string(engine) == "rht" ? "pca" : "local_optimization"));
    }
    SUBCASE("--refiner: least squares or none instead of local optimisation, said in the JSON") {
        for (const char* refiner : {"least_squares", "none"}) {
            CAPTURE(refiner);
            const json d = shapesac_run(std::string("fit --model plane --engine msac --threshold 0.01 --refiner ") + refiner + " --json " + q(file)).doc();
            CHECK(d["refiner"] == refiner);
            REQUIRE(d["model"].is_object());
            CHECK(line_angle_deg(vec(d["model"]["normal"]), truth.normal()) < (std::string(refiner) == "none" ? 5.0 : 1.0));
        }
        check_clean_failure(shapesac_run("fit --model cylinder --refiner none " + q(file)), 2, "--refiner");
    }
    SUBCASE("same seed, same answer") {
        const json a = shapesac_run("fit --model plane --engine msac --seed 9 --json " + q(file)).doc();
        const json b = shapesac_run("fit --model plane --engine msac --seed 9 --json " + q(file)).doc();
        CHECK(a["model"] == b["model"]);
        CHECK(a["inliers"] == b["inliers"]);
        CHECK(a["iterations"] == b["iterations"]);
    }
    SUBCASE("a constraint that excludes the plane finds nothing, and says so") {
        const Eigen::Vector3d across = truth.normal().unitOrthogonal();
        const std::string axis = std::to_string(across.x()) + "," + std::to_string(across.y()) + "," + std::to_string(across.z());
        const Run r = shapesac_run("fit --model plane --engine msac --threshold 0.01 --axis " + axis + " --max-angle-deg 5 --json " + q(file));
        REQUIRE(r.code == 0);
        const json d = r.doc();
        // Only outliers can form such a plane: either nothing, or a plane far from the truth.
        if (d["model"].is_object()) CHECK(line_angle_deg(vec(d["model"]["normal"]), truth.normal()) > 80.0);
        else CHECK(d["message"].get<std::string>().size() > 0);
    }
}

TEST_CASE("fit --engine lsq: the least-squares plane of clean points") {
    Random rng(5);
    const Plane<double> truth(Eigen::Vector3d(-0.2, 0.1, 1.0).normalized(), 0.4);
    testing::PlaneSceneSpec spec;
    spec.points = 2000;
    spec.inlier_share = 1.0;
    spec.noise_sigma = 0.002;
    const auto scene = testing::make_plane_scene(rng, truth, Eigen::Vector3d::Zero(), spec);
    const fs::path file = scratch() / "clean_plane.ply";
    write_cloud(file, scene.points);
    const json d = shapesac_run("fit --model plane --engine lsq --json " + q(file)).doc();
    const Eigen::Vector3d n = vec(d["model"]["normal"]);
    CHECK(line_angle_deg(n, truth.normal()) < 0.2);
    CHECK(std::abs(std::abs(d["model"]["offset"].get<double>()) - 0.4) < 0.003);
    CHECK(d["inliers"].get<std::size_t>() == 2000);
}

TEST_CASE("fit: a cylinder from a file without normals (normals estimated by the tool)") {
    Random rng(21);
    const Cylinder<double> truth =
        Cylinder<double>(Eigen::Vector3d(0.1, -0.05, 0.9), Eigen::Vector3d(0.1, 1.0, 0.2).normalized(), 0.04).with_extents(-0.06, 0.06);
    testing::CylinderSceneSpec spec;
    spec.points = 4000;
    spec.inlier_share = 0.75;
    spec.noise_sigma = 0.0008;
    spec.visible_arc = 3.14159265358979323846 * 1.2;
    spec.outlier_extent = 0.15;
    const auto scene = testing::make_cylinder_scene(rng, truth, Eigen::Vector3d::Zero(), spec);
    const fs::path file = scratch() / "cylinder.ply";
    write_cloud(file, scene.points);
    for (const char* engine : {"msac", "ransac"}) {
        CAPTURE(engine);
        const Run r = shapesac_run(std::string("fit --model cylinder --engine ") + engine +
                                   " --threshold 0.003 --radius-min 0.02 --radius-max 0.1 --seed 2 --json " + q(file));
        REQUIRE_MESSAGE(r.code == 0, r.err);
        const json d = r.doc();
        REQUIRE_MESSAGE(d["model"].is_object(), d.dump());
        CHECK(d["normals"].get<std::string>().find("estimated") != std::string::npos);
        const Eigen::Vector3d axis = vec(d["model"]["axis"]), p0 = vec(d["model"]["axis_point"]);
        CHECK(line_angle_deg(axis, truth.axis()) < 2.0);
        CHECK(truth.distance_to_axis(p0) < 0.003);
        CHECK(std::abs(d["model"]["radius"].get<double>() - 0.04) < 0.002);
        REQUIRE(d["model"]["extent"].is_array());
        const double length = d["model"]["extent"][1].get<double>() - d["model"]["extent"][0].get<double>();
        CHECK(std::abs(length - 0.12) < 0.015);
    }
    SUBCASE("lsq on the cylinder's own points") {
        const fs::path clean = scratch() / "cylinder_clean.ply";
        std::vector<Index> keep;
        for (std::size_t i = 0; i < scene.is_inlier.size(); ++i)
            if (scene.is_inlier[i]) keep.push_back(Index(i));
        io::write_ply(clean, PointCloud(scene.points).select(keep));
        const json d = shapesac_run("fit --model cylinder --engine lsq --threshold 0.003 --json " + q(clean)).doc();
        REQUIRE_MESSAGE(d["model"].is_object(), d.dump());
        CHECK(line_angle_deg(vec(d["model"]["axis"]), truth.axis()) < 2.0);
        CHECK(std::abs(d["model"]["radius"].get<double>() - 0.04) < 0.002);
    }
}

TEST_CASE("fit: a box seen from three faces") {
    Random rng(8);
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
    const Cuboid<double> truth(Eigen::Vector3d(0.2, 0.1, 1.1), rot, Eigen::Vector3d(0.3, 0.2, 0.15));
    testing::BoxSceneSpec spec;
    spec.points = 4000;
    spec.inlier_share = 0.8;
    spec.noise_sigma = 0.001;
    const auto scene = testing::make_box_scene(rng, truth, spec);
    const fs::path file = scratch() / "box.ply";
    write_cloud(file, scene.points);
    const Run r = shapesac_run("fit --model cuboid --engine msac --threshold 0.005 --seed 4 --json " + q(file));
    REQUIRE_MESSAGE(r.code == 0, r.err);
    const json d = r.doc();
    REQUIRE_MESSAGE(d["model"].is_object(), d.dump());
    CHECK((vec(d["model"]["center"]) - truth.center()).norm() < 0.015);
    REQUIRE(d["model"]["size"].is_array());
    // Rows of "rotation" are row-major: column k of R is (R[0][k], R[1][k], R[2][k]).
    const json& R = d["model"]["rotation"];
    for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d axis(R[0][k].get<double>(), R[1][k].get<double>(), R[2][k].get<double>());
        // Each fitted axis is one of the true axes, and its size matches that axis' extent.
        int best = 0;
        double best_angle = 90;
        for (int t = 0; t < 3; ++t) {
            const double a = line_angle_deg(axis, truth.rotation().col(t));
            if (a < best_angle) {
                best_angle = a;
                best = t;
            }
        }
        CHECK(best_angle < 2.0);
        CHECK(std::abs(d["model"]["size"][std::size_t(k)].get<double>() - truth.extents()(best)) < 0.02);
    }
}

TEST_CASE("simulate, then table and objects on the simulated Kinect frame") {
    const fs::path dir = scratch() / "tabletop";
    const Run sim = shapesac_run("simulate --kind tabletop --count 2 --seed 7 --out " + q(dir) + " --json");
    REQUIRE_MESSAGE(sim.code == 0, sim.err);
    const json written = sim.doc();
    REQUIRE(written["scenes"].size() == 2);
    for (int scene = 0; scene < 2; ++scene) {
        CAPTURE(scene);
        const json& files = written["scenes"][std::size_t(scene)];
        const json truth = json::parse(slurp(files["truth"].get<std::string>()));
        REQUIRE(truth.contains("table"));
        const Eigen::Vector3d true_n = vec(truth["table"]["plane"]["normal"]);
        const double true_d = truth["table"]["plane"]["offset"].get<double>();
        const fs::path picture = scratch() / ("table" + std::to_string(scene) + ".png");
        for (const std::string& input : {files["png"].get<std::string>(), files["pcd"].get<std::string>()}) {
            CAPTURE(input);
            const Run r = shapesac_run("table " + q(input) + " --json --output " + q(picture));
            REQUIRE_MESSAGE(r.code == 0, r.err);
            const json d = r.doc();
            REQUIRE_MESSAGE(d["table"].is_object(), d.dump());
            const Eigen::Vector3d n = vec(d["table"]["normal"]);
            CHECK(line_angle_deg(n, true_n) < 2.0);
            const double offset = d["table"]["offset"].get<double>();
            CHECK(std::abs(offset - (n.dot(true_n) > 0 ? true_d : -true_d)) < 0.02);
            CHECK(n.y() < 0);  // toward the camera, which looks down on the table (y down)
            CHECK(d["table"]["inliers"].get<std::size_t>() > 1000);
            // The centroid lies on the plane.
            CHECK(std::abs(n.dot(vec(d["table"]["centroid"])) + offset) < 0.01);
            // The picture: a 640 x 480 PNG (IHDR width and height, big-endian).
            const std::string png = slurp(picture);
            REQUIRE(png.size() > 24);
            CHECK(png.compare(1, 3, "PNG") == 0);
            const auto be32 = [&](std::size_t at) {
                return (unsigned(std::uint8_t(png[at])) << 24) | (unsigned(std::uint8_t(png[at + 1])) << 16) |
                       (unsigned(std::uint8_t(png[at + 2])) << 8) | unsigned(std::uint8_t(png[at + 3]));
            };
            CHECK(be32(16) == 640);
            CHECK(be32(20) == 480);
        }
        // Objects: every detection is a true object of the same class, within 3 cm.
        const Run r = shapesac_run("objects " + q(files["png"].get<std::string>()) + " --json --output " + q(scratch() / "objects.ply"));
        REQUIRE_MESSAGE(r.code == 0, r.err);
        const json d = r.doc();
        REQUIRE(d["table"].is_object());
        REQUIRE(d["objects"].is_array());
        std::size_t visible = 0;
        for (const auto& t : truth["objects"]) visible += t["visible_points"].get<std::size_t>() >= 300;
        MESSAGE("scene " << scene << ": " << d["objects"].size() << " objects found, " << visible << " true objects with >= 300 points");
        CHECK(d["objects"].size() >= 1);
        for (const auto& o : d["objects"]) {
            const std::string label = o["label"].get<std::string>();
            REQUIRE((label == "cup" || label == "box"));
            CHECK(o["points"].get<std::size_t>() > 0);
            double best = 1e9;
            for (const auto& t : truth["objects"])
                if (t["class"] == label) best = std::min(best, (vec(t["centre"]) - vec(o["center"])).norm());
            CHECK_MESSAGE(best < 0.03, o.dump());
            if (label == "cup") CHECK(o["radius"].get<double>() > 0.0);
            else CHECK(o["size"].is_array());
            CHECK(o["shape"] == (label == "box" ? "cuboid" : "cylinder"));
            CHECK(o["support"] == "table");
        }
        CHECK(fs::file_size(scratch() / "objects.ply") > 1000);
    }
}

TEST_CASE("ground: the normal of a simulated rolling-sphere LiDAR frame") {
    const fs::path dir = scratch() / "lidar";
    const Run sim = shapesac_run("simulate --kind lidar --count 1 --seed 3 --out " + q(dir) + " --json");
    REQUIRE_MESSAGE(sim.code == 0, sim.err);
    const json files = sim.doc()["scenes"][0];
    const json truth = json::parse(slurp(files["truth"].get<std::string>()));
    REQUIRE(truth.contains("ground"));
    const Eigen::Vector3d true_n = vec(truth["ground"]["normal"]);
    const auto csv = [](const Eigen::Vector3d& v) { return std::to_string(v.x()) + "," + std::to_string(v.y()) + "," + std::to_string(v.z()); };
    // The sphere rolls: the previous frame's normal and the IMU's gravity, both in the sensor frame, as paper 002 has them.
    const std::string prev = csv(true_n) + " --gravity " + csv(vec(truth["gravity"]));
    for (const char* method : {"ransac", "pca", "rht"}) {
        CAPTURE(method);
        const Run r = shapesac_run("ground " + q(files["pcd"].get<std::string>()) + " --method " + method + " --prev-normal " + prev + " --json");
        REQUIRE_MESSAGE(r.code == 0, r.err);
        const json d = r.doc();
        REQUIRE_MESSAGE(!d["failed"].get<bool>(), d.dump());
        const Eigen::Vector3d n = vec(d["normal"]);
        CHECK(n.dot(true_n) > 0);  // away from the ground
        CHECK(line_angle_deg(n, true_n) < 3.0);
        CHECK(d["inliers"].get<std::size_t>() > 10);
        CHECK(d["inclination_deg"].is_number());
        CHECK(d["reference"] == "gravity");
        REQUIRE(d["total_ms"].is_number());
        CHECK(d["total_ms"].get<double>() >= d["time_ms"].get<double>());
    }
    {
        // Without --gravity: judged against the previous normal. The same frame turned so that its ground normal is 70 deg from the
        // sensor's +z: a level-sensor assumption calls the ground too steep.
        const Eigen::Vector3d axis = true_n.cross(Eigen::Vector3d::UnitZ()).norm() > 1e-6 ? true_n.cross(Eigen::Vector3d::UnitZ()).normalized()
                                                                                     : Eigen::Vector3d::UnitX();
        const double now = std::atan2(true_n.cross(Eigen::Vector3d::UnitZ()).norm(), true_n.z());
        const Eigen::Matrix3d turn = Eigen::AngleAxisd(now - 70.0 * 3.14159265358979323846 / 180.0, axis).toRotationMatrix();
        const Eigen::Vector3d n70 = turn * true_n;
        REQUIRE(std::abs(std::acos(n70.z()) * 180.0 / 3.14159265358979323846 - 70.0) < 1e-6);
        PointMatrix pts = io::read_pcd(files["pcd"].get<std::string>()).cloud.points() * turn.cast<float>().transpose();
        const fs::path rolled = scratch() / "rolled.ply";
        write_cloud(rolled, pts);
        const Eigen::Vector3d prior = Eigen::AngleAxisd(10.0 * 3.14159265358979323846 / 180.0, n70.unitOrthogonal()) * n70;  // 10 deg off
        const json d = shapesac_run("ground " + q(rolled) + " --prev-normal " + csv(prior) + " --json").doc();
        CHECK(d["reference"] == "previous_normal");
        REQUIRE_MESSAGE(!d["failed"].get<bool>(), d.dump());
        CHECK(vec(d["normal"]).dot(n70) > 0);
        CHECK(line_angle_deg(vec(d["normal"]), n70) < 3.0);
        CHECK(std::abs(d["inclination_deg"].get<double>() - line_angle_deg(vec(d["normal"]), prior)) < 0.01);
        // The level-sensor assumption (neither flag) fails this frame, and says so.
        const json level = shapesac_run("ground " + q(rolled) + " --json").doc();
        CHECK(level["reference"] == "sensor_z");
        CHECK(level["failed"].get<bool>());
        CHECK(level["message"].get<std::string>().find("alpha_max") != std::string::npos);
        // The true gravity: the same ground, measured against gravity.
        const Eigen::Vector3d g70 = turn * vec(truth["gravity"]);
        const json g = shapesac_run("ground " + q(rolled) + " --prev-normal " + csv(prior) + " --gravity " + csv(g70) + " --json").doc();
        CHECK(g["reference"] == "gravity");
        REQUIRE_MESSAGE(!g["failed"].get<bool>(), g.dump());
        CHECK(line_angle_deg(vec(g["normal"]), n70) < 3.0);
    }
}

TEST_CASE("real: objects on a stacked-boxes mOSD frame, with shape, rotation and support") {
    SHAPESAC_REQUIRE_REAL_FILE(path, "mosd-learn/learn20.pcd");
    const Run r = shapesac_run("objects --json " + q(path));
    REQUIRE_MESSAGE(r.code == 0, r.err);
    const json d = r.doc();
    REQUIRE(d["objects"].size() == 2);  // a box standing on a lying box
    int on_table = 0, on_object = 0;
    for (const auto& o : d["objects"]) {
        CHECK(o["label"] == "box");
        CHECK(o["shape"] == "cuboid");
        REQUIRE(o["rotation"].size() == 3);
        CHECK(o["rotation"][0].size() == 3);
        CHECK_FALSE(o.contains("axis"));
        CHECK(o["cut_at_crop"] == false);  // both boxes stand below the crop
        if (o["support"] == "table") ++on_table;
        else if (o["support"].is_number_integer()) {
            ++on_object;
            CHECK(d["objects"][o["support"].get<std::size_t>()]["support"] == "table");
        }
    }
    CHECK(on_table == 1);
    CHECK(on_object == 1);
}

TEST_CASE("real: the road of KITTI frame 000000 by fit and by ground") {
    SHAPESAC_REQUIRE_REAL_FILE(path, "kitti/velodyne/000000.bin");
    // MANIFEST.md: AVOD's road plane in the Velodyne frame, n = (-0.0145, -0.0058, 0.9999), d = 1.747.
    const Eigen::Vector3d ref = Eigen::Vector3d(-0.0145, -0.0058, 0.9999).normalized();
    const double ref_d = 1.747;
    const json f = shapesac_run("fit --model plane --engine msac --threshold 0.1 --axis 0,0,1 --max-angle-deg 10 --json " + q(path)).doc();
    REQUIRE(f["model"].is_object());
    const Eigen::Vector3d n = vec(f["model"]["normal"]);
    CHECK(line_angle_deg(n, ref) < 1.0);
    CHECK(std::abs(std::abs(f["model"]["offset"].get<double>()) - ref_d) < 0.05);
    // The car's roof sensor is 1.75 m up and the HDL-64 sees no road within ~5 m: a wider sub-cloud.
    const json g =
        shapesac_run("ground --sphere-radius 1.75 --subcloud-radius 12 --subcloud-height 0.3 --method ransac --json " + q(path)).doc();
    REQUIRE_MESSAGE(!g["failed"].get<bool>(), g.dump());
    CHECK(vec(g["normal"]).dot(ref) > 0);
    CHECK(line_angle_deg(vec(g["normal"]), ref) < 1.0);
    CHECK(std::abs(g["offset"].get<double>() - ref_d) < 0.05);
}

TEST_CASE("several inputs: one JSON document per input, in order") {
    Random rng(2);
    testing::PlaneSceneSpec spec;
    spec.points = 1500;
    const fs::path a = scratch() / "multi_a.ply", b = scratch() / "multi_b.ply";
    write_cloud(a, testing::make_random_plane_scene(rng, spec).points);
    write_cloud(b, testing::make_random_plane_scene(rng, spec).points);
    const Run r = shapesac_run("fit --model plane --json " + q(a) + " " + q(b));
    REQUIRE(r.code == 0);
    const auto lines = lines_of(r.out);
    REQUIRE(lines.size() == 2);
    CHECK(json::parse(lines[0])["input"] == a.string());
    CHECK(json::parse(lines[1])["input"] == b.string());
    // Without --json: a readable line per input.
    const Run text = shapesac_run("fit --model plane " + q(a));
    CHECK(text.code == 0);
    CHECK(text.out.find("plane normal") != std::string::npos);
}

TEST_CASE("bad flags and bad files: one line on stderr, non-zero exit, never a crash") {
    Random rng(4);
    testing::PlaneSceneSpec spec;
    spec.points = 500;
    const fs::path good = scratch() / "good.ply";
    write_cloud(good, testing::make_random_plane_scene(rng, spec).points);
    const fs::path garbage = scratch() / "garbage.ply", truncated = scratch() / "truncated.png", odd = scratch() / "cloud.xyz";
    { std::ofstream(garbage) << "this is not a PLY file\n"; }
    { std::ofstream(truncated, std::ios::binary) << "\x89PNG\r\n\x1a\n\0\0\0\rIHDR"; }
    { std::ofstream(odd) << "1 2 3\n"; }

    check_clean_failure(shapesac_run("fit --model plane --no-such-flag " + q(good)), 2, "no-such-flag");
    check_clean_failure(shapesac_run("fit --model torus " + q(good)), 2, "--model");
    check_clean_failure(shapesac_run("fit " + q(good)), 2, "--model");
    check_clean_failure(shapesac_run("fit --model plane --threshold=-1 " + q(good)), 2, "--threshold");
    check_clean_failure(shapesac_run("fit --model plane --axis 0,0,1 " + q(good)), 2, "--max-angle-deg");
    check_clean_failure(shapesac_run("fit --model plane --axis 0,0 --max-angle-deg 10 " + q(good)), 2, "--axis");
    check_clean_failure(shapesac_run("fit --model plane --axis 0,0,0 --max-angle-deg 10 " + q(good)), 2, "--axis");
    check_clean_failure(shapesac_run("fit --model cylinder --engine rht " + q(good)), 2, "rht");
    check_clean_failure(shapesac_run("fit --model plane --radius-min 0.1 " + q(good)), 2, "--radius");
    check_clean_failure(shapesac_run("fit --model plane --output result.txt " + q(good)), 2, "--output");
    check_clean_failure(shapesac_run("table --intrinsics 525,525 " + q(good)), 2, "--intrinsics");
    check_clean_failure(shapesac_run("table --engine hough " + q(good)), 2, "--engine");
    check_clean_failure(shapesac_run("ground --method magic " + q(good)), 2, "magic");
    check_clean_failure(shapesac_run("frobnicate"), 2, "frobnicate");
    check_clean_failure(shapesac_run("fit --model plane " + q(scratch() / "missing.ply")), 1, "missing.ply");
    check_clean_failure(shapesac_run("fit --model plane " + q(garbage)), 1, "garbage.ply");
    check_clean_failure(shapesac_run("table " + q(truncated)), 1, "truncated.png");
    check_clean_failure(shapesac_run("fit --model plane " + q(odd)), 1, ".xyz");
    // A bad input among good ones: the good one is still answered, the exit code says one failed.
    const Run mixed = shapesac_run("fit --model plane --json " + q(good) + " " + q(garbage));
    CHECK(mixed.code == 1);
    CHECK(lines_of(mixed.out).size() == 1);
    CHECK(lines_of(mixed.err).size() == 1);
    // --help is not an error.
    const Run help = shapesac_run("fit --help");
    CHECK(help.code == 0);
    CHECK(help.out.find("--engine") != std::string::npos);
}
