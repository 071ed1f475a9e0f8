// shapesac/io/pcd.hpp — PCD (Point Cloud Data, PCL's format) reader and writer.
// Links liblzf (DATA binary_compressed); use CMake target shapesac::io.
//
// Reads DATA ascii, binary and binary_compressed with any field set
// (FIELDS/SIZE/TYPE/COUNT, COUNT > 1 and padding included): x y z are
// required; normal_x/y/z become the cloud's normals; rgb (float bits) or rgba
// (uint32), label, intensity and curvature go to PointFields; every other
// field is skipped. HEIGHT > 1 gives an organized cloud. Malformed input
// throws shapesac::ParseError naming the file, the line or byte offset and
// what was expected; no allocation is sized from the header before it is
// checked against the bytes actually present.
#pragma once

#include <shapesac/io/cloud_data.hpp>
#include <shapesac/io/detail/bytes.hpp>

#include <lzf.h>

#include <array>
#include <cerrno>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace shapesac::io {

enum class PcdEncoding { Ascii, Binary, BinaryCompressed };

namespace detail {

struct PcdField {
    std::string name;
    Scalar type = Scalar::F32;
    std::size_t count = 1;
    std::size_t offset = 0;  // byte offset inside one point record
    std::size_t bytes() const { return scalar_size(type) * count; }
};

struct PcdHeader {
    std::vector<PcdField> fields;
    std::size_t point_size = 0;
    std::uint64_t width = 0, height = 1, points = 0;
    std::array<float, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};
    PcdEncoding encoding = PcdEncoding::Ascii;
    std::size_t data_offset = 0;  // first byte after the DATA line
    std::uint64_t data_line = 0;  // line number of the DATA line
};

inline std::optional<Scalar> pcd_scalar(char type, std::uint64_t size) {
    switch (type) {
        case 'I': return size == 1 ? Scalar::I8 : size == 2 ? Scalar::I16 : size == 4 ? Scalar::I32 : size == 8 ? Scalar::I64 : std::optional<Scalar>();
        case 'U': return size == 1 ? Scalar::U8 : size == 2 ? Scalar::U16 : size == 4 ? Scalar::U32 : size == 8 ? Scalar::U64 : std::optional<Scalar>();
        case 'F': return size == 4 ? Scalar::F32 : size == 8 ? Scalar::F64 : std::optional<Scalar>();
        default: return std::nullopt;
    }
}

inline char pcd_type_letter(Scalar s) { return scalar_is_float(s) ? 'F' : scalar_is_signed(s) ? 'I' : 'U'; }

/// What the header's lines said, before the record layout is derived.
struct PcdHeaderLines {
    std::vector<std::uint64_t> sizes, counts;
    std::vector<char> types;
    bool have_fields = false, have_width = false, have_points = false, have_size = false, have_type = false, have_data = false,
         have_count = false;
};

