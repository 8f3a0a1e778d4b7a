// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/ply.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>
#include <string_view>

#include "io/memory_limit.hpp"

namespace recur3d::io {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the PLY writer assumes a little-endian host");

enum class Kind { kSigned, kUnsigned, kFloat };

struct PlyType {
    std::size_t size = 0;
    Kind kind = Kind::kFloat;
};

struct PlyProperty {
    std::string name;
    std::string type_name;
    PlyType type;
    bool is_list = false;
    PlyType count_type;  // lists only
};

struct PlyElement {
    std::string name;
    std::size_t count = 0;
    std::vector<PlyProperty> properties;
};

enum class PlyFormat { kAscii, kLittle, kBig };

std::optional<PlyType> type_of(std::string_view t) {
    if (t == "char" || t == "int8") return PlyType{1, Kind::kSigned};
    if (t == "uchar" || t == "uint8") return PlyType{1, Kind::kUnsigned};
    if (t == "short" || t == "int16") return PlyType{2, Kind::kSigned};
    if (t == "ushort" || t == "uint16") return PlyType{2, Kind::kUnsigned};
    if (t == "int" || t == "int32") return PlyType{4, Kind::kSigned};
    if (t == "uint" || t == "uint32") return PlyType{4, Kind::kUnsigned};
    if (t == "float" || t == "float32") return PlyType{4, Kind::kFloat};
    if (t == "double" || t == "float64") return PlyType{8, Kind::kFloat};
    return std::nullopt;
}

[[noreturn]] void fail_line(const std::string& path, std::size_t line, const std::string& what) {
    throw std::runtime_error(path + ": line " + std::to_string(line) + ": " + what);
}

[[noreturn]] void fail_offset(const std::string& path,
                              std::size_t offset,
                              const std::string& what) {
    throw std::runtime_error(path + ": byte offset " + std::to_string(offset) + ": " + what);
}

// Reads one binary value as double, swapping bytes for big-endian files.
double load(const char* p, const PlyType& t, bool big) {
    unsigned char b[8];
    std::memcpy(b, p, t.size);
    if (big) std::reverse(b, b + t.size);
    switch (t.kind) {
        case Kind::kFloat:
            if (t.size == 4) {
                float f;
                std::memcpy(&f, b, 4);
                return f;
            } else {
                double d;
                std::memcpy(&d, b, 8);
                return d;
            }
        case Kind::kSigned:
            if (t.size == 1) return static_cast<std::int8_t>(b[0]);
            if (t.size == 2) {
                std::int16_t v;
                std::memcpy(&v, b, 2);
                return v;
            } else {
                std::int32_t v;
                std::memcpy(&v, b, 4);
                return v;
            }
        case Kind::kUnsigned:
            if (t.size == 1) return b[0];
            if (t.size == 2) {
                std::uint16_t v;
                std::memcpy(&v, b, 2);
                return v;
            } else {
                std::uint32_t v;
                std::memcpy(&v, b, 4);
                return v;
            }
    }
    return 0.0;
}

}  // namespace

