// shapesac/pipelines/table_plane/approach.hpp — the rows of paper 000's Table 1.
//
// Paper 000 (Sec. IV.B) compares, after the same clustering (Algorithm 1):
//  * the baseline: the largest plane found by PROSAC, no constraints;
//  * least squares, the 3-D Hough transform (Eq. 1), RANSAC, MLESAC and MSAC,
//    each followed by the geometrical constraints;
//  * its own approach: PROSAC with the constraints (Algorithm 3).
// We offer PROSAC with the constraints twice: `prosac` puts them inside the
// estimator (a hypothesis that cannot be the table is never scored, one run per
// region), `prosac_algorithm3` is the paper's loop (fit, test, fit again).
#pragma once

#include <shapesac/core/error.hpp>

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

namespace shapesac::pipelines {

enum class TableApproach {
    Baseline,          ///< largest plane of any region by PROSAC, no constraints
    LeastSquares,      ///< one PCA plane per region, then the constraints
    Hough,             ///< the standard 3-D Hough transform (hough/standard_hough.hpp) with the constraints
    Ransac,            ///< constraints inside RANSAC
    Mlesac,            ///< constraints inside MLESAC
    Msac,              ///< constraints inside MSAC
    Prosac,            ///< constraints inside PROSAC
    ProsacAlgorithm3,  ///< paper 000 Algorithm 3: PROSAC repeated until a plane satisfies the constraints
    Lmeds,             ///< constraints inside LMedS (not a row of Table 1; for TablePlaneOptions::estimator = Lmeds)
    // The earlier spellings, kept for existing code (the strings of to_string are unchanged).
    baseline [[deprecated("use TableApproach::Baseline")]] = Baseline,
    least_squares [[deprecated("use TableApproach::LeastSquares")]] = LeastSquares,
    hough [[deprecated("use TableApproach::Hough")]] = Hough,
    ransac [[deprecated("use TableApproach::Ransac")]] = Ransac,
    mlesac [[deprecated("use TableApproach::Mlesac")]] = Mlesac,
    msac [[deprecated("use TableApproach::Msac")]] = Msac,
    prosac [[deprecated("use TableApproach::Prosac")]] = Prosac,
    prosac_algorithm3 [[deprecated("use TableApproach::ProsacAlgorithm3")]] = ProsacAlgorithm3,
    lmeds [[deprecated("use TableApproach::Lmeds")]] = Lmeds
};

inline const char* to_string(TableApproach a) noexcept {
    switch (a) {
        case TableApproach::Baseline: return "baseline";
        case TableApproach::LeastSquares: return "least_squares";
        case TableApproach::Hough: return "hough";
        case TableApproach::Ransac: return "ransac";
        case TableApproach::Mlesac: return "mlesac";
        case TableApproach::Msac: return "msac";
        case TableApproach::Prosac: return "prosac";
        case TableApproach::ProsacAlgorithm3: return "prosac_algorithm3";
        case TableApproach::Lmeds: return "lmeds";
    }
    return "unknown";
}

/// Table 1's order: baseline, the other approaches, then PROSAC with constraints (LMedS is not a row).
inline const std::vector<TableApproach>& all_table_approaches() {
    static const std::vector<TableApproach> all{TableApproach::Baseline, TableApproach::LeastSquares, TableApproach::Hough,
                                                TableApproach::Ransac,   TableApproach::Mlesac,        TableApproach::Msac,
                                                TableApproach::Prosac,   TableApproach::ProsacAlgorithm3};
    return all;
}

/// "msac", "Least_Squares", "least-squares", ... -> TableApproach; anything else throws naming the choices.
inline TableApproach table_approach_from_string(std::string name) {
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return c == '-' ? '_' : char(std::tolower(c)); });
    for (const TableApproach a : all_table_approaches())
        if (name == to_string(a)) return a;
    if (name == "lmeds") return TableApproach::Lmeds;
    std::string choices;
    for (const TableApproach a : all_table_approaches()) choices += (choices.empty() ? "" : ", ") + std::string(to_string(a));
    shapesac::detail::throw_invalid("unknown table-plane approach '" + name + "' (choose " + choices + " or lmeds)");
}

/// Paper 000's wording of each row (Table 1, "Algorithm for fitting plane").
inline const char* paper_label(TableApproach a) noexcept {
    switch (a) {
        case TableApproach::Baseline: return "Baseline: PROSAC, largest plane";
        case TableApproach::LeastSquares: return "Least squares + constraints";
        case TableApproach::Hough: return "3-D Hough + constraints";
        case TableApproach::Ransac: return "RANSAC + constraints";
        case TableApproach::Mlesac: return "MLESAC + constraints";
        case TableApproach::Msac: return "MSAC + constraints";
        case TableApproach::Prosac: return "PROSAC, constraints inside";
        case TableApproach::ProsacAlgorithm3: return "PROSAC + constraints (Alg. 3)";
        case TableApproach::Lmeds: return "LMedS + constraints (not in Table 1)";
    }
    return "unknown";
}

/// What paper 000 reports for each row (Table 1, MICA set, 800 Kinect frames,
/// Core i5): true table-plane detections (%) and processing time for the 800
/// frames (s). Both PROSAC rows carry the paper's "our approach" numbers.
struct PaperTableRow {
    double true_detection_percent;
    double seconds_for_800_frames;
    double ms_per_frame() const noexcept { return seconds_for_800_frames * 1000.0 / 800.0; }
};

inline PaperTableRow paper000_reported(TableApproach a) noexcept {
    switch (a) {
        case TableApproach::Baseline: return {26.2, 248};
        case TableApproach::LeastSquares: return {89.3, 633};
        case TableApproach::Hough: return {88.4, 1021};
        case TableApproach::Ransac: return {90.7, 376};
        case TableApproach::Mlesac: return {92.9, 308};
        case TableApproach::Msac: return {93.1, 365};
        case TableApproach::Prosac:
        case TableApproach::ProsacAlgorithm3: return {92.6, 275};
        case TableApproach::Lmeds: return {0, 0};  // not in the paper's table
    }
    return {0, 0};
}

}  // namespace shapesac::pipelines