/// One header line (tokens `tok`, line `line_no`, the next line at `pos`)
/// into `h` and `raw`; throws on an unknown keyword or a malformed value.
inline void parse_pcd_header_line(const std::vector<std::string_view>& tok, std::size_t pos, std::uint64_t line_no, const std::string& name,
                                  PcdHeader& h, PcdHeaderLines& raw) {
    const std::string_view key = tok[0];
    auto fail = [&](const std::string& what) { parse_error_at_line(name, line_no, what); };
    auto parse_uints = [&](std::vector<std::uint64_t>& out, const char* what) {
        out.clear();
        for (std::size_t i = 1; i < tok.size(); ++i) {
            std::uint64_t v = 0;
            if (!parse_integer(tok[i], v))
                fail(std::string(what) + ": expected a non-negative integer, got " + quote(tok[i]));
            out.push_back(v);
        }
    };
    auto parse_one = [&](const char* what) {
        std::vector<std::uint64_t> v;
        parse_uints(v, what);
        if (v.size() != 1) fail(std::string(what) + ": expected one non-negative integer, got " + std::to_string(v.size()) + " values");
        return v[0];
    };
    if (key == "VERSION") {
        return;
    } else if (key == "FIELDS" || key == "COLUMNS") {
        h.fields.clear();
        for (std::size_t i = 1; i < tok.size(); ++i) h.fields.push_back({std::string(tok[i]), Scalar::F32, 1, 0});
        if (h.fields.empty()) fail("FIELDS: expected at least one field name");
        raw.have_fields = true;
    } else if (key == "SIZE") {
        parse_uints(raw.sizes, "SIZE");
        raw.have_size = true;
    } else if (key == "TYPE") {
        raw.types.clear();
        for (std::size_t i = 1; i < tok.size(); ++i) {
            if (tok[i].size() != 1) fail("TYPE: expected I, U or F, got " + quote(tok[i]));
            raw.types.push_back(tok[i][0]);
        }
        raw.have_type = true;
    } else if (key == "COUNT") {
        parse_uints(raw.counts, "COUNT");
        raw.have_count = true;
    } else if (key == "WIDTH") {
        h.width = parse_one("WIDTH");
        raw.have_width = true;
    } else if (key == "HEIGHT") {
        h.height = parse_one("HEIGHT");
    } else if (key == "POINTS") {
        h.points = parse_one("POINTS");
        raw.have_points = true;
    } else if (key == "VIEWPOINT") {
        if (tok.size() != 8) fail("VIEWPOINT: expected 7 numbers (tx ty tz qw qx qy qz), got " + std::to_string(tok.size() - 1));
        for (std::size_t i = 0; i < 7; ++i) {
            double v = 0;
            if (!parse_double(tok[i + 1], v) || !std::isfinite(v)) fail("VIEWPOINT: expected a finite number, got " + quote(tok[i + 1]));
            h.viewpoint[i] = convert<float>(v);
        }
    } else if (key == "DATA") {
        if (tok.size() != 2) fail("DATA: expected ascii, binary or binary_compressed");
        if (tok[1] == "ascii") h.encoding = PcdEncoding::Ascii;
        else if (tok[1] == "binary") h.encoding = PcdEncoding::Binary;
        else if (tok[1] == "binary_compressed") h.encoding = PcdEncoding::BinaryCompressed;
        else fail("DATA: expected ascii, binary or binary_compressed, got " + quote(tok[1]));
        raw.have_data = true;
        h.data_offset = pos;
        h.data_line = line_no;
    } else {
        fail("expected a PCD header keyword (VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA), got " +
             quote(key) + (line_no == 1 ? " (is this a PCD file?)" : ""));
    }
}

/// The fields' types, counts and byte offsets in a record, and the record size.
inline void pcd_record_layout(const PcdHeaderLines& raw, const std::string& name, std::uint64_t at, PcdHeader& h) {
    const std::size_t nf = h.fields.size();
    if (raw.sizes.size() != nf || raw.types.size() != nf || (raw.have_count && raw.counts.size() != nf))
        parse_error_at_line(name, at, "FIELDS lists " + std::to_string(nf) + " fields but SIZE has " + std::to_string(raw.sizes.size()) +
                                          ", TYPE " + std::to_string(raw.types.size()) +
                                          (raw.have_count ? ", COUNT " + std::to_string(raw.counts.size()) : std::string()));
    std::uint64_t offset = 0;
    for (std::size_t i = 0; i < nf; ++i) {
        auto& f = h.fields[i];
        const auto type = pcd_scalar(raw.types[i], raw.sizes[i]);
        if (!type)
            parse_error_at_line(name, at, "field " + quote(f.name) + ": unknown TYPE " + std::string(1, raw.types[i]) + " with SIZE " +
                                              std::to_string(raw.sizes[i]) + " (expected I/U with 1, 2, 4, 8 or F with 4, 8)");
        f.type = *type;
        const std::uint64_t count = raw.have_count ? raw.counts[i] : 1;
        if (count == 0 || count > (1u << 20)) parse_error_at_line(name, at, "field " + quote(f.name) + ": COUNT must be in 1..2^20 (got " + std::to_string(count) + ")");
        f.count = std::size_t(count);
        f.offset = std::size_t(offset);
        offset += raw.sizes[i] * count;
    }
    if (offset > (std::uint64_t(1) << 31)) parse_error_at_line(name, at, "a point record of " + std::to_string(offset) + " bytes is too large");
    h.point_size = std::size_t(offset);
}

