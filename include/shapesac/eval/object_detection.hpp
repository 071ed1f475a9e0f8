// shapesac/eval/object_detection.hpp — per-class true / false detections, precision, recall.
//
// Paper 003 counts, per class (cup, box), true detections and false detections
// and reports Recall = TP / (TP + FN) and Precision = TP / (TP + FP) (Eq. 8).
// The paper judges a detection by its point labels; with exact ground truth we
// judge it by its centre instead, with this stated matching rule:
//   a detection and a ground-truth object match when they have the same class
//   and their centres are at most max_centre_distance apart (3-D, sensor frame;
//   or measured in the table plane when table_normal is given); matching is
//   one-to-one, greedy by increasing distance (ties: lower indices first).
//   Unmatched detections are false positives, unmatched truths false negatives.
//   Truths with fewer than min_visible_points rendered points are "don't
//   care": never a false negative, and a detection matched to one is neither
//   a true nor a false positive.
#pragma once

#include <shapesac/sim/ground_truth.hpp>

#include <algorithm>
#include <limits>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

namespace shapesac::eval {

struct DetectedObject {
    sim::ObjectClass object_class = sim::ObjectClass::Other;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};

struct MatchRule {
    double max_centre_distance = 0.05;  // m: a cup radius (paper 003: 3 - 5 cm)
    std::size_t min_visible_points = 0;
    /// If set (unit or not), distances are measured after projecting onto the
    /// plane with this normal (paper 003 locates objects on the table plane).
    std::optional<Eigen::Vector3d> table_normal;

    void validate() const {
        shapesac::detail::require(max_centre_distance >= 0 && std::isfinite(max_centre_distance), "max_centre_distance",
                                  "finite and >= 0", max_centre_distance);
        if (table_normal && !(table_normal->norm() > 0)) shapesac::detail::throw_invalid("table_normal must be non-zero");
    }
};

struct ClassCounts {
    std::size_t true_positives = 0;
    std::size_t false_positives = 0;
    std::size_t false_negatives = 0;

    /// Paper 003, Eq. 8; NaN when undefined (no detections / no objects).
    double precision() const noexcept {
        const std::size_t d = true_positives + false_positives;
        return d == 0 ? std::numeric_limits<double>::quiet_NaN() : double(true_positives) / double(d);
    }
    double recall() const noexcept {
        const std::size_t d = true_positives + false_negatives;
        return d == 0 ? std::numeric_limits<double>::quiet_NaN() : double(true_positives) / double(d);
    }
    ClassCounts& operator+=(const ClassCounts& o) noexcept {
        true_positives += o.true_positives;
        false_positives += o.false_positives;
        false_negatives += o.false_negatives;
        return *this;
    }
};

struct DetectionEvaluation {
    std::map<sim::ObjectClass, ClassCounts> per_class;
    std::vector<std::pair<std::size_t, std::size_t>> matches;  // (truth index, detection index), true positives only
    std::vector<std::size_t> ignored_detections;               // matched to a "don't care" truth

    ClassCounts total() const {
        ClassCounts t;
        for (const auto& kv : per_class) t += kv.second;
        return t;
    }
    /// Accumulates another frame's counts (matches are per frame and not merged).
    DetectionEvaluation& operator+=(const DetectionEvaluation& o) {
        for (const auto& kv : o.per_class) per_class[kv.first] += kv.second;
        return *this;
    }
};

inline DetectionEvaluation evaluate_detections(const std::vector<sim::ObjectTruth>& truth,
                                               const std::vector<DetectedObject>& detections, const MatchRule& rule = {}) {
    rule.validate();
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    if (rule.table_normal) axis = rule.table_normal->normalized();
    auto distance = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        Eigen::Vector3d d = a - b;
        d -= axis * axis.dot(d);
        return d.norm();
    };
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
    for (std::size_t t = 0; t < truth.size(); ++t)
        for (std::size_t k = 0; k < detections.size(); ++k) {
            if (truth[t].object_class != detections[k].object_class) continue;
            const double d = distance(truth[t].centre, detections[k].centre);
            if (d <= rule.max_centre_distance) pairs.emplace_back(d, t, k);
        }
    std::sort(pairs.begin(), pairs.end());
    std::vector<char> truth_used(truth.size(), 0), det_used(detections.size(), 0);
    DetectionEvaluation ev;
    for (const auto& [d, t, k] : pairs) {
        (void)d;
        if (truth_used[t] || det_used[k]) continue;
        truth_used[t] = det_used[k] = 1;
        if (truth[t].visible_points < rule.min_visible_points) {
            ev.ignored_detections.push_back(k);
            continue;
        }
        ev.matches.emplace_back(t, k);
        ++ev.per_class[truth[t].object_class].true_positives;
    }
    for (std::size_t t = 0; t < truth.size(); ++t) {
        if (truth[t].visible_points < rule.min_visible_points) continue;
        ClassCounts& c = ev.per_class[truth[t].object_class];  // a class with truths appears even without detections
        if (!truth_used[t]) ++c.false_negatives;
    }
    for (std::size_t k = 0; k < detections.size(); ++k)
        if (!det_used[k]) ++ev.per_class[detections[k].object_class].false_positives;
    return ev;
}

}  // namespace shapesac::eval
