// shapesac/io/png.hpp — 16-bit grayscale PNG depth frames (and 8-bit RGB
// pictures for example outputs) through libpng; use CMake target shapesac::io.
//
// libpng reports errors by longjmp. Each decoder below keeps all its state in
// a context object owned by the caller and has no C++ object with a
// destructor between setjmp and the libpng calls, so the jump skips nothing;
// the caller turns the recorded message into shapesac::ParseError.
#pragma once

#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/detail/bytes.hpp>

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace shapesac::io {
namespace detail {

struct PngContext {
    const unsigned char* data = nullptr;  // reading
    std::size_t size = 0, pos = 0;
    std::string* out = nullptr;  // writing
    char message[256] = {0};
    bool failed = false;
};

extern "C" inline void shapesac_png_error(png_structp png, png_const_charp msg) {
    auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
    std::snprintf(ctx->message, sizeof ctx->message, "%s", msg ? msg : "libpng error");
    ctx->failed = true;
    png_longjmp(png, 1);
}
extern "C" inline void shapesac_png_warning(png_structp, png_const_charp) {}

extern "C" inline void shapesac_png_read(png_structp png, png_bytep dst, png_size_t n) {
    auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
    if (n > ctx->size - ctx->pos) png_error(png, "unexpected end of data (truncated PNG?)");
    std::memcpy(dst, ctx->data + ctx->pos, n);
    ctx->pos += n;
}

extern "C" inline void shapesac_png_write(png_structp png, png_bytep src, png_size_t n) {
    auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
    ctx->out->append(reinterpret_cast<const char*>(src), n);
}
extern "C" inline void shapesac_png_flush(png_structp) {}

/// What decoding found; `pixels` is sized by the caller-side check.
struct PngDecode {
    png_uint_32 width = 0, height = 0;
    int bit_depth = 0, colour_type = 0;
    std::vector<std::uint16_t>* pixels = nullptr;
    std::vector<png_bytep>* rows = nullptr;
    std::string* wrong_format = nullptr;
};

// Stage 1 reads the header; stage 2 (after the caller checked the size)
// decodes into the rows. Returns false on a libpng error (message in ctx).
inline bool png_decode(PngContext& ctx, PngDecode& d, std::size_t max_pixels) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, shapesac_png_error, shapesac_png_warning);
    if (!png) {
        std::snprintf(ctx.message, sizeof ctx.message, "png_create_read_struct failed");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_read_struct(&png, nullptr, nullptr);
        std::snprintf(ctx.message, sizeof ctx.message, "png_create_info_struct failed");
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        return false;
    }
    png_set_read_fn(png, &ctx, shapesac_png_read);
    png_set_user_limits(png, 1u << 16, 1u << 16);
    png_read_info(png, info);
    d.width = png_get_image_width(png, info);
    d.height = png_get_image_height(png, info);
    d.bit_depth = png_get_bit_depth(png, info);
    d.colour_type = png_get_color_type(png, info);
    if (d.bit_depth != 16 || d.colour_type != PNG_COLOR_TYPE_GRAY) {
        png_destroy_read_struct(&png, &info, nullptr);
        return true;  // the caller reports the format
    }
    if (std::size_t(d.width) * std::size_t(d.height) > max_pixels) {
        png_destroy_read_struct(&png, &info, nullptr);
        d.pixels->clear();
        return true;  // the caller reports the size
    }
    if (host_is_little_endian) png_set_swap(png);  // PNG stores 16-bit samples big-endian
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    if (png_get_rowbytes(png, info) != std::size_t(d.width) * 2) png_error(png, "unexpected row size");
    d.pixels->resize(std::size_t(d.width) * std::size_t(d.height));
    d.rows->resize(d.height);
    for (png_uint_32 r = 0; r < d.height; ++r) (*d.rows)[r] = reinterpret_cast<png_bytep>(d.pixels->data() + std::size_t(r) * d.width);
    png_read_image(png, d.rows->data());
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    return true;
}

inline bool png_encode(PngContext& ctx, int width, int height, int bit_depth, int colour_type, const std::vector<png_bytep>& rows) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, shapesac_png_error, shapesac_png_warning);
    if (!png) return false;
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    png_set_write_fn(png, &ctx, shapesac_png_write, shapesac_png_flush);
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), bit_depth, colour_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    if (bit_depth == 16 && host_is_little_endian) png_set_swap(png);
    png_write_image(png, const_cast<png_bytepp>(rows.data()));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

}  // namespace detail