/// WIDTH, HEIGHT and POINTS within range and consistent (POINTS defaults to
/// WIDTH x HEIGHT).
inline void check_pcd_dimensions(bool have_points, const std::string& name, std::uint64_t at, PcdHeader& h) {
    constexpr std::uint64_t max_dim = std::uint64_t(std::numeric_limits<std::int32_t>::max());
    if (h.width > max_dim || h.height > max_dim || h.height == 0)
        parse_error_at_line(name, at, "WIDTH and HEIGHT must be in 0..2^31-1 and HEIGHT >= 1 (got " + std::to_string(h.width) + " x " + std::to_string(h.height) + ")");
    const std::uint64_t grid = h.width * h.height;
    if (!have_points) h.points = grid;
    if (h.points != grid)
        parse_error_at_line(name, at, "POINTS " + std::to_string(h.points) + " disagrees with WIDTH x HEIGHT = " + std::to_string(h.width) + " x " +
                                          std::to_string(h.height) + " = " + std::to_string(grid));
    if (h.points > max_dim) parse_error_at_line(name, at, "POINTS " + std::to_string(h.points) + " exceeds 2^31-1");
}

inline PcdHeader parse_pcd_header(std::string_view bytes, const std::string& name) {
    PcdHeader h;
    PcdHeaderLines raw;
    std::vector<std::string_view> tok;
    std::size_t pos = 0;
    std::uint64_t line_no = 0;
    while (pos < bytes.size() && !raw.have_data) {
        const std::size_t eol = bytes.find('\n', pos);
        const std::size_t end = eol == std::string_view::npos ? bytes.size() : eol;
        const std::string_view line = bytes.substr(pos, end - pos);
        ++line_no;
        pos = eol == std::string_view::npos ? bytes.size() : eol + 1;
        split_tokens(line, tok);
        if (tok.empty() || tok[0].front() == '#') continue;
        parse_pcd_header_line(tok, pos, line_no, name, h, raw);
    }
    const std::uint64_t at = line_no;
    if (!raw.have_data) parse_error_at_line(name, at, "end of file before the DATA line (truncated header, or not a PCD file)");
    if (!raw.have_fields) parse_error_at_line(name, at, "no FIELDS line before DATA");
    if (!raw.have_size || !raw.have_type) parse_error_at_line(name, at, "no SIZE or TYPE line before DATA");
    if (!raw.have_width) parse_error_at_line(name, at, "no WIDTH line before DATA");
    pcd_record_layout(raw, name, at, h);
    check_pcd_dimensions(raw.have_points, name, at, h);
    return h;
}

