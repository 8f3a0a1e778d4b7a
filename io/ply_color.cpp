// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// A second, small PLY reader, because io/ply.hpp returns positions only and the renderer needs
// the per-point colours that io::write_ply writes.
#include "io/ply_color.hpp"

#include <algorithm>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "io/reader_util.hpp"

namespace recur3d::io {
namespace {

struct Type {
    std::size_t size = 0;
    char kind = 'f';  // 'i' signed, 'u' unsigned, 'f' floating
};

struct Property {
    std::string name;
    Type type;
    bool is_list = false;
    Type count_type;
};

struct Element {
    std::string name;
    std::size_t count = 0;
    std::vector<Property> properties;
};

std::optional<Type> type_of(std::string_view t) {
    if (t == "char" || t == "int8") return Type{1, 'i'};
    if (t == "uchar" || t == "uint8") return Type{1, 'u'};
    if (t == "short" || t == "int16") return Type{2, 'i'};
    if (t == "ushort" || t == "uint16") return Type{2, 'u'};
    if (t == "int" || t == "int32") return Type{4, 'i'};
    if (t == "uint" || t == "uint32") return Type{4, 'u'};
    if (t == "float" || t == "float32") return Type{4, 'f'};
    if (t == "double" || t == "float64") return Type{8, 'f'};
    return std::nullopt;
}

double load(const char* p, const Type& t, bool big) {
    unsigned char b[8];
    std::memcpy(b, p, t.size);
    if (big) std::reverse(b, b + t.size);
    if (t.kind == 'f') {
        if (t.size == 4) {
            float v;
            std::memcpy(&v, b, 4);
            return v;
        }
        double v;
        std::memcpy(&v, b, 8);
        return v;
    }
    if (t.size == 1)
        return t.kind == 'i' ? static_cast<double>(static_cast<std::int8_t>(b[0])) : b[0];
    if (t.size == 2) {
        std::uint16_t v;
        std::memcpy(&v, b, 2);
        return t.kind == 'i' ? static_cast<double>(static_cast<std::int16_t>(v)) : v;
    }
    std::uint32_t v;
    std::memcpy(&v, b, 4);
    return t.kind == 'i' ? static_cast<double>(static_cast<std::int32_t>(v)) : v;
}

std::uint8_t colour_byte(double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); }

[[noreturn]] void fail(const std::string& path, const std::string& what) {
    throw std::runtime_error(path + ": " + what);
}

}  // namespace