/// Decodes a 16-bit grayscale PNG held in memory (values as stored: units
/// of the recorder, e.g. mm or TUM's 1/5000 m).
inline DepthImage read_png16_buffer(std::string_view bytes, const std::string& name_for_errors = "<png buffer>") {
    static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() < 8 || std::memcmp(bytes.data(), signature, 8) != 0)
        detail::parse_error_at_byte(name_for_errors, 0, "expected the PNG signature 89 50 4E 47 0D 0A 1A 0A (not a PNG file)");
    detail::PngContext ctx;
    ctx.data = reinterpret_cast<const unsigned char*>(bytes.data());
    ctx.size = bytes.size();
    DepthImage img;
    std::vector<png_bytep> rows;
    detail::PngDecode d;
    d.pixels = &img.pixels;
    d.rows = &rows;
    // Deflate expands at most ~1032:1; a header claiming more pixels than
    // the file can hold is refused before allocating for them.
    const std::size_t max_pixels = bytes.size() * 1032 / 2 + 4096;
    if (!detail::png_decode(ctx, d, max_pixels))
        detail::parse_error_at_byte(name_for_errors, ctx.pos, std::string("libpng: ") + ctx.message);
    if (d.bit_depth != 16 || d.colour_type != PNG_COLOR_TYPE_GRAY)
        detail::parse_error_at_byte(name_for_errors, 16, "expected a 16-bit grayscale PNG (depth), got bit depth " + std::to_string(d.bit_depth) +
                                                             ", colour type " + std::to_string(d.colour_type));
    if (img.pixels.empty())
        detail::parse_error_at_byte(name_for_errors, 16, "image of " + std::to_string(d.width) + " x " + std::to_string(d.height) +
                                                             " pixels cannot be held in " + std::to_string(bytes.size()) + " bytes of PNG");
    img.width = int(d.width);
    img.height = int(d.height);
    return img;
}

inline DepthImage read_png16(const std::filesystem::path& file) { return read_png16_buffer(detail::read_file_bytes(file), file.string()); }

/// 16-bit grayscale PNG bytes of `img`.
inline std::string encode_png16(const DepthImage& img) {
    detail::check_depth_image(img, "write_png16");
    std::string out;
    detail::PngContext ctx;
    ctx.out = &out;
    std::vector<png_bytep> rows(static_cast<std::size_t>(img.height));
    for (int r = 0; r < img.height; ++r)
        rows[std::size_t(r)] = reinterpret_cast<png_bytep>(const_cast<std::uint16_t*>(img.pixels.data()) + std::size_t(r) * std::size_t(img.width));
    if (!detail::png_encode(ctx, img.width, img.height, 16, PNG_COLOR_TYPE_GRAY, rows))
        throw std::runtime_error(std::string("shapesac: write_png16: libpng: ") + ctx.message);
    return out;
}

inline void write_png16(const std::filesystem::path& file, const DepthImage& img) { detail::write_file_bytes(file, encode_png16(img)); }

/// 8-bit RGB PNG bytes; `rgb` holds width * height * 3 bytes, row-major.
inline std::string encode_png_rgb(int width, int height, const std::vector<std::uint8_t>& rgb) {
    if (width <= 0 || height <= 0 || rgb.size() != std::size_t(width) * std::size_t(height) * 3)
        shapesac::detail::throw_invalid("write_png_rgb: need width > 0, height > 0 and width * height * 3 bytes (got " + std::to_string(width) +
                                        " x " + std::to_string(height) + ", " + std::to_string(rgb.size()) + " bytes)");
    std::string out;
    detail::PngContext ctx;
    ctx.out = &out;
    std::vector<png_bytep> rows(static_cast<std::size_t>(height));
    for (int r = 0; r < height; ++r) rows[std::size_t(r)] = const_cast<png_bytep>(rgb.data() + std::size_t(r) * std::size_t(width) * 3);
    if (!detail::png_encode(ctx, width, height, 8, PNG_COLOR_TYPE_RGB, rows))
        throw std::runtime_error(std::string("shapesac: write_png_rgb: libpng: ") + ctx.message);
    return out;
}

inline void write_png_rgb(const std::filesystem::path& file, int width, int height, const std::vector<std::uint8_t>& rgb) {
    detail::write_file_bytes(file, encode_png_rgb(width, height, rgb));
}

}  // namespace shapesac::io
