// shapesac/io/ply.hpp — PLY (Stanford polygon format) point reader and writer.
// Links nothing (header-only, Eigen only); part of CMake target shapesac::io.
//
// Reads format ascii, binary_little_endian and binary_big_endian. The vertex
// element gives the points: x y z of any scalar type (float and double
// usual), nx ny nz (or normal_x/y/z) as normals, red green blue [alpha] as
// packed rgba, intensity, label and curvature into PointFields. Every other
// element (faces, edges, ...) and property, list properties included, is
// skipped after checking that its bytes are there. Malformed input throws
// shapesac::ParseError naming the file, line or byte offset and what was
// expected.
#pragma once

#include <shapesac/io/cloud_data.hpp>
#include <shapesac/io/detail/bytes.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace shapesac::io {

enum class PlyEncoding { Ascii, BinaryLittleEndian, BinaryBigEndian };

namespace detail {

struct PlyProperty {
    std::string name;
    Scalar type = Scalar::F32;
    bool is_list = false;
    Scalar count_type = Scalar::U8;  // lists only
    std::size_t offset = 0;          // fixed-size elements only
};

struct PlyElement {
    std::string name;
    std::uint64_t count = 0;
    std::vector<PlyProperty> properties;
    bool has_lists() const {
        return std::any_of(properties.begin(), properties.end(), [](const PlyProperty& p) { return p.is_list; });
    }
    std::size_t fixed_size() const {
        std::size_t s = 0;
        for (const auto& p : properties) s += scalar_size(p.type);
        return s;
    }
};

struct PlyHeader {
    PlyEncoding encoding = PlyEncoding::Ascii;
    std::vector<PlyElement> elements;
    std::size_t data_offset = 0;
    std::uint64_t data_line = 0;
};

inline std::optional<Scalar> ply_scalar(std::string_view t) {
    if (t == "char" || t == "int8") return Scalar::I8;
    if (t == "uchar" || t == "uint8") return Scalar::U8;
    if (t == "short" || t == "int16") return Scalar::I16;
    if (t == "ushort" || t == "uint16") return Scalar::U16;
    if (t == "int" || t == "int32") return Scalar::I32;
    if (t == "uint" || t == "uint32") return Scalar::U32;
    if (t == "float" || t == "float32") return Scalar::F32;
    if (t == "double" || t == "float64") return Scalar::F64;
    return std::nullopt;
}

inline PlyHeader parse_ply_header(std::string_view bytes, const std::string& name) {
    if (bytes.substr(0, 4) != "ply\n" && bytes.substr(0, 5) != "ply\r\n")
        parse_error_at_byte(name, 0, "expected the magic line 'ply', got " + quote(bytes.substr(0, 8)) + " (not a PLY file)");
    PlyHeader h;
    std::vector<std::string_view> tok;
    std::size_t pos = bytes.find('\n') + 1;
    std::uint64_t line_no = 1;
    bool have_format = false;
    for (;;) {
        if (pos >= bytes.size()) parse_error_at_line(name, line_no, "end of file before 'end_header' (truncated header?)");
        const std::size_t eol = bytes.find('\n', pos);
        const std::size_t end = eol == std::string_view::npos ? bytes.size() : eol;
        const std::string_view line = bytes.substr(pos, end - pos);
        pos = eol == std::string_view::npos ? bytes.size() : eol + 1;
        ++line_no;
        auto fail = [&](const std::string& what) { parse_error_at_line(name, line_no, what); };
        split_tokens(line, tok);
        if (tok.empty()) continue;
        const std::string_view key = tok[0];
        if (key == "comment" || key == "obj_info") continue;
        if (key == "end_header") {
            if (eol == std::string_view::npos) fail("end of file right after 'end_header' (expected a newline, then data)");
            break;
        }
        if (key == "format") {
            if (tok.size() != 3) fail("expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
            if (tok[1] == "ascii") h.encoding = PlyEncoding::Ascii;
            else if (tok[1] == "binary_little_endian") h.encoding = PlyEncoding::BinaryLittleEndian;
            else if (tok[1] == "binary_big_endian") h.encoding = PlyEncoding::BinaryBigEndian;
            else fail("expected format ascii, binary_little_endian or binary_big_endian, got " + quote(tok[1]));
            have_format = true;
        } else if (key == "element") {
            std::uint64_t count = 0;
            if (tok.size() != 3 || !parse_integer(tok[2], count)) fail("expected 'element <name> <non-negative count>'");
            h.elements.push_back({std::string(tok[1]), count, {}});
        } else if (key == "property") {
            if (h.elements.empty()) fail("'property' before any 'element'");
            PlyProperty p;
            if (tok.size() == 5 && tok[1] == "list") {
                const auto ct = ply_scalar(tok[2]), it = ply_scalar(tok[3]);
                if (!ct || !it || scalar_is_float(*ct)) fail("property list: expected an integer count type and a scalar item type, got " + quote(tok[2]) + " " + quote(tok[3]));
                p.is_list = true;
                p.count_type = *ct;
                p.type = *it;
                p.name = std::string(tok[4]);
            } else if (tok.size() == 3) {
                const auto t = ply_scalar(tok[1]);
                if (!t) fail("property: unknown type " + quote(tok[1]) + " (expected char uchar short ushort int uint float double or int8 ... float64)");
                p.type = *t;
                p.name = std::string(tok[2]);
            } else {
                fail("expected 'property <type> <name>' or 'property list <count type> <item type> <name>'");
            }
            h.elements.back().properties.push_back(std::move(p));
        } else {
            fail("unknown PLY header keyword " + quote(key) + " (expected format, comment, obj_info, element, property or end_header)");
        }
    }
    if (!have_format) parse_error_at_line(name, line_no, "no 'format' line in the header");
    for (auto& e : h.elements) {
        std::size_t off = 0;
        for (auto& p : e.properties) {
            p.offset = off;
            off += scalar_size(p.type);
        }
    }
    h.data_offset = pos;
    h.data_line = line_no;
    return h;
}

/// Which vertex property feeds which output channel.
struct PlyVertexMap {
    int xyz[3] = {-1, -1, -1};
    int normal[3] = {-1, -1, -1};
    int colour[4] = {-1, -1, -1, -1};  // r g b a
    int intensity = -1, label = -1, curvature = -1;
};

inline PlyVertexMap map_vertex(const PlyElement& e, const std::string& name) {
    PlyVertexMap m;
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
        const auto& p = e.properties[i];
        const int k = int(i);
        const std::string& n = p.name;
        int* slot = nullptr;
        if (n == "x") slot = &m.xyz[0];
        else if (n == "y") slot = &m.xyz[1];
        else if (n == "z") slot = &m.xyz[2];
        else if (n == "nx" || n == "normal_x") slot = &m.normal[0];
        else if (n == "ny" || n == "normal_y") slot = &m.normal[1];
        else if (n == "nz" || n == "normal_z") slot = &m.normal[2];
        else if (n == "red" || n == "r" || n == "diffuse_red") slot = &m.colour[0];
        else if (n == "green" || n == "g" || n == "diffuse_green") slot = &m.colour[1];
        else if (n == "blue" || n == "b" || n == "diffuse_blue") slot = &m.colour[2];
        else if (n == "alpha" || n == "a") slot = &m.colour[3];
        else if (n == "intensity") slot = &m.intensity;
        else if (n == "label") slot = &m.label;
        else if (n == "curvature") slot = &m.curvature;
        if (!slot || *slot >= 0) continue;  // unknown, or a duplicate: keep the first
        if (p.is_list) parse_error(name, "vertex property " + quote(n) + " is a list, expected a scalar");
        *slot = k;
    }
    if (m.xyz[0] < 0 || m.xyz[1] < 0 || m.xyz[2] < 0) parse_error(name, "element vertex must have properties x, y and z");
    return m;
}

/// A colour channel as 0..255: integers saturate, floats are 0..1.
inline std::uint8_t colour_byte(double v, Scalar type) {
    if (scalar_is_float(type)) v = v * 255.0;
    else if (type == Scalar::U16 || type == Scalar::I16) v = v / 257.0;
    if (!(v > 0)) return 0;
    if (v >= 255) return 255;
    return std::uint8_t(std::lround(v));
}

/// Per-vertex values gathered column by column, then turned into the cloud.
struct PlyColumns {
    std::vector<double> values[13];  // x y z nx ny nz r g b a intensity label curvature
};

inline CloudData ply_finish(const PlyColumns& cols, const PlyVertexMap& m, const PlyElement& v) {
    const std::size_t n = std::size_t(v.count);
    PointMatrix points(Eigen::Index(n), 3), normals;
    for (int c = 0; c < 3; ++c)
        for (std::size_t i = 0; i < n; ++i) points(Eigen::Index(i), c) = convert<float>(cols.values[c][i]);
    const bool has_normals = m.normal[0] >= 0 && m.normal[1] >= 0 && m.normal[2] >= 0;
    if (has_normals) {
        normals.resize(Eigen::Index(n), 3);
        for (int c = 0; c < 3; ++c)
            for (std::size_t i = 0; i < n; ++i) normals(Eigen::Index(i), c) = convert<float>(cols.values[3 + c][i]);
    }
    CloudData out;
    out.cloud = has_normals ? PointCloud(points, normals) : PointCloud(points);
    if (m.colour[0] >= 0 && m.colour[1] >= 0 && m.colour[2] >= 0) {
        out.fields.rgba.resize(n);
        auto ty = [&](int c) { return v.properties[std::size_t(m.colour[c])].type; };
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint8_t a = m.colour[3] >= 0 ? colour_byte(cols.values[9][i], ty(3)) : 255;
            out.fields.rgba[i] = pack_rgba(colour_byte(cols.values[6][i], ty(0)), colour_byte(cols.values[7][i], ty(1)),
                                           colour_byte(cols.values[8][i], ty(2)), a);
        }
    }
    if (m.intensity >= 0) {
        out.fields.intensity.resize(n);
        for (std::size_t i = 0; i < n; ++i) out.fields.intensity[i] = convert<float>(cols.values[10][i]);
    }
    if (m.label >= 0) {
        out.fields.label.resize(n);
        for (std::size_t i = 0; i < n; ++i) out.fields.label[i] = convert<std::uint32_t>(cols.values[11][i]);
    }
    if (m.curvature >= 0) {
        out.fields.curvature.resize(n);
        for (std::size_t i = 0; i < n; ++i) out.fields.curvature[i] = convert<float>(cols.values[12][i]);
    }
    keep_rows(out.fields, out.cloud);
    return out;
}