ColoredPly read_ply_colored(const std::string& path) {
    const std::string bytes = read_file_bytes(path);
    LineReader lines(bytes);
    std::string_view line;
    if (!lines.next(line) || line != "ply")
        fail(path, "expected a PLY file starting with 'ply', found '" +
                       std::string(line.substr(0, 60)) + "'");
    enum { kNone, kAscii, kLittle, kBig } format = kNone;
    std::vector<Element> elements;
    std::vector<std::string> out_comments;
    bool has_end = false;
    while (lines.next(line)) {
        const auto tok = split_tokens(line);
        const std::string at = "line " + std::to_string(lines.line_number()) + ": ";
        if (!tok.empty() && tok[0] == "comment") {
            const std::size_t at_text = line.find("comment") + 7;
            out_comments.emplace_back(
                line.size() > at_text + 1 ? std::string(line.substr(at_text + 1)) : std::string());
            continue;
        }
        if (tok.empty() || tok[0] == "obj_info") continue;
        if (tok[0] == "end_header") {
            has_end = true;
            break;
        }
        if (tok[0] == "format" && tok.size() == 3) {
            if (tok[1] == "ascii")
                format = kAscii;
            else if (tok[1] == "binary_little_endian")
                format = kLittle;
            else if (tok[1] == "binary_big_endian")
                format = kBig;
            else
                fail(path, at + "expected format ascii or binary_*_endian, found '" +
                               std::string(tok[1]) + "'");
        } else if (tok[0] == "element" && tok.size() == 3 && parse_size(tok[2])) {
            elements.push_back(Element{std::string(tok[1]), *parse_size(tok[2]), {}});
        } else if (tok[0] == "property" && !elements.empty() &&
                   (tok.size() == 3 || (tok.size() == 5 && tok[1] == "list"))) {
            Property p;
            p.is_list = tok.size() == 5;
            p.name = std::string(tok.back());
            const auto t = type_of(tok[tok.size() - 2]);
            const auto ct = p.is_list ? type_of(tok[2]) : std::optional<Type>(Type{});
            if (!t || !ct || (p.is_list && ct->kind == 'f'))
                fail(path, at + "expected a PLY property type, found '" + std::string(line) + "'");
            p.type = *t;
            p.count_type = *ct;
            elements.back().properties.push_back(p);
        } else {
            fail(path, at + "expected a PLY header line, found '" +
                           std::string(line.substr(0, 60)) + "'");
        }
    }
    if (!has_end) fail(path, "expected 'end_header', found the end of the file");
    if (format == kNone) fail(path, "expected a 'format' line in the header, found none");
    const auto vertex = std::find_if(elements.begin(), elements.end(),
                                     [](const Element& e) { return e.name == "vertex"; });
    if (vertex == elements.end()) fail(path, "expected an element 'vertex', found none");

    // Slot of each wanted property in the vertex record: x y z red green blue.
    constexpr const char* kWanted[6] = {"x", "y", "z", "red", "green", "blue"};
    std::array<int, 6> slot{-1, -1, -1, -1, -1, -1};
    for (std::size_t pi = 0; pi < vertex->properties.size(); ++pi) {
        const Property& p = vertex->properties[pi];
        for (int k = 0; k < 6; ++k) {
            if (p.name != kWanted[k]) continue;
            if (p.is_list || (k < 3 && p.type.kind != 'f') || (k >= 3 && p.type.kind == 'f'))
                fail(path, std::string("vertex property '") + kWanted[k] + "' must be " +
                               (k < 3 ? "float or double" : "an integer (uchar)") +
                               ", found another type");
            slot[static_cast<std::size_t>(k)] = static_cast<int>(pi);
        }
    }
    if (slot[0] < 0 || slot[1] < 0 || slot[2] < 0)
        fail(path, "expected vertex properties x, y and z, found some missing");
    ColoredPly out;
    out.comments = std::move(out_comments);
    out.has_colour = slot[3] >= 0 && slot[4] >= 0 && slot[5] >= 0;
    out.points.resize(vertex->count);
    if (out.has_colour) out.rgb.resize(vertex->count);
    std::vector<double> values;  // the wanted values of one vertex, by property index

    auto store = [&](std::size_t i) {
        for (int a = 0; a < 3; ++a)
            out.points[i][a] = static_cast<float>(
                values[static_cast<std::size_t>(slot[static_cast<std::size_t>(a)])]);
        if (out.has_colour)
            for (std::size_t c = 0; c < 3; ++c)
                out.rgb[i][c] = colour_byte(values[static_cast<std::size_t>(slot[3 + c])]);
    };

    if (format == kAscii) {
        for (const Element& el : elements) {
            const bool is_vertex = &el == &*vertex;
            for (std::size_t i = 0; i < el.count; ++i) {
                std::vector<std::string_view> tok;
                do {
                    if (!lines.next(line))
                        fail(path, "expected " + std::to_string(el.count) + " '" + el.name +
                                       "' lines, found the end of the file after " +
                                       std::to_string(i));
                    tok = split_tokens(line);
                } while (tok.empty());
                if (!is_vertex) continue;
                values.assign(el.properties.size(), 0.0);
                std::size_t t = 0;
                for (std::size_t pi = 0; pi < el.properties.size(); ++pi) {
                    const Property& p = el.properties[pi];
                    std::size_t items = 1;
                    if (p.is_list) {
                        const auto c = t < tok.size() ? parse_size(tok[t]) : std::nullopt;
                        if (!c)
                            fail(path, "line " + std::to_string(lines.line_number()) +
                                           ": expected a list count");
                        items = *c;
                        ++t;
                    }
                    if (t + items > tok.size())
                        fail(path, "line " + std::to_string(lines.line_number()) +
                                       ": expected more values for a vertex, found " +
                                       std::to_string(tok.size()));
                    if (!p.is_list) {
                        const auto v = parse_double(tok[t]);
                        if (!v)
                            fail(path, "line " + std::to_string(lines.line_number()) +
                                           ": expected a number for '" + p.name + "', found '" +
                                           std::string(tok[t]) + "'");
                        values[pi] = *v;
                    }
                    t += items;
                }
                store(i);
            }
        }
        return out;
    }

    const bool big = format == kBig;
    std::size_t pos = lines.offset();
    const std::size_t end = bytes.size();
    for (const Element& el : elements) {
        const bool is_vertex = &el == &*vertex;
        for (std::size_t i = 0; i < el.count; ++i) {
            if (is_vertex) values.assign(el.properties.size(), 0.0);
            for (std::size_t pi = 0; pi < el.properties.size(); ++pi) {
                const Property& p = el.properties[pi];
                std::size_t items = 1;
                if (p.is_list) {
                    if (end - pos < p.count_type.size)
                        pos = end + 1;
                    else {
                        items = static_cast<std::size_t>(
                            std::max(0.0, load(bytes.data() + pos, p.count_type, big)));
                        pos += p.count_type.size;
                    }
                }
                if (pos > end || (end - pos) / p.type.size < items)
                    fail(path, "expected " + std::to_string(el.count) + " '" + el.name +
                                   "' items, found the end of the file at item " +
                                   std::to_string(i) + " (truncated?)");
                if (is_vertex && !p.is_list) values[pi] = load(bytes.data() + pos, p.type, big);
                pos += items * p.type.size;
            }
            if (is_vertex) store(i);
        }
        if (is_vertex) break;  // later elements (faces) are not needed
    }
    return out;
}

}  // namespace recur3d::io
