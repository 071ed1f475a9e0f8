#include "json_writing.hpp"

#include <cstdio>
#include <iostream>

namespace shapesac::cli {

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