/// Parses DATA ascii into packed native-endian records (one per point), the
/// layout DATA binary has, so both share one decoding path.
inline std::string pcd_ascii_records(std::string_view bytes, const PcdHeader& h, const std::string& name) {
    std::size_t values_per_point = 0;
    for (const auto& f : h.fields) values_per_point += f.count;
    // Every value needs a character and a separator: bound the allocation.
    const std::uint64_t remaining = bytes.size() - h.data_offset;
    if (h.points > 0 && h.points > (remaining + 1) / 2 / values_per_point)
        parse_error_at_byte(name, h.data_offset, "header declares " + std::to_string(h.points) + " points of " + std::to_string(values_per_point) +
                                                     " values but only " + std::to_string(remaining) + " bytes of ascii data follow (truncated file?)");
    std::string records(std::size_t(h.points) * h.point_size, '\0');
    auto* out = reinterpret_cast<unsigned char*>(records.data());
    std::vector<std::string_view> tok;
    std::size_t pos = h.data_offset;
    std::uint64_t line_no = h.data_line;
    for (std::uint64_t p = 0; p < h.points;) {
        if (pos >= bytes.size())
            parse_error_at_line(name, line_no + 1, "end of file after " + std::to_string(p) + " of " + std::to_string(h.points) + " points (truncated file?)");
        const std::size_t eol = bytes.find('\n', pos);
        const std::size_t end = eol == std::string_view::npos ? bytes.size() : eol;
        split_tokens(bytes.substr(pos, end - pos), tok);
        pos = eol == std::string_view::npos ? bytes.size() : eol + 1;
        ++line_no;
        if (tok.empty()) continue;
        if (tok.size() != values_per_point)
            parse_error_at_line(name, line_no, "expected " + std::to_string(values_per_point) + " values for point " + std::to_string(p) + ", got " + std::to_string(tok.size()));
        std::size_t t = 0;
        unsigned char* rec = out + std::size_t(p) * h.point_size;
        for (const auto& f : h.fields) {
            const std::size_t sz = scalar_size(f.type);
            for (std::size_t c = 0; c < f.count; ++c, ++t) {
                unsigned char* dst = rec + f.offset + c * sz;
                const std::string_view s = tok[t];
                auto bad = [&](const char* expected) {
                    parse_error_at_line(name, line_no, "field " + quote(f.name) + ": expected " + expected + ", got " + quote(s));
                };
                if (scalar_is_float(f.type)) {
                    std::uint32_t bits = 0;
                    // PCL writes the packed rgb float as its uint32 bits in ascii.
                    if (f.type == Scalar::F32 && f.name == "rgb" && parse_integer(s, bits)) {
                        store(dst, bits, false);
                        continue;
                    }
                    double v = 0;
                    if (!parse_double(s, v)) bad("a number");
                    if (f.type == Scalar::F32) store(dst, convert<float>(v), false);
                    else store(dst, v, false);
                } else if (scalar_is_signed(f.type)) {
                    std::int64_t v = 0;
                    if (!parse_integer(s, v)) bad("an integer");
                    const std::int64_t lo = sz == 8 ? std::numeric_limits<std::int64_t>::min() : -(std::int64_t(1) << (8 * sz - 1));
                    const std::int64_t hi = sz == 8 ? std::numeric_limits<std::int64_t>::max() : (std::int64_t(1) << (8 * sz - 1)) - 1;
                    if (v < lo || v > hi) bad(("an integer that fits " + std::to_string(sz) + " signed bytes").c_str());
                    if (sz == 1) store(dst, std::int8_t(v), false);
                    else if (sz == 2) store(dst, std::int16_t(v), false);
                    else if (sz == 4) store(dst, std::int32_t(v), false);
                    else store(dst, v, false);
                } else {
                    std::uint64_t v = 0;
                    if (!parse_integer(s, v)) bad("a non-negative integer");
                    if (sz < 8 && v >> (8 * sz)) bad(("an integer that fits " + std::to_string(sz) + " unsigned bytes").c_str());
                    if (sz == 1) store(dst, std::uint8_t(v), false);
                    else if (sz == 2) store(dst, std::uint16_t(v), false);
                    else if (sz == 4) store(dst, std::uint32_t(v), false);
                    else store(dst, v, false);
                }
            }
        }
        ++p;
    }
    return records;
}

