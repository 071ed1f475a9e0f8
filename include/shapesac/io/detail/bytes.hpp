// shapesac/io/detail/bytes.hpp — shared plumbing of the file readers: whole-file
// loading, ParseError messages, scalar types and byte order, number parsing.
// Header-only; links nothing (the readers that include it say what they link).
#pragma once

#include <shapesac/core/error.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace shapesac::io::detail {

// ---- errors -----------------------------------------------------------------

/// "shapesac: <name>: byte <offset>: <what>" — every reader names the file,
/// where it stopped and what it expected.
[[noreturn]] inline void parse_error_at_byte(const std::string& name, std::uint64_t offset, const std::string& what) {
    throw ParseError("shapesac: " + name + ": byte " + std::to_string(offset) + ": " + what);
}
[[noreturn]] inline void parse_error_at_line(const std::string& name, std::uint64_t line, const std::string& what) {
    throw ParseError("shapesac: " + name + ": line " + std::to_string(line) + ": " + what);
}
[[noreturn]] inline void parse_error(const std::string& name, const std::string& what) {
    throw ParseError("shapesac: " + name + ": " + what);
}

/// Printable excerpt of untrusted text for error messages (bounded, no control bytes).
inline std::string quote(std::string_view s) {
    std::string out = "'";
    for (std::size_t i = 0; i < s.size() && i < 40; ++i) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        out += (c >= 32 && c < 127) ? char(c) : '?';
    }
    if (s.size() > 40) out += "...";
    return out + "'";
}

// ---- files ------------------------------------------------------------------

inline std::string read_file_bytes(const std::filesystem::path& file) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec))
        throw ParseError("shapesac: " + file.string() + (std::filesystem::exists(file, ec) ? ": not a regular file" : ": no such file"));
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ParseError("shapesac: " + file.string() + ": cannot open the file for reading");
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size < 0) throw ParseError("shapesac: " + file.string() + ": cannot determine the file size");
    in.seekg(0, std::ios::beg);
    std::string bytes(static_cast<std::size_t>(size), '\0');
    if (size > 0 && !in.read(bytes.data(), size)) throw ParseError("shapesac: " + file.string() + ": read failed");
    return bytes;
}

/// Writes `bytes` to `file`; a writer's failure is the caller's environment, not
/// its data, so it throws std::runtime_error.
inline void write_file_bytes(const std::filesystem::path& file, std::string_view bytes) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("shapesac: " + file.string() + ": cannot open the file for writing");
    out.write(bytes.data(), std::streamsize(bytes.size()));
    if (!out) throw std::runtime_error("shapesac: " + file.string() + ": write failed");
}

// ---- scalars and byte order -------------------------------------------------

#if defined(__BYTE_ORDER__) && defined(__ORDER_BIG_ENDIAN__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
inline constexpr bool host_is_little_endian = false;
#else
inline constexpr bool host_is_little_endian = true;
#endif

/// The scalar types PCD (I/U/F + SIZE), PLY and PointCloud2 can declare.
enum class Scalar : std::uint8_t { I8, U8, I16, U16, I32, U32, I64, U64, F32, F64 };

constexpr std::size_t scalar_size(Scalar s) {
    switch (s) {
        case Scalar::I8: case Scalar::U8: return 1;
        case Scalar::I16: case Scalar::U16: return 2;
        case Scalar::I32: case Scalar::U32: case Scalar::F32: return 4;
        default: return 8;
    }
}
constexpr bool scalar_is_float(Scalar s) { return s == Scalar::F32 || s == Scalar::F64; }
constexpr bool scalar_is_signed(Scalar s) {
    return s == Scalar::I8 || s == Scalar::I16 || s == Scalar::I32 || s == Scalar::I64 || scalar_is_float(s);
}

template <class T>
inline T byteswap(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    std::memcpy(&v, b, sizeof(T));
    return v;
}

template <class T>
inline T load(const unsigned char* p, bool swap) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return swap ? byteswap(v) : v;
}

template <class T>
inline void store(unsigned char* p, T v, bool swap) {
    if (swap) v = byteswap(v);
    std::memcpy(p, &v, sizeof(T));
}