RawScan read_ply_raw(const std::string& path, const InputConfig& config) {
    const std::string bytes = read_file_bytes(path);
    if (bytes.empty())
        throw std::runtime_error(path + ": empty file, expected a PLY header starting with 'ply'");
    LineReader lines(bytes);
    std::string_view line;
    lines.next(line);
    if (line != "ply")
        fail_line(path, 1, "expected 'ply', found '" + std::string(line.substr(0, 60)) + "'");

    PlyFormat format = PlyFormat::kAscii;
    bool has_format = false, has_end = false;
    std::vector<PlyElement> elements;
    while (lines.next(line)) {
        const std::size_t n = lines.line_number();
        const auto tok = split_tokens(line);
        if (tok.empty()) continue;
        const std::string_view key = tok[0];
        if (key == "comment" || key == "obj_info") continue;
        if (key == "end_header") {
            has_end = true;
            break;
        }
        if (key == "format") {
            const std::string_view f = tok.size() == 3 ? tok[1] : std::string_view();
            if (f == "ascii") {
                format = PlyFormat::kAscii;
            } else if (f == "binary_little_endian") {
                format = PlyFormat::kLittle;
            } else if (f == "binary_big_endian") {
                format = PlyFormat::kBig;
            } else {
                fail_line(path, n,
                          "expected format ascii, binary_little_endian or binary_big_endian with "
                          "a version, found '" +
                              std::string(line) + "'");
            }
            has_format = true;
        } else if (key == "element") {
            const auto count = tok.size() == 3 ? parse_size(tok[2]) : std::nullopt;
            if (!count)
                fail_line(path, n,
                          "expected 'element NAME COUNT', found '" + std::string(line) + "'");
            elements.push_back(PlyElement{std::string(tok[1]), *count, {}});
        } else if (key == "property") {
            if (elements.empty())
                fail_line(path, n, "expected an element line before '" + std::string(line) + "'");
            PlyProperty p;
            const bool list = tok.size() >= 2 && tok[1] == "list";
            if ((list && tok.size() != 5) || (!list && tok.size() != 3))
                fail_line(path, n,
                          "expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME', "
                          "found '" +
                              std::string(line) + "'");
            p.is_list = list;
            p.name = std::string(tok.back());
            p.type_name = std::string(tok[tok.size() - 2]);
            const auto t = type_of(p.type_name);
            if (!t)
                fail_line(path, n,
                          "expected a PLY type (char uchar short ushort int uint float double or "
                          "int8 ... float64), found '" +
                              p.type_name + "'");
            p.type = *t;
            if (list) {
                const auto ct = type_of(tok[2]);
                if (!ct || ct->kind == Kind::kFloat)
                    fail_line(
                        path, n,
                        "expected an integer list count type, found '" + std::string(tok[2]) + "'");
                p.count_type = *ct;
            }
            elements.back().properties.push_back(p);
        } else {
            fail_line(path, n,
                      "expected a PLY header line (format, comment, obj_info, element, property, "
                      "end_header), found '" +
                          std::string(line.substr(0, 60)) + "'");
        }
    }
    if (!has_end)
        throw std::runtime_error(path + ": expected 'end_header', found the end of the file");
    if (!has_format)
        throw std::runtime_error(path + ": expected a 'format' line in the header, found none");

    const auto vertex_it = std::find_if(elements.begin(), elements.end(),
                                        [](const PlyElement& e) { return e.name == "vertex"; });
    if (vertex_it == elements.end())
        throw std::runtime_error(path + ": expected an element 'vertex', found none");
    const std::size_t vertex_index = static_cast<std::size_t>(vertex_it - elements.begin());
    std::size_t xyz[3];
    const char* axis_names[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
        const auto& props = vertex_it->properties;
        const auto it = std::find_if(props.begin(), props.end(),
                                     [&](const PlyProperty& p) { return p.name == axis_names[a]; });
        if (it == props.end()) {
            std::string names;
            for (const auto& p : props) names += (names.empty() ? "" : " ") + p.name;
            throw std::runtime_error(path + ": expected vertex properties x, y and z, found '" +
                                     names + "'");
        }
        if (it->is_list || it->type.kind != Kind::kFloat)
            throw std::runtime_error(path + ": vertex property '" + it->name +
                                     "' must be float or double, found '" +
                                     (it->is_list ? "list " : "") + it->type_name + "'");
        xyz[a] = static_cast<std::size_t>(it - props.begin());
    }

    // The vertex count against the bytes after the header, before anything is allocated: an
    // ascii vertex takes at least 2 bytes per property ("0 0 0\n"), a binary one the sizes of
    // its fixed properties and list counts. At most `most` vertices can follow; the parsers
    // below say what is wrong with a file that claims more.
    const std::size_t available = bytes.size() - lines.offset();
    std::size_t least = 0;
    for (const PlyProperty& p : vertex_it->properties)
        least += format == PlyFormat::kAscii ? 2 : (p.is_list ? p.count_type.size : p.type.size);
    const std::size_t most =
        std::min(vertex_it->count,
                 format == PlyFormat::kAscii ? (available + 1) / least : available / least);
    check_point_memory(path, most);
    const double scale = unit_scale(config, 1.0);
    RawScan raw;
    raw.name = file_stem(path);
    raw.source = path;
    raw.points.reserve(most);

    if (format == PlyFormat::kAscii) {
        std::vector<double> values;
        for (std::size_t e = 0; e < elements.size(); ++e) {
            const PlyElement& el = elements[e];
            for (std::size_t i = 0; i < el.count; ++i) {
                std::vector<std::string_view> tok;
                do {
                    if (!lines.next(line))
                        throw std::runtime_error(
                            path + ": expected " + std::to_string(el.count) + " '" + el.name +
                            "' lines, found the end of the file after " + std::to_string(i));
                    tok = split_tokens(line);
                } while (tok.empty());
                if (e == vertex_index) raw.points.emplace_back(Eigen::Vector3d::Zero());
                const std::size_t n = lines.line_number();
                std::size_t t = 0;
                for (std::size_t pi = 0; pi < el.properties.size(); ++pi) {
                    const PlyProperty& p = el.properties[pi];
                    std::size_t items = 1;
                    if (p.is_list) {
                        const auto c = t < tok.size() ? parse_size(tok[t]) : std::nullopt;
                        if (!c)
                            fail_line(path, n,
                                      "expected a list count for property '" + p.name +
                                          "' of element '" + el.name + "'");
                        items = *c;
                        ++t;
                    }
                    if (items > tok.size() - t)
                        fail_line(path, n,
                                  "expected more values for element '" + el.name + "', found " +
                                      std::to_string(tok.size()));
                    if (e == vertex_index && !p.is_list) {
                        for (int a = 0; a < 3; ++a) {
                            if (pi != xyz[a]) continue;
                            const auto v = parse_double(tok[t]);
                            if (!v)
                                fail_line(path, n,
                                          "expected a number for vertex property '" + p.name +
                                              "', found '" + std::string(tok[t]) + "'");
                            raw.points[i][a] = *v * scale;
                        }
                    }
                    t += items;
                }
                if (t != tok.size())
                    fail_line(path, n,
                              "expected " + std::to_string(t) + " values for element '" + el.name +
                                  "', found " + std::to_string(tok.size()));
            }
        }
        while (lines.next(line)) {
            if (!split_tokens(line).empty())
                fail_line(path, lines.line_number(),
                          "expected the end of the data after the last element, found more "
                          "lines (wrong element count in the header?)");
        }
        return raw;
    }

    const bool big = format == PlyFormat::kBig;
    std::size_t pos = lines.offset();
    const std::size_t end = bytes.size();
    for (std::size_t e = 0; e < elements.size(); ++e) {
        const PlyElement& el = elements[e];
        const bool fixed = std::none_of(el.properties.begin(), el.properties.end(),
                                        [](const PlyProperty& p) { return p.is_list; });
        std::size_t offsets[3] = {0, 0, 0};
        std::size_t record = 0;
        for (std::size_t pi = 0; pi < el.properties.size(); ++pi) {
            for (int a = 0; a < 3; ++a)
                if (pi == xyz[a]) offsets[a] = record;
            record += el.properties[pi].type.size;
        }
        auto truncated = [&](std::size_t item) {
            fail_offset(
                path, end,
                "expected element '" + el.name + "' item " + std::to_string(item) + " of " +
                    std::to_string(el.count) +
                    ", found the end of the file (truncated, or wrong count in the header)");
        };
        if (fixed) {
            if ((end - pos) / std::max<std::size_t>(record, 1) < el.count && record > 0)
                truncated((end - pos) / record);
            if (e == vertex_index) {
                raw.points.resize(el.count);  // the bytes for them are there (checked above)
                const PlyType* types[3];
                for (int a = 0; a < 3; ++a) types[a] = &el.properties[xyz[a]].type;
                for (std::size_t i = 0; i < el.count; ++i) {
                    const char* rec = bytes.data() + pos + i * record;
                    for (int a = 0; a < 3; ++a)
                        raw.points[i][a] = load(rec + offsets[a], *types[a], big) * scale;
                }
            }
            pos += el.count * record;
            continue;
        }
        for (std::size_t i = 0; i < el.count; ++i) {
            if (e == vertex_index) raw.points.emplace_back(Eigen::Vector3d::Zero());
            for (std::size_t pi = 0; pi < el.properties.size(); ++pi) {
                const PlyProperty& p = el.properties[pi];
                std::size_t items = 1;
                if (p.is_list) {
                    if (end - pos < p.count_type.size) truncated(i);
                    const double c = load(bytes.data() + pos, p.count_type, big);
                    if (!(c >= 0))  // also NaN (a float count type)
                        fail_offset(
                            path, pos,
                            "expected a non-negative list count, found " + std::to_string(c));
                    // More items than bytes left: truncated (and no cast of a huge double).
                    if (c > static_cast<double>(end - pos)) truncated(i);
                    items = static_cast<std::size_t>(c);
                    pos += p.count_type.size;
                }
                if ((end - pos) / p.type.size < items) truncated(i);
                if (e == vertex_index && !p.is_list) {
                    for (int a = 0; a < 3; ++a)
                        if (pi == xyz[a])
                            raw.points[i][a] = load(bytes.data() + pos, p.type, big) * scale;
                }
                pos += items * p.type.size;
            }
        }
    }
    if (pos != end)
        fail_offset(path, pos,
                    "expected the end of the file after the last element, found " +
                        std::to_string(end - pos) +
                        " more bytes (wrong element count in the header?)");
    return raw;
}