/// Column slot (0..12) of each vertex property, -1 when it is not kept.
inline std::vector<int> vertex_slots(const PlyVertexMap& m, std::size_t nprops) {
    std::vector<int> slot(nprops, -1);
    const int* ids[] = {&m.xyz[0], &m.xyz[1], &m.xyz[2], &m.normal[0], &m.normal[1], &m.normal[2], &m.colour[0],
                        &m.colour[1], &m.colour[2], &m.colour[3], &m.intensity, &m.label, &m.curvature};
    for (int c = 0; c < 13; ++c)
        if (*ids[c] >= 0) slot[std::size_t(*ids[c])] = c;
    return slot;
}

/// What reading one element needs: for the vertex element its property map,
/// the column slot of each property, and columns sized for its records.
struct PlyElementColumns {
    std::optional<PlyVertexMap> vertex;
    std::vector<int> slots;
    PlyColumns cols;
};

inline PlyElementColumns prepare_element(const PlyElement& e, bool is_vertex, const std::string& name) {
    PlyElementColumns out;
    if (!is_vertex) return out;
    out.vertex = map_vertex(e, name);
    out.slots = vertex_slots(*out.vertex, e.properties.size());
    for (std::size_t k = 0; k < out.slots.size(); ++k)
        if (out.slots[k] >= 0) out.cols.values[out.slots[k]].resize(std::size_t(e.count));
    return out;
}