/// Decodes the fields we keep from `base`: field f of point p sits at
/// base + field_base(f) + p * field_stride(f).
template <class FieldBase, class FieldStride>
inline CloudData pcd_decode(const unsigned char* base, const PcdHeader& h, bool swap, FieldBase field_base, FieldStride field_stride,
                            const std::string& name) {
    const std::size_t n = std::size_t(h.points);
    auto find = [&](const char* field) -> const PcdField* {
        for (const auto& f : h.fields)
            if (f.name == field) {
                if (f.count != 1) parse_error(name, "field " + quote(f.name) + ": expected COUNT 1, got " + std::to_string(f.count));
                return &f;
            }
        return nullptr;
    };
    const PcdField* xyz[3] = {find("x"), find("y"), find("z")};
    if (!xyz[0] || !xyz[1] || !xyz[2]) parse_error(name, "FIELDS must include x, y and z");
    const PcdField* nrm[3] = {find("normal_x"), find("normal_y"), find("normal_z")};
    const bool has_normals = nrm[0] && nrm[1] && nrm[2];
    auto column = [&](const PcdField& f, auto* out) { extract(base + field_base(f), field_stride(f), n, f.type, swap, out); };

    PointMatrix points(Eigen::Index(n), 3), normals;
    for (int c = 0; c < 3; ++c) column(*xyz[c], points.col(c).data());
    if (has_normals) {
        normals.resize(Eigen::Index(n), 3);
        for (int c = 0; c < 3; ++c) column(*nrm[c], normals.col(c).data());
    }
    CloudData out;
    if (const PcdField* f = find("rgba") ? find("rgba") : find("rgb")) {
        out.fields.rgba.resize(n);
        // A 4-byte rgb/rgba holds packed bits whatever its TYPE (PCL's float rgb).
        const Scalar as = scalar_size(f->type) == 4 ? Scalar::U32 : f->type;
        extract(base + field_base(*f), field_stride(*f), n, as, swap, out.fields.rgba.data());
    }
    if (const PcdField* f = find("label")) column(*f, (out.fields.label.resize(n), out.fields.label.data()));
    if (const PcdField* f = find("intensity")) column(*f, (out.fields.intensity.resize(n), out.fields.intensity.data()));
    if (const PcdField* f = find("curvature")) column(*f, (out.fields.curvature.resize(n), out.fields.curvature.data()));

    if (h.height > 1 && n > 0)
        out.cloud = PointCloud::organized(int(h.width), int(h.height), points, has_normals ? &normals : nullptr);
    else
        out.cloud = has_normals ? PointCloud(points, normals) : PointCloud(points);
    keep_rows(out.fields, out.cloud);
    const auto& v = h.viewpoint;
    out.viewpoint_origin = Eigen::Vector3f(v[0], v[1], v[2]);
    out.viewpoint_orientation = Eigen::Quaternionf(v[3], v[4], v[5], v[6]);
    return out;
}

}  // namespace detail