Scan read_ply(const std::string& path, const InputConfig& config) {
    return finish_scan(read_ply_raw(path, config), config);
}

void write_ply(const std::string& path,
               const PointCloud& points,
               const std::vector<std::array<std::uint8_t, 3>>* rgb,
               PlyEncoding encoding,
               const std::vector<std::string>* comments) {
    const std::size_t n = points.size();
    if (rgb && rgb->size() != n)
        throw std::runtime_error(path + ": expected " + std::to_string(n) +
                                 " colours (one per point), found " + std::to_string(rgb->size()));
    const bool ascii = encoding == PlyEncoding::kAscii;
    std::string out;
    out.reserve(256 + n * (ascii ? 48 : 15));
    out += "ply\nformat ";
    out += ascii ? "ascii" : "binary_little_endian";
    out += " 1.0\ncomment written by recur3d\n";
    if (comments != nullptr)
        for (const std::string& c : *comments) {
            if (c.find('\n') != std::string::npos)
                throw std::invalid_argument(path + ": a PLY comment cannot hold a line break");
            out += "comment " + c + "\n";
        }
    out += "element vertex " + std::to_string(n) + "\n";
    out += "property float x\nproperty float y\nproperty float z\n";
    if (rgb) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out += "end_header\n";
    if (ascii) {
        for (std::size_t i = 0; i < n; ++i) {
            const Point3f& p = points[i];
            append_number(out, p.x());
            out += ' ';
            append_number(out, p.y());
            out += ' ';
            append_number(out, p.z());
            if (rgb) {
                for (const std::uint8_t c : (*rgb)[i]) {
                    out += ' ';
                    out += std::to_string(c);
                }
            }
            out += '\n';
        }
    } else {
        const std::size_t record = rgb ? 15 : 12;
        const std::size_t start = out.size();
        out.resize(start + n * record);
        char* dst = out.data() + start;
        for (std::size_t i = 0; i < n; ++i, dst += record) {
            std::memcpy(dst, points[i].data(), 12);
            if (rgb) std::memcpy(dst + 12, (*rgb)[i].data(), 3);
        }
    }
    write_file_atomic(path, out);
}

}  // namespace recur3d::io