inline CloudData read_ply_binary(std::string_view bytes, const PlyHeader& h, const std::string& name) {
    const bool file_little = h.encoding == PlyEncoding::BinaryLittleEndian;
    const bool swap = file_little != host_is_little_endian;
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    std::size_t pos = h.data_offset;
    std::optional<CloudData> result;
    for (const auto& e : h.elements) {
        const bool is_vertex = e.name == "vertex" && !result;
        const std::uint64_t left = bytes.size() - pos;
        if (!e.has_lists()) {
            const std::uint64_t rec = e.fixed_size();
            if (rec != 0 && e.count > left / rec)
                parse_error_at_byte(name, pos, "element " + quote(e.name) + ": " + std::to_string(e.count) + " records of " + std::to_string(rec) +
                                                   " bytes need " + std::to_string(e.count * rec) + " bytes, " + std::to_string(left) + " remain (truncated?)");
            if (is_vertex) {
                const PlyVertexMap m = map_vertex(e, name);
                const auto slots = vertex_slots(m, e.properties.size());
                PlyColumns cols;
                const std::size_t n = std::size_t(e.count);
                for (std::size_t k = 0; k < e.properties.size(); ++k) {
                    if (slots[k] < 0) continue;
                    auto& col = cols.values[slots[k]];
                    col.resize(n);
                    extract(data + pos + e.properties[k].offset, std::size_t(rec), n, e.properties[k].type, swap, col.data());
                }
                result = ply_finish(cols, m, e);
            }
            pos += std::size_t(e.count * rec);
            continue;
        }
        // Elements with list properties: walk record by record, checking each
        // list count against the bytes left (a record is at least one byte).
        if (e.count > left) parse_error_at_byte(name, pos, "element " + quote(e.name) + ": " + std::to_string(e.count) + " records cannot fit in the " + std::to_string(left) + " bytes left (truncated?)");
        auto [m, slots, cols] = prepare_element(e, is_vertex, name);
        for (std::uint64_t r = 0; r < e.count; ++r) {
            for (std::size_t k = 0; k < e.properties.size(); ++k) {
                const auto& p = e.properties[k];
                auto need = [&](std::uint64_t bytes_needed, const char* what) {
                    if (bytes_needed > bytes.size() - pos)
                        parse_error_at_byte(name, pos, "element " + quote(e.name) + " record " + std::to_string(r) + ", property " + quote(p.name) + ": expected " +
                                                           what + " of " + std::to_string(bytes_needed) + " bytes, the file ends (truncated?)");
                };
                if (p.is_list) {
                    need(scalar_size(p.count_type), "a list count");
                    const double c = load_as_double(data + pos, p.count_type, swap);
                    pos += scalar_size(p.count_type);
                    if (c < 0) parse_error_at_byte(name, pos, "element " + quote(e.name) + ": negative list count " + std::to_string(c));
                    const std::uint64_t items = std::uint64_t(c);
                    if (items > (bytes.size() - pos) / scalar_size(p.type)) need(items * scalar_size(p.type), "list items");
                    pos += std::size_t(items * scalar_size(p.type));
                } else {
                    need(scalar_size(p.type), "a value");
                    if (is_vertex && slots[k] >= 0) cols.values[slots[k]][std::size_t(r)] = load_as_double(data + pos, p.type, swap);
                    pos += scalar_size(p.type);
                }
            }
        }
        if (is_vertex) result = ply_finish(cols, *m, e);
    }
    if (!result) parse_error(name, "no element 'vertex' in the header");
    return std::move(*result);
}

