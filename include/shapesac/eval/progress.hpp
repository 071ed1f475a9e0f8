// shapesac/eval/progress.hpp — the progress bar the evaluation runs print on
// stderr (the tables go to stdout, so a redirected table stays clean).
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>

namespace shapesac::eval {

/// Redraws "[#####     ] done/total unit" on one line of `out`; ends the line
/// when done == total.
inline void print_progress(std::size_t done, std::size_t total, const char* unit = "", std::FILE* out = stderr) {
    constexpr int width = 40;
    const int filled = total ? int(double(width) * double(done) / double(total)) : width;
    std::fprintf(out, "\r[%-*s] %zu/%zu%s%s", width, std::string(std::size_t(filled), '#').c_str(), done, total, *unit ? " " : "", unit);
    if (done == total) std::fprintf(out, "\n");
    std::fflush(out);
}

}  // namespace shapesac::eval
