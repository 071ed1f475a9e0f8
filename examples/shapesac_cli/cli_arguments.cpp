#include "cli_arguments.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace shapesac::cli {

std::vector<double> parse_numbers(const std::string& text, std::size_t count, const std::string& flag) {
    std::vector<double> values;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        const char* begin = item.c_str();
        char* end = nullptr;
        const double v = std::strtod(begin, &end);
        while (end && *end && std::isspace(static_cast<unsigned char>(*end))) ++end;
        if (end == begin || (end && *end) || !std::isfinite(v))
            throw UsageError(flag + ": '" + item + "' is not a finite number (expected " + std::to_string(count) + " comma-separated numbers)");
        values.push_back(v);
    }
    if (!text.empty() && text.back() == ',') values.push_back(std::nan(""));  // "1,2," has an empty last item
    if (values.size() != count || !std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); }))
        throw UsageError(flag + ": expected " + std::to_string(count) + " comma-separated numbers, got '" + text + "'");
    return values;
}

Eigen::Vector3d parse_vector3(const std::string& text, const std::string& flag) {
    const auto v = parse_numbers(text, 3, flag);
    return {v[0], v[1], v[2]};
}

Eigen::Vector3d parse_direction(const std::string& text, const std::string& flag) {
    const Eigen::Vector3d v = parse_vector3(text, flag);
    if (!(v.norm() > 0)) throw UsageError(flag + ": the direction must be non-zero (got '" + text + "')");
    return v.normalized();
}

io::PinholeIntrinsics InputOptions::intrinsics() const {
    io::PinholeIntrinsics k;  // Kinect v1 (TUM / OpenNI)
    if (intrinsics_text.empty()) return k;
    const auto v = parse_numbers(intrinsics_text, 4, "--intrinsics");
    if (!(v[0] > 0 && v[1] > 0)) throw UsageError("--intrinsics: fx and fy must be > 0 (got '" + intrinsics_text + "')");
    k.fx = v[0];
    k.fy = v[1];
    k.cx = v[2];
    k.cy = v[3];
    return k;
}

std::string InputOptions::output_for(const std::string& input, std::size_t n_inputs) const {
    if (output.empty() || n_inputs <= 1) return output;
    const std::filesystem::path out(output);
    const std::string name = out.stem().string() + "-" + std::filesystem::path(input).stem().string() + out.extension().string();
    return (out.parent_path() / name).string();
}

void InputOptions::validate() const {
    if (!output.empty()) {
        const std::string ext = lower_extension(output);
        if (ext != ".png" && ext != ".ply")
            throw UsageError("--output: '" + output + "' must end in .png (a picture) or .ply (the cloud coloured by label)");
    }
    (void)intrinsics();
    if (!(depth_scale > 0) || !std::isfinite(depth_scale))
        throw UsageError("--depth-scale: must be a finite number of metres per depth unit > 0 (got " + std::to_string(depth_scale) + ")");
}

void add_input_options(CLI::App& app, InputOptions& options) {
    app.add_option("INPUT", options.inputs, "PCD, PLY, KITTI .bin, or 16-bit PNG/PGM depth image (one or more)")->required();
    app.add_flag("--json", options.json, "print one JSON document per input (one line each) instead of a summary");
    app.add_option("--output", options.output, "draw the result: FILE.png over the depth image, FILE.ply the cloud coloured by label");
    app.add_option("--intrinsics", options.intrinsics_text, "depth images: FX,FY,CX,CY in pixels (default Kinect v1: 525,525,319.5,239.5)");
    app.add_option("--depth-scale", options.depth_scale, "depth images: metres per depth unit (default 0.001, millimetres)");
}

}  // namespace shapesac::cli