inline CloudData read_ply_ascii(std::string_view bytes, const PlyHeader& h, const std::string& name) {
    std::size_t pos = h.data_offset;
    std::uint64_t line_no = h.data_line + 1;
    // Next whitespace-separated token, counting lines for the messages.
    auto next = [&](const std::string& what) -> std::string_view {
        while (pos < bytes.size() && is_space(bytes[pos])) {
            if (bytes[pos] == '\n') ++line_no;
            ++pos;
        }
        if (pos >= bytes.size()) parse_error_at_line(name, line_no, "end of file, expected " + what + " (truncated?)");
        const std::size_t start = pos;
        while (pos < bytes.size() && !is_space(bytes[pos])) ++pos;
        return bytes.substr(start, pos - start);
    };
    auto number = [&](const std::string& what) {
        const std::string_view t = next(what);
        double v = 0;
        if (!parse_double(t, v)) parse_error_at_line(name, line_no, "expected " + what + " (a number), got " + quote(t));
        return v;
    };
    std::optional<CloudData> result;
    for (const auto& e : h.elements) {
        const bool is_vertex = e.name == "vertex" && !result;
        // Each value takes a character and a separator: bound the allocation.
        const std::uint64_t left = bytes.size() - pos;
        if (!e.properties.empty() && e.count > (left + 1) / 2 / e.properties.size())
            parse_error_at_line(name, line_no, "element " + quote(e.name) + ": " + std::to_string(e.count) + " records of " + std::to_string(e.properties.size()) +
                                                   " values cannot fit in the " + std::to_string(left) + " bytes left (truncated?)");
        auto [m, slots, cols] = prepare_element(e, is_vertex, name);
        for (std::uint64_t r = 0; r < e.count && !e.properties.empty(); ++r)
            for (std::size_t k = 0; k < e.properties.size(); ++k) {
                const auto& p = e.properties[k];
                const std::string what = "element " + e.name + " record " + std::to_string(r) + " property " + p.name;
                if (p.is_list) {
                    const double c = number(what + " list count");
                    if (!(c >= 0) || c != std::floor(c)) parse_error_at_line(name, line_no, what + ": expected a non-negative integer list count");
                    if (c > double(bytes.size() - pos)) parse_error_at_line(name, line_no, what + ": list count " + std::to_string(c) + " exceeds the data left (truncated?)");
                    for (std::uint64_t i = 0, items = std::uint64_t(c); i < items; ++i) number(what + " list item");
                } else {
                    const double v = number(what);
                    if (is_vertex && slots[k] >= 0) cols.values[slots[k]][std::size_t(r)] = v;
                }
            }
        if (is_vertex) result = ply_finish(cols, *m, e);
    }
    if (!result) parse_error(name, "no element 'vertex' in the header");
    while (pos < bytes.size() && is_space(bytes[pos])) line_no += bytes[pos++] == '\n';
    if (pos < bytes.size()) {
        std::size_t end = pos;
        while (end < bytes.size() && !is_space(bytes[end])) ++end;
        parse_error_at_line(name, line_no, "more data than the header declares: " + quote(bytes.substr(pos, end - pos)) + " after the last element");
    }
    return std::move(*result);
}

}  // namespace detail

