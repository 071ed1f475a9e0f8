// shapesac/io/pgm.hpp — 16-bit PGM (Netpbm P5, and P2 ascii for reading)
// depth frames. Links nothing (header-only); part of CMake target shapesac::io.
//
// Netpbm stores samples above 255 as two bytes, most significant first; a
// maxval of 255 or less means one byte per sample (read, widened to 16 bits).
#pragma once

#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/detail/bytes.hpp>

#include <filesystem>
#include <string>
#include <string_view>

namespace shapesac::io {

/// Decodes a PGM held in memory; `name_for_errors` names it in messages.
inline DepthImage read_pgm16_buffer(std::string_view bytes, const std::string& name_for_errors = "<pgm buffer>") {
    using namespace detail;
    const std::string& name = name_for_errors;
    if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2'))
        parse_error_at_byte(name, 0, "expected the PGM magic 'P5' or 'P2', got " + quote(bytes.substr(0, 2)) + " (not a PGM file)");
    const bool ascii = bytes[1] == '2';
    std::size_t pos = 2;
    // Header token: skips whitespace and '#' comments to the end of their line.
    auto token = [&](const char* what) -> std::uint64_t {
        for (;;) {
            while (pos < bytes.size() && is_space(bytes[pos])) ++pos;
            if (pos < bytes.size() && bytes[pos] == '#') {
                while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
                continue;
            }
            break;
        }
        const std::size_t start = pos;
        while (pos < bytes.size() && !is_space(bytes[pos]) && bytes[pos] != '#') ++pos;
        std::uint64_t v = 0;
        if (!parse_integer(bytes.substr(start, pos - start), v))
            parse_error_at_byte(name, start, std::string("expected ") + what + " (a non-negative integer), got " + quote(bytes.substr(start, pos - start)));
        return v;
    };
    const std::uint64_t width = token("the width"), height = token("the height"), maxval = token("the maxval");
    if (width == 0 || height == 0 || width > (1u << 16) || height > (1u << 16))
        parse_error_at_byte(name, pos, "width and height must be in 1..65536 (got " + std::to_string(width) + " x " + std::to_string(height) + ")");
    if (maxval == 0 || maxval > 65535) parse_error_at_byte(name, pos, "maxval must be in 1..65535 (got " + std::to_string(maxval) + ")");
    const std::uint64_t n = width * height;
    DepthImage img;
    if (ascii) {
        if (n > (bytes.size() - pos + 1) / 2)
            parse_error_at_byte(name, pos, std::to_string(n) + " ascii samples cannot fit in the " + std::to_string(bytes.size() - pos) + " bytes left (truncated?)");
        img.pixels.resize(std::size_t(n));
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint64_t v = token("a sample");
            if (v > maxval) parse_error_at_byte(name, pos, "sample " + std::to_string(v) + " exceeds maxval " + std::to_string(maxval));
            img.pixels[i] = std::uint16_t(v);
        }
    } else {
        if (pos >= bytes.size() || !is_space(bytes[pos])) parse_error_at_byte(name, pos, "expected one whitespace byte after maxval");
        ++pos;  // exactly one whitespace byte separates the header from the samples
        const std::size_t bps = maxval > 255 ? 2 : 1;
        if (n * bps > bytes.size() - pos)
            parse_error_at_byte(name, pos, std::to_string(width) + " x " + std::to_string(height) + " samples of " + std::to_string(bps) + " bytes need " +
                                               std::to_string(n * bps) + " bytes, " + std::to_string(bytes.size() - pos) + " remain (truncated?)");
        img.pixels.resize(std::size_t(n));
        const auto* p = reinterpret_cast<const unsigned char*>(bytes.data()) + pos;
        if (bps == 2) extract(p, 2, std::size_t(n), Scalar::U16, host_is_little_endian, img.pixels.data());
        else extract(p, 1, std::size_t(n), Scalar::U8, false, img.pixels.data());
    }
    img.width = int(width);
    img.height = int(height);
    return img;
}

inline DepthImage read_pgm16(const std::filesystem::path& file) { return read_pgm16_buffer(detail::read_file_bytes(file), file.string()); }

/// Binary P5 bytes with maxval 65535 (two bytes per sample, big-endian).
inline std::string encode_pgm16(const DepthImage& img) {
    detail::check_depth_image(img, "write_pgm16");
    std::string s = "P5\n" + std::to_string(img.width) + " " + std::to_string(img.height) + "\n65535\n";
    const std::size_t start = s.size();
    s.resize(start + img.pixels.size() * 2);
    auto* d = reinterpret_cast<unsigned char*>(s.data()) + start;
    for (std::size_t i = 0; i < img.pixels.size(); ++i) detail::store(d + 2 * i, img.pixels[i], detail::host_is_little_endian);
    return s;
}

inline void write_pgm16(const std::filesystem::path& file, const DepthImage& img) { detail::write_file_bytes(file, encode_pgm16(img)); }

}  // namespace shapesac::io