/// Parses PCD bytes held in memory; `name_for_errors` names them in messages.
inline CloudData read_pcd_buffer(std::string_view bytes, const std::string& name_for_errors = "<pcd buffer>") {
    using namespace detail;
    const std::string& name = name_for_errors;
    const PcdHeader h = parse_pcd_header(bytes, name);
    const std::size_t n = std::size_t(h.points);
    const std::uint64_t remaining = bytes.size() - h.data_offset;
    const bool swap = !host_is_little_endian;  // PCD binary data is little-endian
    auto aos_base = [](const PcdField& f) { return f.offset; };
    auto aos_stride = [&h](const PcdField&) { return h.point_size; };
    switch (h.encoding) {
        case PcdEncoding::Ascii: {
            const std::string records = pcd_ascii_records(bytes, h, name);
            return pcd_decode(reinterpret_cast<const unsigned char*>(records.data()), h, false, aos_base, aos_stride, name);
        }
        case PcdEncoding::Binary: {
            const std::uint64_t need = h.points * h.point_size;
            if (need > remaining)
                parse_error_at_byte(name, h.data_offset, "DATA binary: " + std::to_string(h.points) + " points of " + std::to_string(h.point_size) +
                                                             " bytes need " + std::to_string(need) + " bytes, the file has " + std::to_string(remaining) + " (truncated?)");
            return pcd_decode(reinterpret_cast<const unsigned char*>(bytes.data()) + h.data_offset, h, swap, aos_base, aos_stride, name);
        }
        case PcdEncoding::BinaryCompressed: {
            if (remaining < 8) parse_error_at_byte(name, h.data_offset, "DATA binary_compressed: expected two uint32 sizes, the file ends (truncated?)");
            const auto* p = reinterpret_cast<const unsigned char*>(bytes.data()) + h.data_offset;
            const std::uint32_t compressed = load<std::uint32_t>(p, swap), uncompressed = load<std::uint32_t>(p + 4, swap);
            const std::uint64_t need = h.points * h.point_size;
            if (uncompressed != need)
                parse_error_at_byte(name, h.data_offset + 4, "DATA binary_compressed: uncompressed size " + std::to_string(uncompressed) +
                                                                 " disagrees with the header (" + std::to_string(h.points) + " points x " +
                                                                 std::to_string(h.point_size) + " bytes = " + std::to_string(need) + ")");
            if (compressed > remaining - 8)
                parse_error_at_byte(name, h.data_offset, "DATA binary_compressed: compressed size " + std::to_string(compressed) + " exceeds the " +
                                                             std::to_string(remaining - 8) + " bytes left in the file (truncated?)");
            // LZF expands at most 264 bytes per 3-byte back reference: a larger
            // claim is a lie, refused before allocating for it.
            if (std::uint64_t(uncompressed) > std::uint64_t(compressed) * 88 + 64)
                parse_error_at_byte(name, h.data_offset, "DATA binary_compressed: " + std::to_string(compressed) + " compressed bytes cannot hold " +
                                                             std::to_string(uncompressed) + " bytes of LZF data");
            // Uninitialised: LZF writes every byte (checked below).
            const std::unique_ptr<unsigned char[]> raw(new unsigned char[std::size_t(uncompressed) + 1]);
            if (uncompressed > 0) {
                const unsigned got = lzf_decompress(p + 8, compressed, raw.get(), uncompressed);
                if (got != uncompressed)
                    parse_error_at_byte(name, h.data_offset + 8, "DATA binary_compressed: LZF data decompress to " + std::to_string(got) + " bytes, expected " +
                                                                     std::to_string(uncompressed) + (got == 0 ? " (corrupt stream)" : ""));
            }
            // Fields are stored one after another: field f's block starts at
            // points * (sum of the sizes of the fields before it).
            auto soa_base = [n](const PcdField& f) { return n * f.offset; };
            auto soa_stride = [](const PcdField& f) { return f.bytes(); };
            return pcd_decode(raw.get(), h, swap, soa_base, soa_stride, name);
        }
    }
    parse_error(name, "unknown DATA encoding");
}

inline CloudData read_pcd(const std::filesystem::path& file) { return read_pcd_buffer(detail::read_file_bytes(file), file.string()); }

namespace detail {

struct PcdOutField {
    const char* name;
    Scalar type;
};

/// The fields written: x y z, the normals when the cloud has them, then each
/// per-point field that is set.
inline std::vector<PcdOutField> pcd_out_fields(const PointCloud& cloud, const PointFields& fields) {
    std::vector<PcdOutField> out{{"x", Scalar::F32}, {"y", Scalar::F32}, {"z", Scalar::F32}};
    if (cloud.has_normals()) out.insert(out.end(), {{"normal_x", Scalar::F32}, {"normal_y", Scalar::F32}, {"normal_z", Scalar::F32}});
    if (!fields.rgba.empty()) out.push_back({"rgba", Scalar::U32});
    if (!fields.label.empty()) out.push_back({"label", Scalar::U32});
    if (!fields.intensity.empty()) out.push_back({"intensity", Scalar::F32});
    if (!fields.curvature.empty()) out.push_back({"curvature", Scalar::F32});
    return out;
}

/// Value of output field k at output row r; pixels without a point are NaN
/// (floats) or 0 (integers), as PCL writes them.
struct PcdValues {
    const PointCloud& cloud;
    const PointFields& fields;
    const std::vector<std::int64_t>& rows;
    const std::vector<PcdOutField>& out;
    bool normals;