/// Numeric conversion without undefined behaviour: float -> integer saturates
/// (NaN -> 0), double -> float overflows to +-inf as IEEE does.
template <class Out, class In>
inline Out convert(In v) {
    if constexpr (std::is_integral_v<Out> && std::is_floating_point_v<In>) {
        if (!(v >= In(0)) && std::is_unsigned_v<Out>) return Out(0);
        if (std::isnan(v)) return Out(0);
        if (v >= In(std::numeric_limits<Out>::max())) return std::numeric_limits<Out>::max();
        if (v <= In(std::numeric_limits<Out>::lowest())) return std::numeric_limits<Out>::lowest();
        return static_cast<Out>(v);
    } else if constexpr (std::is_same_v<Out, float> && std::is_same_v<In, double>) {
        if (std::isfinite(v) && std::fabs(v) > double(std::numeric_limits<float>::max()))
            return v > 0 ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
        return static_cast<float>(v);
    } else if constexpr (std::is_integral_v<Out> && std::is_integral_v<In>) {
        // Saturate (a negative label becomes 0, a 64-bit value the 32-bit max).
        if constexpr (std::is_signed_v<In>) {
            if (v < 0) {
                if constexpr (std::is_unsigned_v<Out>) return Out(0);
                else if (std::int64_t(v) < std::int64_t(std::numeric_limits<Out>::lowest())) return std::numeric_limits<Out>::lowest();
                return static_cast<Out>(v);
            }
        }
        if (std::uint64_t(v) > std::uint64_t(std::numeric_limits<Out>::max())) return std::numeric_limits<Out>::max();
        return static_cast<Out>(v);
    } else {
        return static_cast<Out>(v);
    }
}

template <class Out, class T>
inline void extract_typed(const unsigned char* base, std::size_t stride, std::size_t n, bool swap, Out* out) {
    if constexpr (std::is_same_v<Out, T>) {
        if (!swap && stride == sizeof(T)) {
            if (n) std::memcpy(out, base, n * sizeof(T));
            return;
        }
    }
    for (std::size_t i = 0; i < n; ++i) out[i] = convert<Out>(load<T>(base + i * stride, swap));
}

/// Copies n values of type `type`, `stride` bytes apart from `base`, into
/// `out` converted to Out. One switch per column keeps the inner loop tight.
template <class Out>
inline void extract(const unsigned char* base, std::size_t stride, std::size_t n, Scalar type, bool swap, Out* out) {
    switch (type) {
        case Scalar::I8: return extract_typed<Out, std::int8_t>(base, stride, n, swap, out);
        case Scalar::U8: return extract_typed<Out, std::uint8_t>(base, stride, n, swap, out);
        case Scalar::I16: return extract_typed<Out, std::int16_t>(base, stride, n, swap, out);
        case Scalar::U16: return extract_typed<Out, std::uint16_t>(base, stride, n, swap, out);
        case Scalar::I32: return extract_typed<Out, std::int32_t>(base, stride, n, swap, out);
        case Scalar::U32: return extract_typed<Out, std::uint32_t>(base, stride, n, swap, out);
        case Scalar::I64: return extract_typed<Out, std::int64_t>(base, stride, n, swap, out);
        case Scalar::U64: return extract_typed<Out, std::uint64_t>(base, stride, n, swap, out);
        case Scalar::F32: return extract_typed<Out, float>(base, stride, n, swap, out);
        case Scalar::F64: return extract_typed<Out, double>(base, stride, n, swap, out);
    }
}

/// One value as double (per-element paths: PLY elements with lists).
inline double load_as_double(const unsigned char* p, Scalar type, bool swap) {
    double v = 0;
    extract<double>(p, 0, 1, type, swap, &v);
    return v;
}

// ---- text -------------------------------------------------------------------

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

/// Parses a whole token as a double ("nan", "inf", exponents; a leading '+').
inline bool parse_double(std::string_view tok, double& out) {
    if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
    if (tok.empty()) return false;
    const char* end = tok.data() + tok.size();
    const auto r = std::from_chars(tok.data(), end, out);
    if (r.ptr != end) return false;
    if (r.ec == std::errc::result_out_of_range) {
        // Underflow (1e-400) or overflow (1e400): from_chars leaves `out`
        // untouched, strtod gives the IEEE answer (0 or +-inf).
        const std::string copy(tok);
        out = std::strtod(copy.c_str(), nullptr);
        return true;
    }
    return r.ec == std::errc();
}

template <class Int>
inline bool parse_integer(std::string_view tok, Int& out) {
    if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
    if (tok.empty()) return false;
    const char* end = tok.data() + tok.size();
    const auto r = std::from_chars(tok.data(), end, out);
    return r.ec == std::errc() && r.ptr == end;
}

/// Shortest text that reads back to the same float (std::to_chars).
template <class T>
inline void append_number(std::string& s, T v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
}

/// Splits `line` at whitespace into `out` (views into `line`).
template <class Vec>
inline void split_tokens(std::string_view line, Vec& out) {
    out.clear();
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        const std::size_t start = i;
        while (i < line.size() && !is_space(line[i])) ++i;
        if (i > start) out.push_back(line.substr(start, i - start));
    }
}

}  // namespace shapesac::io::detail
