// shapesac/eval/labelled_detection.hpp — detections judged against per-point
// object labels (the Object Segmentation Database's ground truth).
//
// A labelled frame gives every point a label: 0 no data, 1-9 the table (its
// parts), 10 k ... 10 k + 9 the parts of object k (mOSD splits an object that
// an occluder cuts in two into parts; they are merged here, label / 10). A
// detection is the set of point indices it claims. Two criteria:
//
//   overlap (the segmentation benchmarks' rule, as OSD's evaluation uses it):
//     a detection is true when at least `min_purity` of its points carry one
//     object's label and it covers at least `min_coverage` of that object's
//     labelled points; one-to-one (a second detection of the same object is
//     false);
//   paper 003 (Sec. IV.B): "the data points of a cup or box are correctly
//     labeled as such for all points lying on it": the detection holds all
//     the object's points and nothing else, up to `strict_share` (mOSD's
//     labels follow the objects' geometric edges, but a Kinect's depth edge
//     smears by a pixel: a 1-pixel border of a 100 x 100-pixel face is 4 % of
//     it).
//
// Every labelled object counts: one the detector missed is a miss, however
// few points it shows (nothing here looks at the truth to excuse it).
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace shapesac::eval {

struct LabelledMatchRule {
    double min_purity = 0.5;    ///< share of a detection's points on its object
    double min_coverage = 0.5;  ///< share of the object's points in the detection
    double strict_share = 0.95; ///< paper 003's "all points": purity and coverage at least this

    void validate() const {
        using shapesac::detail::require;
        require(min_purity > 0 && min_purity <= 1, "min_purity", "in (0, 1]", min_purity);
        require(min_coverage > 0 && min_coverage <= 1, "min_coverage", "in (0, 1]", min_coverage);
        require(strict_share > 0 && strict_share <= 1, "strict_share", "in (0, 1]", strict_share);
    }
};

struct LabelledCounts {
    std::size_t objects = 0;           ///< labelled objects in the frame(s)
    std::size_t detections = 0;        ///< reported objects
    std::size_t true_detections = 0;   ///< overlap criterion
    std::size_t strict_true = 0;       ///< paper 003's criterion (a subset of the true ones)

    std::size_t false_detections() const noexcept { return detections - true_detections; }
    std::size_t missed() const noexcept { return objects - true_detections; }
    static double ratio(std::size_t a, std::size_t b) noexcept {
        return b == 0 ? std::numeric_limits<double>::quiet_NaN() : double(a) / double(b);
    }
    double precision() const noexcept { return ratio(true_detections, detections); }
    double recall() const noexcept { return ratio(true_detections, objects); }
    double strict_precision() const noexcept { return ratio(strict_true, detections); }
    double strict_recall() const noexcept { return ratio(strict_true, objects); }

    LabelledCounts& operator+=(const LabelledCounts& o) noexcept {
        objects += o.objects;
        detections += o.detections;
        true_detections += o.true_detections;
        strict_true += o.strict_true;
        return *this;
    }
};

/// mOSD's object id of a label: 0 for no data and the table, k >= 1 for object k.
inline std::uint32_t object_of_label(std::uint32_t label) noexcept { return label >= 10 ? label / 10 : 0; }

/// Per object id (>= 1): how many points carry it.
inline std::map<std::uint32_t, std::size_t> labelled_objects(const std::vector<std::uint32_t>& labels) {
    std::map<std::uint32_t, std::size_t> count;
    for (const std::uint32_t l : labels)
        if (const std::uint32_t k = object_of_label(l)) ++count[k];
    return count;
}

/// The detections (point indices into the labelled cloud, each index at most
/// once per detection) judged against the labels, in order: an earlier
/// detection claims its object first.
inline LabelledCounts evaluate_labelled_detections(const std::vector<std::uint32_t>& labels,
                                                   const std::vector<std::vector<Index>>& detections, const LabelledMatchRule& rule = {}) {
    rule.validate();
    const auto objects = labelled_objects(labels);
    LabelledCounts out;
    out.objects = objects.size();
    out.detections = detections.size();
    std::map<std::uint32_t, bool> claimed;
    for (const auto& det : detections) {
        if (det.empty()) continue;
        std::map<std::uint32_t, std::size_t> votes;
        for (const Index i : det) {
            if (std::size_t(i) >= labels.size())
                shapesac::detail::throw_invalid("evaluate_labelled_detections: detection index " + std::to_string(i) + " outside the " +
                                                std::to_string(labels.size()) + " labelled points");
            ++votes[object_of_label(labels[std::size_t(i)])];
        }
        std::uint32_t best = 0;
        std::size_t best_votes = 0;
        for (const auto& [k, v] : votes)
            if (k != 0 && v > best_votes) best = k, best_votes = v;
        if (best == 0 || claimed[best]) continue;
        const double purity = double(best_votes) / double(det.size());
        const double coverage = double(best_votes) / double(objects.at(best));
        if (purity + 1e-12 < rule.min_purity || coverage + 1e-12 < rule.min_coverage) continue;
        claimed[best] = true;
        ++out.true_detections;
        out.strict_true += purity + 1e-12 >= rule.strict_share && coverage + 1e-12 >= rule.strict_share;
    }
    return out;
}

/// OSD's scene categories, from the frame's number in its learn or test set
/// (the database's README: learn 0-16 boxes, 17-24 stacked boxes, 25-32
/// occluded objects, 33-44 cylindric objects; test 0-15, 16-23, 24-30, 31-42,
/// then 43-54 mixed objects and 55-65 complex scenes).
enum class OsdCategory {
    Boxes,
    Stacked,
    Occluded,
    Cylindric,
    Mixed,
    Complex,
    Unknown,
    // The earlier spellings, kept for existing code (to_string's names are unchanged).
    boxes [[deprecated("use OsdCategory::Boxes")]] = Boxes,
    stacked [[deprecated("use OsdCategory::Stacked")]] = Stacked,
    occluded [[deprecated("use OsdCategory::Occluded")]] = Occluded,
    cylindric [[deprecated("use OsdCategory::Cylindric")]] = Cylindric,
    mixed [[deprecated("use OsdCategory::Mixed")]] = Mixed,
    complex [[deprecated("use OsdCategory::Complex")]] = Complex,
    unknown [[deprecated("use OsdCategory::Unknown")]] = Unknown
};

inline const char* to_string(OsdCategory c) noexcept {
    switch (c) {
        case OsdCategory::Boxes: return "boxes";
        case OsdCategory::Stacked: return "stacked";
        case OsdCategory::Occluded: return "occluded";
        case OsdCategory::Cylindric: return "cylindric";
        case OsdCategory::Mixed: return "mixed";
        case OsdCategory::Complex: return "complex";
        default: return "unknown";
    }
}

inline OsdCategory osd_category(bool learn_set, int number) noexcept {
    if (number < 0) return OsdCategory::Unknown;
    const int learn_ends[] = {16, 24, 32, 44}, test_ends[] = {15, 23, 30, 42, 54, 65};
    const OsdCategory order[] = {OsdCategory::Boxes, OsdCategory::Stacked, OsdCategory::Occluded, OsdCategory::Cylindric,
                                 OsdCategory::Mixed, OsdCategory::Complex};
    if (learn_set) {
        for (int k = 0; k < 4; ++k)
            if (number <= learn_ends[k]) return order[k];
    } else {
        for (int k = 0; k < 6; ++k)
            if (number <= test_ends[k]) return order[k];
    }
    return OsdCategory::Unknown;
}

/// The category of a file named like OSD's frames ("learn12.pcd",
/// "test40.pcd"; any folder); unknown for other names.
inline OsdCategory osd_category_of_name(const std::string& stem) {
    const auto number_after = [&](const std::string& prefix) -> int {
        if (stem.size() <= prefix.size() || stem.compare(0, prefix.size(), prefix) != 0) return -1;
        int n = 0;
        for (std::size_t i = prefix.size(); i < stem.size(); ++i) {
            if (stem[i] < '0' || stem[i] > '9' || n > 100000) return -1;
            n = 10 * n + (stem[i] - '0');
        }
        return n;
    };
    if (const int n = number_after("learn"); n >= 0) return osd_category(true, n);
    if (const int n = number_after("test"); n >= 0) return osd_category(false, n);
    return OsdCategory::Unknown;
}

}  // namespace shapesac::eval