    float f32(std::size_t k, std::size_t r) const {
        const std::int64_t i = rows[r];
        const std::string_view nm = out[k].name;
        if (i < 0) return std::numeric_limits<float>::quiet_NaN();
        if (k < 3) return cloud.points()(i, Eigen::Index(k));
        if (normals && k < 6) return cloud.normals()(i, Eigen::Index(k - 3));
        if (nm == "intensity") return fields.intensity[std::size_t(i)];
        return fields.curvature[std::size_t(i)];
    }
    std::uint32_t u32(std::size_t k, std::size_t r) const {
        const std::int64_t i = rows[r];
        if (i < 0) return 0;
        return std::string_view(out[k].name) == "rgba" ? fields.rgba[std::size_t(i)] : fields.label[std::size_t(i)];
    }
    /// Field k of row r, native-endian (or swapped) at d.
    void store_at(unsigned char* d, std::size_t k, std::size_t r, bool swap) const {
        if (out[k].type == Scalar::U32) store(d, u32(k, r), swap);
        else store(d, f32(k, r), swap);
    }
};

/// The header, up to and including "DATA ".
inline std::string pcd_header_text(const std::vector<PcdOutField>& out, std::size_t width, std::size_t height, std::size_t n,
                                   const Eigen::Vector3f& origin, const Eigen::Quaternionf& orientation) {
    std::string s = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
    for (const auto& f : out) s += std::string(" ") + f.name;
    s += "\nSIZE";
    for (std::size_t k = 0; k < out.size(); ++k) s += " 4";
    s += "\nTYPE";
    for (const auto& f : out) s += std::string(" ") + pcd_type_letter(f.type);
    s += "\nCOUNT";
    for (std::size_t k = 0; k < out.size(); ++k) s += " 1";
    s += "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT";
    for (float v : {origin.x(), origin.y(), origin.z(), orientation.w(), orientation.x(), orientation.y(), orientation.z()}) {
        s += ' ';
        append_number(s, v);
    }
    s += "\nPOINTS " + std::to_string(n) + "\nDATA ";
    return s;
}

/// DATA binary_compressed: the fields one after another, LZF-compressed,
/// after their compressed and raw sizes.
inline void append_pcd_compressed(std::string& s, const PcdValues& values, std::size_t n, bool swap) {
    const std::size_t fields = values.out.size(), point_size = 4 * fields;
    const std::size_t raw_size = n * point_size;
    if (raw_size > std::numeric_limits<std::uint32_t>::max() / 2)
        shapesac::detail::throw_invalid("write_pcd: binary_compressed holds at most 2 GiB of point data (got " + std::to_string(raw_size) + " bytes)");
    std::string raw(raw_size, '\0');
    auto* dst = reinterpret_cast<unsigned char*>(raw.data());
    for (std::size_t k = 0; k < fields; ++k)  // one field after another
        for (std::size_t r = 0; r < n; ++r) values.store_at(dst + k * 4 * n + 4 * r, k, r, swap);
    // LZF's worst case grows incompressible data by 1 byte per 32.
    std::string packed(raw_size + raw_size / 32 + 64, '\0');
    unsigned compressed = 0;
    if (raw_size > 0) {
        compressed = lzf_compress(raw.data(), unsigned(raw_size), packed.data(), unsigned(packed.size()));
        if (compressed == 0) throw std::runtime_error("shapesac: write_pcd: lzf_compress failed");
    }
    const std::size_t start = s.size();
    s.resize(start + 8);
    store(reinterpret_cast<unsigned char*>(s.data()) + start, std::uint32_t(compressed), swap);
    store(reinterpret_cast<unsigned char*>(s.data()) + start + 4, std::uint32_t(raw_size), swap);
    s.append(packed.data(), compressed);
}

inline std::string encode_pcd(const PointCloud& cloud, const PointFields& fields, PcdEncoding encoding, const Eigen::Vector3f& origin,
                              const Eigen::Quaternionf& orientation) {
    check_fields(fields, cloud, "write_pcd");
    const std::vector<std::int64_t> rows = rows_for_writing(cloud);
    const std::size_t n = rows.size();
    const std::vector<PcdOutField> out = pcd_out_fields(cloud, fields);
    const PcdValues values{cloud, fields, rows, out, cloud.has_normals()};
    const std::size_t width = cloud.is_organized() ? std::size_t(cloud.width()) : n;
    const std::size_t height = cloud.is_organized() ? std::size_t(cloud.height()) : 1;
    std::string s = pcd_header_text(out, width, height, n, origin, orientation);
    const std::size_t point_size = 4 * out.size();
    const bool swap = !host_is_little_endian;
    switch (encoding) {
        case PcdEncoding::Ascii: {
            s += "ascii\n";
            s.reserve(s.size() + n * out.size() * 12);
            for (std::size_t r = 0; r < n; ++r) {
                for (std::size_t k = 0; k < out.size(); ++k) {
                    if (k) s += ' ';
                    if (out[k].type == Scalar::U32) append_number(s, values.u32(k, r));
                    else append_number(s, values.f32(k, r));
                }
                s += '\n';
            }
            return s;
        }
        case PcdEncoding::Binary: {
            s += "binary\n";
            const std::size_t start = s.size();
            s.resize(start + n * point_size);
            auto* dst = reinterpret_cast<unsigned char*>(s.data()) + start;
            for (std::size_t r = 0; r < n; ++r)
                for (std::size_t k = 0; k < out.size(); ++k) values.store_at(dst + r * point_size + 4 * k, k, r, swap);
            return s;
        }
        case PcdEncoding::BinaryCompressed: {
            s += "binary_compressed\n";
            append_pcd_compressed(s, values, n, swap);
            return s;
        }
    }
    return s;
}

}  // namespace detail

