// Paper 003's tabletop objects on the real Kinect frames of mOSD's learn set
// (skipped when ../shared/data/real is absent), with the per-point labels as
// truth: 1-9 the table, 10 k ... 10 k + 9 object k. learn0-24 hold boxes,
// learn33-44 cylindrical objects (cups, cans, bowls).
#include <doctest/doctest.h>
#include <support/real_data.hpp>

#include <shapesac/io/pcd.hpp>
#include <shapesac/pipelines/tabletop_objects.hpp>

#include <map>
#include <set>
#include <string>
#include <vector>

using namespace shapesac;

TEST_CASE("paper 003 pipeline on mOSD learn scenes: the table and the objects against the labels") {
    const std::vector<int> scenes{0, 5, 8, 17, 20, 33, 38, 39, 44};
    std::size_t objects = 0, true_detections = 0, false_detections = 0, files = 0;
    for (const int n : scenes) {
        const std::string name = "mosd-learn/learn" + std::to_string(n) + ".pcd";
        const auto path = test::real_file(name);
        if (!path) continue;
        ++files;
        const auto data = io::read_pcd(*path);
        REQUIRE(data.fields.label.size() == std::size_t(data.cloud.size()));
        const auto& label = data.fields.label;
        const auto r = pipelines::detect_tabletop_objects(data.cloud);
        CAPTURE(name);
        CAPTURE(r.message);
        REQUIRE(r.table.found());
        // The table: nearly all inliers carry a table label.
        std::size_t on_table = 0;
        for (const Index i : r.table.inliers) on_table += label[i] >= 1 && label[i] <= 9;
        CHECK(double(on_table) >= 0.95 * double(r.table.inliers.size()));

        std::map<std::uint32_t, std::size_t> object_points;
        for (const auto l : label)
            if (l >= 10) ++object_points[l / 10];
        for (const auto& [k, count] : object_points) objects += count >= 500;  // smaller: a sliver behind another object
        const auto expected = n <= 24 ? pipelines::ObjectLabel::Box : pipelines::ObjectLabel::Cup;
        std::set<std::uint32_t> matched;
        for (const auto& o : r.objects) {
            std::map<std::uint32_t, std::size_t> votes;
            for (const Index i : o.indices) ++votes[label[i] / 10];
            const auto best = std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
            // Every region is one object: its points are nearly all that object's.
            CHECK(double(best->second) >= 0.9 * double(o.indices.size()));
            const bool ok = best->first >= 1 && o.label == expected && matched.insert(best->first).second;
            true_detections += ok;
            false_detections += !ok;
        }
    }
    if (files == 0) SHAPESAC_SKIP("no mOSD learn scene under " << test::real_data_dir().string());
    const double precision = double(true_detections) / double(std::max<std::size_t>(1, true_detections + false_detections));
    const double recall = double(true_detections) / double(std::max<std::size_t>(1, objects));
    MESSAGE("mOSD learn: " << files << " scenes, " << objects << " objects, " << true_detections << " true and " << false_detections
                           << " false detections; precision " << precision << ", recall " << recall);
    CHECK(true_detections >= 8);
    CHECK(precision >= 0.75);
}
