// shapesac/eval/timing_summary.hpp — median and percentiles of per-frame times.
//
// Percentiles interpolate linearly between order statistics (Hyndman & Fan
// 1996, definition 7; NumPy's default), so a summary compares with the usual tools.
#pragma once

#include <shapesac/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace shapesac::eval {

/// The q-quantile (q in [0, 1]) of `values` (any order; copied and sorted).
inline double percentile(std::vector<double> values, double q) {
    if (!(q >= 0.0 && q <= 1.0)) shapesac::detail::throw_invalid("percentile q must be in [0, 1] (got " + std::to_string(q) + ")");
    if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
    for (double v : values)
        if (!std::isfinite(v)) shapesac::detail::throw_invalid("percentile values must be finite");
    std::sort(values.begin(), values.end());
    const double h = q * double(values.size() - 1);
    const std::size_t lo = std::size_t(std::floor(h));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (h - double(lo)) * (values[hi] - values[lo]);
}

struct TimingSummary {
    std::size_t count = 0;
    double mean = std::numeric_limits<double>::quiet_NaN();
    double stddev = std::numeric_limits<double>::quiet_NaN();  // sample standard deviation (n - 1)
    double min = std::numeric_limits<double>::quiet_NaN();
    double median = std::numeric_limits<double>::quiet_NaN();
    double p90 = std::numeric_limits<double>::quiet_NaN();
    double p95 = std::numeric_limits<double>::quiet_NaN();
    double p99 = std::numeric_limits<double>::quiet_NaN();
    double max = std::numeric_limits<double>::quiet_NaN();
};

/// Summary of samples in any unit (the unit is kept: pass milliseconds, get milliseconds).
inline TimingSummary summarize_timings(const std::vector<double>& samples) {
    TimingSummary s;
    s.count = samples.size();
    if (samples.empty()) return s;
    std::vector<double> v = samples;
    for (double x : v)
        if (!std::isfinite(x)) shapesac::detail::throw_invalid("timing samples must be finite");
    std::sort(v.begin(), v.end());
    double sum = 0;
    for (double x : v) sum += x;
    s.mean = sum / double(v.size());
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.stddev = v.size() > 1 ? std::sqrt(ss / double(v.size() - 1)) : 0.0;
    s.min = v.front();
    s.max = v.back();
    s.median = percentile(v, 0.5);
    s.p90 = percentile(v, 0.9);
    s.p95 = percentile(v, 0.95);
    s.p99 = percentile(v, 0.99);
    return s;
}

}  // namespace shapesac::eval