/// PCD bytes for `cloud` (see write_pcd).
inline std::string encode_pcd(const PointCloud& cloud, const PointFields& fields = {}, PcdEncoding encoding = PcdEncoding::BinaryCompressed,
                              const Eigen::Vector3f& viewpoint_origin = Eigen::Vector3f::Zero(),
                              const Eigen::Quaternionf& viewpoint_orientation = Eigen::Quaternionf::Identity()) {
    return detail::encode_pcd(cloud, fields, encoding, viewpoint_origin, viewpoint_orientation);
}

/// Writes x y z (float), normal_x/y/z when the cloud has normals, then rgba
/// (uint32), label (uint32), intensity and curvature (float) for each
/// non-empty channel. An organized cloud is written as its full WIDTH x HEIGHT
/// grid with NaN where a pixel holds no point.
inline void write_pcd(const std::filesystem::path& file, const PointCloud& cloud, const PointFields& fields = {},
                      PcdEncoding encoding = PcdEncoding::BinaryCompressed) {
    detail::write_file_bytes(file, encode_pcd(cloud, fields, encoding));
}

/// Same, keeping the viewpoint of `data`.
inline void write_pcd(const std::filesystem::path& file, const CloudData& data, PcdEncoding encoding = PcdEncoding::BinaryCompressed) {
    detail::write_file_bytes(file, encode_pcd(data.cloud, data.fields, encoding, data.viewpoint_origin, data.viewpoint_orientation));
}

}  // namespace shapesac::io
