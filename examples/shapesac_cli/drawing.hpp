// drawing.hpp — --output: the result painted over the input.
//
// FILE.png: camera-like organized inputs (depth images, organized PCD; not
// LiDAR range grids, wider than 4:1) are drawn on their own pixel grid, grey by range (near is bright), with the labelled points in
// their class colours — the table (and any fitted plane) red as in the
// papers' figures, cups (cylinders) green, boxes (cuboids) blue. Unorganized
// clouds are drawn in an orthographic projection along their thinnest
// principal axis (a top view of a ground scan).
// FILE.ply: the cloud with an RGBA colour and a label per point (0 = none,
// 1 = table / plane, 2.. = objects in the order of the JSON).
#pragma once

#include "input_loading.hpp"

#include <shapesac/core/types.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace shapesac::cli {

/// Other: an object that is neither (the unidentified objects of `objects`).
enum class PointClass : std::uint8_t { None = 0, Plane = 1, Cylinder = 2, Box = 3, Other = 4 };

/// What the drawing shows, one entry per point of the input cloud.
struct Overlay {
    std::vector<PointClass> classes;
    std::vector<std::uint32_t> labels;

    explicit Overlay(Index points = 0) : classes(std::size_t(points), PointClass::None), labels(std::size_t(points), 0) {}
    /// Marks `indices` (into the input cloud); out-of-range indices are ignored.
    void mark(const std::vector<Index>& indices, PointClass c, std::uint32_t label);
};

/// Writes FILE.png or FILE.ply (by extension) for `input`.
void write_output(const std::string& path, const LoadedInput& input, const Overlay& overlay);

}  // namespace shapesac::cli
