// Paper 003's tabletop objects on the real Kinect frames of the whole mOSD
// learn set (skipped when ../shared/data/real is absent), judged by the
// per-point labels (eval/labelled_detection.hpp): 1-9 the table, 10 k ...
// 10 k + 9 the parts of object k, merged. A detection is true when at least
// half its points are one object's and it holds at least half of that
// object's points; every labelled object counts, a missed one is a miss.
//
// The floors below are what the detector achieves now, per OSD category,
// less one object, and never below the targets (precision >= 95 %, recall
// >= 90 %) where it meets them: a change that loses two objects in a
// category, or one where the figure sits at its target, fails here.
// The detections are the cuboids and cylinders, then the unidentified
// objects (neither: the bowls), as `--evaluate` counts them; the solids
// alone must keep their own floors. docs/tabletop_objects.md has the table.
#include <doctest/doctest.h>
#include <support/real_data.hpp>

#include <shapesac/eval/labelled_detection.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/pipelines/tabletop_objects.hpp>

#include <map>
#include <string>
#include <vector>

using namespace shapesac;

TEST_CASE("paper 003 pipeline on the 45 mOSD learn scenes: precision and recall per OSD category") {
    std::map<eval::OsdCategory, eval::LabelledCounts> per, solids;
    std::size_t files = 0, tables = 0;
    for (int n = 0; n <= 44; ++n) {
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
        // The table: found, and nearly all its inliers carry a table label.
        std::size_t on_table = 0;
        for (const Index i : r.table.inliers) on_table += label[i] >= 1 && label[i] <= 9;
        const bool table = r.table.found() && double(on_table) >= 0.95 * double(r.table.inliers.size());
        CHECK(table);
        tables += table;
        std::vector<std::vector<Index>> dets;
        for (const auto& o : r.objects) {
            dets.push_back(o.indices);
            // The JSON contract's fields hold together: shape and label agree, sizes are physical.
            CHECK((o.shape == pipelines::SolidShape::Cylinder) == (o.label != pipelines::ObjectLabel::Box));
            CHECK(o.size.minCoeff() > 0.f);
            CHECK(o.size.maxCoeff() <= 0.5f);
            CHECK(std::abs(o.rotation.determinant() - 1.f) < 1e-3f);
            CHECK(o.support < int(r.objects.size()));
        }
        solids[eval::osd_category(true, n)] += eval::evaluate_labelled_detections(label, dets);
        std::vector<char> taken(label.size(), 0);
        for (const auto& d : dets)
            for (const Index i : d) taken[std::size_t(i)] = 1;
        for (const auto& u : r.unidentified) {
            // Neither a cuboid nor a cylinder, on the table, physical, and none of an object's points.
            CHECK(!u.indices.empty());
            CHECK(!u.why.empty());
            CHECK(u.height > 0.f);
            CHECK(u.size.maxCoeff() <= 0.5f);
            CHECK(std::abs(u.rotation.determinant() - 1.f) < 1e-3f);
            std::size_t shared = 0;
            for (const Index i : u.indices) shared += taken[std::size_t(i)];
            CHECK(shared == 0);
            dets.push_back(u.indices);
        }
        per[eval::osd_category(true, n)] += eval::evaluate_labelled_detections(label, dets);
    }
    if (files == 0) SHAPESAC_SKIP("no mOSD learn scene under " << test::real_data_dir().string());
    REQUIRE(files == 45);
    CHECK(tables == 45);
    struct Floor {
        eval::OsdCategory category;
        double precision, recall;
        double solids_precision, solids_recall;  ///< the cuboids and cylinders alone
    };
    // Now, every object: boxes 100 % / 100 %, stacked 95.2 % / 100 %, occluded 100 % / 100 %, cylindric 97.4 % / 100 %;
    // the solids alone: 100 / 100, 100 / 100, 100 / 100, 97.1 / 86.8 (the 5 bowls are unidentified objects).
    const Floor floors[] = {{eval::OsdCategory::Boxes, 0.95, 0.97, 0.95, 0.97},
                            {eval::OsdCategory::Stacked, 0.95, 0.95, 0.95, 0.95},
                            {eval::OsdCategory::Occluded, 0.95, 0.93, 0.95, 0.93},
                            {eval::OsdCategory::Cylindric, 0.95, 0.97, 0.95, 0.84}};
    for (const Floor& f : floors) {
        const eval::LabelledCounts& k = per[f.category];
        const eval::LabelledCounts& alone = solids[f.category];
        const std::string category = eval::to_string(f.category);
        CAPTURE(category);
        MESSAGE(category << ": " << k.objects << " objects, " << k.detections << " reported, " << k.true_detections
                                            << " true; precision " << k.precision() << ", recall " << k.recall()
                                            << " (paper 003's criterion: " << k.strict_recall() << ")");
        CHECK(k.objects > 0);
        CHECK(k.precision() >= f.precision);
        CHECK(k.recall() >= f.recall);
        CHECK(alone.precision() >= f.solids_precision);
        CHECK(alone.recall() >= f.solids_recall);
    }
}

TEST_CASE("labelled evaluation: the overlap rule, paper 003's rule and merged object parts") {
    // Points 0-9 object 1 (labels 10 and 11: two parts), 10-13 object 2, 14-19 the table.
    std::vector<std::uint32_t> labels{10, 10, 10, 10, 10, 11, 11, 11, 11, 11, 20, 20, 20, 20, 1, 1, 1, 1, 1, 1};
    SUBCASE("one detection over both parts of object 1 is one true, strict detection") {
        std::vector<std::vector<Index>> d{{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}};
        const auto c = eval::evaluate_labelled_detections(labels, d);
        CHECK(c.objects == 2);
        CHECK(c.true_detections == 1);
        CHECK(c.strict_true == 1);
        CHECK(c.missed() == 1);
    }
    SUBCASE("a part alone covers half: true by overlap, not by paper 003's rule; a second part is false") {
        std::vector<std::vector<Index>> d{{0, 1, 2, 3, 4}, {5, 6, 7, 8, 9}};
        const auto c = eval::evaluate_labelled_detections(labels, d);
        CHECK(c.true_detections == 1);
        CHECK(c.strict_true == 0);
        CHECK(c.false_detections() == 1);
    }
    SUBCASE("a detection mostly on the table is false") {
        std::vector<std::vector<Index>> d{{13, 14, 15, 16}};
        const auto c = eval::evaluate_labelled_detections(labels, d);
        CHECK(c.true_detections == 0);
        CHECK(c.false_detections() == 1);
        CHECK(c.recall() == 0.0);
    }
    SUBCASE("an index outside the labels is an error naming it") {
        std::vector<std::vector<Index>> d{{0, 99}};
        CHECK_THROWS_WITH_AS(eval::evaluate_labelled_detections(labels, d), doctest::Contains("99"), InvalidArgument);
    }
    SUBCASE("OSD's categories from file names") {
        CHECK(eval::osd_category_of_name("learn16") == eval::OsdCategory::Boxes);
        CHECK(eval::osd_category_of_name("learn17") == eval::OsdCategory::Stacked);
        CHECK(eval::osd_category_of_name("learn44") == eval::OsdCategory::Cylindric);
        CHECK(eval::osd_category_of_name("test50") == eval::OsdCategory::Mixed);
        CHECK(eval::osd_category_of_name("scene_000001") == eval::OsdCategory::Unknown);
    }
}
