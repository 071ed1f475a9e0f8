// Simulated datasets on disk: same seed -> identical files; the files read
// back to the rendered sample; ground-truth JSON round trip and its errors.
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/png.hpp>
#include <shapesac/sim/dataset_writer.hpp>
#include <shapesac/sim/ground_truth_json.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace shapesac;
using namespace shapesac::sim;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

fs::path fresh_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("shapesac_sim_dataset_" + name);
    fs::remove_all(d);
    return d;
}

void write_file(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
}

}  // namespace

TEST_CASE("sim dataset: the same seed writes byte-identical files, another seed does not") {
    const fs::path a = fresh_dir("a"), b = fresh_dir("b"), c = fresh_dir("c");
    write_dataset(a, 4, 42, DatasetKind::Tabletop);
    write_dataset(b, 4, 42, "tabletop");
    write_dataset(c, 4, 43, DatasetKind::Tabletop);
    std::size_t files = 0;
    for (const auto& entry : fs::directory_iterator(a)) {
        const fs::path name = entry.path().filename();
        REQUIRE(fs::exists(b / name));
        CHECK(slurp(entry.path()) == slurp(b / name));
        ++files;
    }
    CHECK(files == 1 + 4 * 3);  // dataset.json + json/pcd/png per scene
    CHECK(slurp(a / "scene_000002.png") != slurp(c / "scene_000002.png"));
    CHECK(slurp(a / "scene_000002.json") != slurp(c / "scene_000002.json"));
    for (const fs::path& d : {a, b, c}) fs::remove_all(d);
}

TEST_CASE("sim dataset: files read back to the rendered sample") {
    const fs::path d = fresh_dir("readback");
    write_dataset(d, 3, 7, DatasetKind::Tabletop);
    const DatasetSample s = make_sample(DatasetKind::Tabletop, 7, 1, 3);
    const io::DepthImage png = io::read_png16(d / "scene_000001.png");
    CHECK(png.width == 640);
    CHECK(png.height == 480);
    CHECK(png.pixels == s.depth_mm);
    const io::CloudData pcd = io::read_pcd(d / "scene_000001.pcd");
    REQUIRE(pcd.cloud.size() == s.cloud.size());
    CHECK(pcd.cloud.is_organized());
    CHECK(pcd.cloud.points() == s.cloud.points());
    REQUIRE(pcd.fields.label.size() == s.point_labels.size());
    for (std::size_t k = 0; k < s.point_labels.size(); ++k) REQUIRE(std::int32_t(pcd.fields.label[k]) == s.point_labels[k]);
    const GroundTruth gt = read_ground_truth((d / "scene_000001.json").string());
    CHECK(gt.kind == "tabletop");
    CHECK(gt.index == 1u);
    CHECK(gt.seed == 7u);
    REQUIRE(gt.table_plane);
    CHECK(gt.table_plane->normal.isApprox(s.truth.table_plane->normal, 1e-15));
    CHECK(gt.objects.size() == s.truth.objects.size());
    REQUIRE(gt.intrinsics);
    CHECK((*gt.intrinsics)[0] == 525.0);
    // JSON round trip is exact: read -> write gives the same text.
    CHECK(ground_truth_json_string(gt) == slurp(d / "scene_000001.json"));
    fs::remove_all(d);
}

TEST_CASE("sim dataset: LiDAR and time-of-flight kinds") {
    const fs::path d = fresh_dir("lidar");
    write_dataset(d, 8, 1, DatasetKind::Lidar);
    for (int i = 0; i < 8; ++i) {
        const std::string stem = scene_stem(std::uint64_t(i));
        CHECK(fs::exists(d / (stem + ".pcd")));
        CHECK_FALSE(fs::exists(d / (stem + ".png")));
        const GroundTruth gt = read_ground_truth((d / (stem + ".json")).string());
        CHECK(gt.environment == to_string(LidarEnvironment(i)));  // one frame per experiment A - H
        REQUIRE(gt.ground_normal);
        CHECK(gt.ground_normal->norm() == doctest::Approx(1.0));
        CHECK(gt.label(kShellLabel) != nullptr);
    }
    const io::CloudData pcd = io::read_pcd(d / "scene_000000.pcd");
    CHECK(pcd.cloud.width() == 1000);
    CHECK(pcd.cloud.height() == 32);
    // The writer builds each run once; the stateless make_sample gives the same frame.
    const io::CloudData pcd3 = io::read_pcd(d / "scene_000003.pcd");
    const DatasetSample s3 = make_sample(DatasetKind::Lidar, 1, 3, 8);
    CHECK(pcd3.cloud.points() == s3.cloud.points());
    CHECK(ground_truth_json_string(s3.truth) == slurp(d / "scene_000003.json"));
    const fs::path d16 = fresh_dir("lidar16");
    DatasetWriteOptions json_only;
    json_only.write_pcd = false;
    write_dataset(d16, 16, 1, DatasetKind::Lidar, json_only);
    const DatasetSample s5 = make_sample(DatasetKind::Lidar, 1, 5, 16);  // run C, its second frame
    CHECK(s5.truth.frame == 1u);
    CHECK(ground_truth_json_string(s5.truth) == slurp(d16 / "scene_000005.json"));
    CHECK_FALSE(fs::exists(d16 / "scene_000005.pcd"));
    fs::remove_all(d16);
    fs::remove_all(d);
    const fs::path t = fresh_dir("tof");
    write_dataset(t, 1, 1, DatasetKind::TabletopTof);
    CHECK(io::read_png16(t / "scene_000000.png").width == 176);
    fs::remove_all(t);
    CHECK_THROWS_AS(write_dataset(t, 0, 1, DatasetKind::Lidar), InvalidArgument);
}

TEST_CASE("sim dataset: malformed ground-truth files name the file and the defect") {
    const fs::path d = fresh_dir("bad");
    fs::create_directories(d);
    const DatasetSample s = make_sample(DatasetKind::Tabletop, 3, 0, 1);
    const std::string good = ground_truth_json_string(s.truth);
    auto expect = [&](const std::string& text, const std::string& message) {
        const fs::path p = d / "bad.json";
        write_file(p, text);
        CAPTURE(message);
        CHECK_THROWS_WITH_AS(read_ground_truth(p.string()), doctest::Contains(message.c_str()), ParseError);
    };
    expect("{\"format\": ", "byte");
    expect("[]", "expected an object");
    expect("{\"format\": \"other-format\"}", "expected 'shapesac-ground-truth-1'");
    nlohmann::json j = nlohmann::json::parse(good);
    j["planes"][0]["normal"] = nlohmann::json::array({1, 2});
    expect(j.dump(), "planes[0].normal: expected an array of 3 numbers");
    j = nlohmann::json::parse(good);
    j["objects"][0].erase("radius");
    expect(j.dump(), "objects[0]: missing field 'radius'");
    j = nlohmann::json::parse(good);
    j["labels"][0]["class"] = "teapot";
    expect(j.dump(), "unknown class 'teapot'");
    j = nlohmann::json::parse(good);
    j["seed"] = -4;
    expect(j.dump(), "seed: expected an unsigned integer");
    CHECK_THROWS_WITH_AS(read_ground_truth((d / "missing.json").string()), doctest::Contains("cannot open"), ParseError);
    fs::remove_all(d);
}
