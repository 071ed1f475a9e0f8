// shapesac/core/error.hpp — the library's exception types.
//
// Bad *input* (NaN points where none are allowed, a negative threshold, a
// confidence outside (0, 1)) throws InvalidArgument naming the parameter or
// defect. Estimation that simply finds nothing is *not* an error: it returns a
// Result whose stop_reason says why (see result.hpp).
#pragma once

#include <stdexcept>
#include <string>

namespace shapesac {

/// A parameter or an input violates the documented contract. The message names
/// the parameter and the defect, e.g. "threshold must be > 0 (got -0.01)".
class InvalidArgument : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

/// A file or buffer could not be parsed. Readers in shapesac::io throw this
/// with the file name, the byte offset or line, and what was expected.
class ParseError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

namespace detail {

[[noreturn]] inline void throw_invalid(const std::string& what) { throw InvalidArgument("shapesac: " + what); }

/// Throws InvalidArgument("<name> must be <rule> (got <value>)") unless ok.
template <class V>
inline void require(bool ok, const char* name, const char* rule, const V& value) {
    if (!ok) throw_invalid(std::string(name) + " must be " + rule + " (got " + std::to_string(value) + ")");
}

}  // namespace detail
}  // namespace shapesac