/// Parses PLY bytes held in memory; `name_for_errors` names them in messages.
inline CloudData read_ply_buffer(std::string_view bytes, const std::string& name_for_errors = "<ply buffer>") {
    const detail::PlyHeader h = detail::parse_ply_header(bytes, name_for_errors);
    if (h.encoding == PlyEncoding::Ascii) return detail::read_ply_ascii(bytes, h, name_for_errors);
    return detail::read_ply_binary(bytes, h, name_for_errors);
}

inline CloudData read_ply(const std::filesystem::path& file) { return read_ply_buffer(detail::read_file_bytes(file), file.string()); }

/// PLY bytes for `cloud`: element vertex with float x y z, float nx ny nz
/// when the cloud has normals, uchar red green blue alpha, float intensity,
/// uint label and float curvature for each non-empty channel. PLY has no
/// pixel grid: an organized cloud is written as its valid points.
inline std::string encode_ply(const PointCloud& cloud, const PointFields& fields = {}, PlyEncoding encoding = PlyEncoding::BinaryLittleEndian) {
    using namespace detail;
    check_fields(fields, cloud, "write_ply");
    const std::size_t n = cloud.size();
    const bool normals = cloud.has_normals(), rgba = !fields.rgba.empty(), intensity = !fields.intensity.empty(),
               label = !fields.label.empty(), curvature = !fields.curvature.empty();
    std::string s = "ply\nformat ";
    s += encoding == PlyEncoding::Ascii ? "ascii" : encoding == PlyEncoding::BinaryLittleEndian ? "binary_little_endian" : "binary_big_endian";
    s += " 1.0\ncomment written by shapesac\nelement vertex " + std::to_string(n) + "\nproperty float x\nproperty float y\nproperty float z\n";
    if (normals) s += "property float nx\nproperty float ny\nproperty float nz\n";
    if (rgba) s += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
    if (intensity) s += "property float intensity\n";
    if (label) s += "property uint label\n";
    if (curvature) s += "property float curvature\n";
    s += "end_header\n";
    const auto& P = cloud.points();
    if (encoding == PlyEncoding::Ascii) {
        s.reserve(s.size() + n * 40);
        for (std::size_t i = 0; i < n; ++i) {
            const auto r = Eigen::Index(i);
            for (int c = 0; c < 3; ++c) {
                if (c) s += ' ';
                append_number(s, P(r, c));
            }
            if (normals)
                for (int c = 0; c < 3; ++c) {
                    s += ' ';
                    append_number(s, cloud.normals()(r, c));
                }
            if (rgba) {
                const std::uint32_t v = fields.rgba[i];
                for (int b : {int(red_of(v)), int(green_of(v)), int(blue_of(v)), int(alpha_of(v))}) {
                    s += ' ';
                    append_number(s, b);
                }
            }
            if (intensity) s += ' ', append_number(s, fields.intensity[i]);
            if (label) s += ' ', append_number(s, fields.label[i]);
            if (curvature) s += ' ', append_number(s, fields.curvature[i]);
            s += '\n';
        }
        return s;
    }
    const bool swap = (encoding == PlyEncoding::BinaryLittleEndian) != host_is_little_endian;
    const std::size_t rec = 12 + (normals ? 12 : 0) + (rgba ? 4 : 0) + (intensity ? 4 : 0) + (label ? 4 : 0) + (curvature ? 4 : 0);
    const std::size_t start = s.size();
    s.resize(start + n * rec);
    auto* d = reinterpret_cast<unsigned char*>(s.data()) + start;
    for (std::size_t i = 0; i < n; ++i) {
        const auto r = Eigen::Index(i);
        for (int c = 0; c < 3; ++c, d += 4) store(d, P(r, c), swap);
        if (normals)
            for (int c = 0; c < 3; ++c, d += 4) store(d, cloud.normals()(r, c), swap);
        if (rgba) {
            const std::uint32_t v = fields.rgba[i];
            *d++ = red_of(v), *d++ = green_of(v), *d++ = blue_of(v), *d++ = alpha_of(v);
        }
        if (intensity) store(d, fields.intensity[i], swap), d += 4;
        if (label) store(d, fields.label[i], swap), d += 4;
        if (curvature) store(d, fields.curvature[i], swap), d += 4;
    }
    return s;
}

inline void write_ply(const std::filesystem::path& file, const PointCloud& cloud, const PointFields& fields = {},
                      PlyEncoding encoding = PlyEncoding::BinaryLittleEndian) {
    detail::write_file_bytes(file, encode_ply(cloud, fields, encoding));
}

}  // namespace shapesac::io
