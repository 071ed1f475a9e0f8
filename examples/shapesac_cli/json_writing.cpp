#include "json_writing.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>

namespace shapesac::cli {

nlohmann::json number_json(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json vec_json(const Eigen::Vector3d& v) { return nlohmann::json::array({number_json(v.x()), number_json(v.y()), number_json(v.z())}); }

nlohmann::json matrix_json(const Eigen::Matrix3d& m) {
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rows.push_back(vec_json(Eigen::Vector3d(m.row(r).transpose())));
    return rows;
}

nlohmann::json plane_json(const Plane<float>& plane) {
    return {{"normal", vec_json(plane.normal())}, {"offset", number_json(double(plane.offset()))}};
}

void print_json_line(const nlohmann::json& doc) {
    // Invalid UTF-8 in a file name is replaced, never thrown on.
    std::cout << doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n' << std::flush;
}

std::string format_vector(const nlohmann::json& v, int decimals) {
    std::string s = "(";
    for (std::size_t k = 0; k < v.size(); ++k) {
        if (k) s += ' ';
        if (v[k].is_number()) {
            char buf[48];
            std::snprintf(buf, sizeof buf, "%+.*f", decimals, v[k].get<double>());
            s += buf;
        } else {
            s += '-';
        }
    }
    return s + ")";
}

}  // namespace shapesac::cli
