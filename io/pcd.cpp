// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/pcd.hpp"

#include <lzf.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "io/memory_limit.hpp"

namespace recur3d::io {
namespace {

static_assert(std::endian::native == std::endian::little, "PCD binary bodies are little-endian");

struct PcdField {
    std::string name;
    std::size_t size = 4;
    char type = 'F';
    std::size_t count = 1;
    std::size_t offset = 0;  // bytes into an interleaved record
    std::size_t column = 0;  // first column in an ascii line
};

struct PcdHeader {
    std::vector<PcdField> fields;
    std::size_t width = 0, height = 1, points = 0;
    bool has_points = false, has_width = false;
    Eigen::Isometry3d viewpoint = Eigen::Isometry3d::Identity();
    std::string data;
    std::size_t data_offset = 0;  // first byte after the DATA line
    std::size_t data_line = 0;    // line number of the DATA line
    std::size_t record = 0;       // bytes per interleaved binary record
    std::size_t columns = 0;      // values per ascii line
};

// LZF codes at most 264 bytes with a 3-byte back reference: no block inflates more than this.
constexpr std::uint64_t kLzfMaxRatio = 88;

[[noreturn]] void fail_line(const std::string& path, std::size_t line, const std::string& what) {
    throw std::runtime_error(path + ": line " + std::to_string(line) + ": " + what);
}

[[noreturn]] void fail_offset(const std::string& path,
                              std::size_t offset,
                              const std::string& what) {
    throw std::runtime_error(path + ": byte offset " + std::to_string(offset) + ": " + what);
}

std::string join(const std::vector<std::string_view>& tokens, std::size_t from) {
    std::string s;
    for (std::size_t i = from; i < tokens.size(); ++i) {
        if (i > from) s += ' ';
        s += tokens[i];
    }
    return s;
}

PcdHeader parse_header(const std::string& path, std::string_view bytes) {
    if (bytes.empty()) throw std::runtime_error(path + ": empty file, expected a PCD header");
    PcdHeader h;
    LineReader lines(bytes);
    std::string_view line;
    std::vector<std::size_t> sizes, counts;
    std::vector<char> types;
    std::size_t size_line = 0, type_line = 0, count_line = 0;
    while (lines.next(line)) {
        const std::size_t n = lines.line_number();
        const auto tok = split_tokens(line);
        if (tok.empty() || tok[0].front() == '#') continue;
        const std::string_view key = tok[0];
        const std::size_t nvals = tok.size() - 1;
        auto sizes_of = [&](std::vector<std::size_t>& out, const char* what) {
            out.clear();
            for (std::size_t i = 1; i < tok.size(); ++i) {
                const auto v = parse_size(tok[i]);
                if (!v || *v == 0)
                    fail_line(path, n,
                              std::string("expected positive integers after ") + what +
                                  ", found '" + std::string(tok[i]) + "'");
                out.push_back(*v);
            }
        };
        auto one_size = [&](const char* what) {
            const auto v = nvals == 1 ? parse_size(tok[1]) : std::nullopt;
            if (!v)
                fail_line(path, n,
                          std::string("expected one non-negative integer after ") + what +
                              ", found '" + join(tok, 1) + "'");
            return *v;
        };
        if (key == "VERSION") {
            continue;
        } else if (key == "FIELDS" || key == "COLUMNS") {
            h.fields.clear();
            for (std::size_t i = 1; i < tok.size(); ++i)
                h.fields.push_back(PcdField{std::string(tok[i])});
        } else if (key == "SIZE") {
            sizes_of(sizes, "SIZE");
            size_line = n;
        } else if (key == "COUNT") {
            sizes_of(counts, "COUNT");
            count_line = n;
        } else if (key == "TYPE") {
            types.clear();
            for (std::size_t i = 1; i < tok.size(); ++i) {
                if (tok[i].size() != 1 ||
                    std::string_view("FIU").find(tok[i][0]) == std::string_view::npos)
                    fail_line(
                        path, n,
                        "expected TYPE F, I or U per field, found '" + std::string(tok[i]) + "'");
                types.push_back(tok[i][0]);
            }
            type_line = n;
        } else if (key == "WIDTH") {
            h.width = one_size("WIDTH");
            h.has_width = true;
        } else if (key == "HEIGHT") {
            h.height = one_size("HEIGHT");
        } else if (key == "POINTS") {
            h.points = one_size("POINTS");
            h.has_points = true;
        } else if (key == "VIEWPOINT") {
            double v[7];
            if (nvals != 7)
                fail_line(path, n,
                          "expected 7 numbers after VIEWPOINT (tx ty tz qw qx qy qz), found " +
                              std::to_string(nvals));
            for (std::size_t i = 0; i < 7; ++i) {
                const auto d = parse_double(tok[i + 1]);
                if (!d || !std::isfinite(*d))
                    fail_line(
                        path, n,
                        "expected a number in VIEWPOINT, found '" + std::string(tok[i + 1]) + "'");
                v[i] = *d;
            }
            Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
            if (q.norm() < 1e-9)
                fail_line(path, n, "expected a unit quaternion in VIEWPOINT, found all zeros");
            h.viewpoint = Eigen::Isometry3d::Identity();
            h.viewpoint.linear() = q.normalized().toRotationMatrix();
            h.viewpoint.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
        } else if (key == "DATA") {
            const std::string kind = nvals == 1 ? std::string(tok[1]) : join(tok, 1);
            if (kind != "ascii" && kind != "binary" && kind != "binary_compressed")
                fail_line(path, n,
                          "expected DATA ascii, binary or binary_compressed, found '" + kind + "'");
            h.data = kind;
            h.data_offset = lines.offset();
            h.data_line = n;
            break;
        } else {
            fail_line(path, n,
                      "expected a PCD header keyword (VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, "
                      "HEIGHT, VIEWPOINT, POINTS, DATA), found '" +
                          std::string(line.substr(0, 60)) + "'");
        }
    }
    if (h.data.empty())
        throw std::runtime_error(path + ": expected a DATA line ending the PCD header, found none");
    const std::size_t nf = h.fields.size();
    if (nf == 0)
        throw std::runtime_error(path + ": expected a FIELDS line in the header, found none");
    if (sizes.size() != nf)
        fail_line(path, size_line,
                  "expected " + std::to_string(nf) + " SIZE values (one per field), found " +
                      std::to_string(sizes.size()));
    if (types.size() != nf)
        fail_line(path, type_line,
                  "expected " + std::to_string(nf) + " TYPE values (one per field), found " +
                      std::to_string(types.size()));
    if (counts.empty()) counts.assign(nf, 1);  // COUNT is optional before v0.7
    if (counts.size() != nf)
        fail_line(path, count_line,
                  "expected " + std::to_string(nf) + " COUNT values (one per field), found " +
                      std::to_string(counts.size()));
    // Declared sizes are untrusted: every product and sum is checked before it is used.
    std::size_t offset = 0, column = 0;
    for (std::size_t i = 0; i < nf; ++i) {
        h.fields[i].size = sizes[i];
        h.fields[i].type = types[i];
        h.fields[i].count = counts[i];
        h.fields[i].offset = offset;
        h.fields[i].column = column;
        const std::string where = path + ": line " + std::to_string(size_line) + ": field '" +
                                  h.fields[i].name + "' SIZE x COUNT";
        offset = checked_add(where, offset, checked_mul(where, sizes[i], counts[i]));
        column = checked_add(path + ": COUNT", column, counts[i]);
    }
    h.record = offset;
    h.columns = column;
    const std::string wh = path + ": WIDTH x HEIGHT";
    if (!h.has_points) {
        if (!h.has_width)
            throw std::runtime_error(path +
                                     ": expected POINTS or WIDTH in the header, found neither");
        h.points = checked_mul(wh, h.width, h.height);
    }
    if (h.has_width && h.points != checked_mul(wh, h.width, h.height))
        throw std::runtime_error(path + ": POINTS " + std::to_string(h.points) +
                                 " does not equal WIDTH x HEIGHT = " + std::to_string(h.width) +
                                 " x " + std::to_string(h.height));
    return h;
}

const PcdField& xyz_field(const std::string& path, const PcdHeader& h, const char* name) {
    for (const auto& f : h.fields) {
        if (f.name != name) continue;
        if (f.type != 'F' || (f.size != 4 && f.size != 8) || f.count != 1)
            throw std::runtime_error(path + ": field '" + name +
                                     "' must be float (TYPE F, SIZE 4 or 8, COUNT 1), found TYPE " +
                                     f.type + " SIZE " + std::to_string(f.size) + " COUNT " +
                                     std::to_string(f.count));
        return f;
    }
    std::string names;
    for (const auto& f : h.fields) names += (names.empty() ? "" : " ") + f.name;
    throw std::runtime_error(path + ": expected fields x, y and z, found '" + names + "'");
}

double load_float(const char* p, std::size_t size) {
    if (size == 4) {
        float f;
        std::memcpy(&f, p, 4);
        return f;
    }
    double d;
    std::memcpy(&d, p, 8);
    return d;
}

}  // namespace

RawScan read_pcd_raw(const std::string& path, const InputConfig& config) {
    const std::string bytes = read_file_bytes(path);
    const PcdHeader h = parse_header(path, bytes);
    const PcdField* xyz[3] = {&xyz_field(path, h, "x"), &xyz_field(path, h, "y"),
                              &xyz_field(path, h, "z")};
    const std::size_t record = h.record, columns = h.columns;
    const std::size_t n = h.points;
    const double scale = unit_scale(config, 1.0);
    const std::string_view body = std::string_view(bytes).substr(h.data_offset);

    // The header's point count against the bytes that follow it, before anything is allocated.
    // Ascii: a line of C values takes at least 2C bytes ("0 0 0\n"), the last one 2C − 1, so at
    // most `most` points can follow; the parser below reports what is wrong with the lines.
    std::size_t most = n;
    if (h.data == "ascii") {
        most = std::min(n, (body.size() + 1) / 2 / columns);
    } else if (h.data == "binary") {
        const std::size_t need = checked_mul(path + ": POINTS x record bytes", n, record);
        if (body.size() < need)
            fail_offset(path, h.data_offset + body.size(),
                        "expected " + std::to_string(n) + " points x " + std::to_string(record) +
                            " bytes = " + std::to_string(need) +
                            " bytes of binary data, found only " + std::to_string(body.size()) +
                            " (file truncated?)");
        if (body.size() > need)
            fail_offset(path, h.data_offset + need,
                        "expected the end of the file after " + std::to_string(n) +
                            " points (POINTS), found " + std::to_string(body.size() - need) +
                            " more bytes");
    } else {
        // binary_compressed: LZF inflates at most kLzfMaxRatio times (checked below).
        most = std::min(n, body.size() / record * kLzfMaxRatio + 1);
    }
    check_point_memory(path, most);

    RawScan raw;
    raw.name = file_stem(path);
    raw.source = path;
    raw.T_file_sensor = h.viewpoint;
    raw.T_file_sensor.translation() *= scale;

    if (h.data == "ascii") {
        raw.points.reserve(most);
        LineReader lines(body);
        std::string_view line;
        std::size_t k = 0;
        while (lines.next(line)) {
            const std::size_t line_no = h.data_line + lines.line_number();
            const auto tok = split_tokens(line);
            if (tok.empty()) continue;
            if (k == n)
                fail_line(path, line_no,
                          "expected " + std::to_string(n) + " points (POINTS), found more data");
            if (tok.size() != columns)
                fail_line(path, line_no,
                          "expected " + std::to_string(columns) +
                              " values (one per field "
                              "column), found " +
                              std::to_string(tok.size()));
            Eigen::Vector3d p;
            for (int a = 0; a < 3; ++a) {
                const auto v = parse_double(tok[xyz[a]->column]);
                if (!v)
                    fail_line(path, line_no,
                              "expected a number for field '" + xyz[a]->name + "', found '" +
                                  std::string(tok[xyz[a]->column]) + "'");
                p[a] = *v * scale;
            }
            raw.points.push_back(p);
            ++k;
        }
        if (k != n)
            throw std::runtime_error(path + ": expected " + std::to_string(n) +
                                     " points (POINTS), found only " + std::to_string(k) +
                                     " data lines");
        return raw;
    }

    if (h.data == "binary") {
        raw.points.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
            const char* rec = body.data() + k * record;
            for (int a = 0; a < 3; ++a)
                raw.points[k][a] = load_float(rec + xyz[a]->offset, xyz[a]->size) * scale;
        }
        return raw;
    }

    // binary_compressed (PCL): uint32 compressed size, uint32 uncompressed size, one LZF
    // block; decompressed, the data is a structure of arrays, field after field.
    if (body.size() < 8)
        fail_offset(path, h.data_offset + body.size(),
                    "expected 8 bytes of compressed and uncompressed sizes, found " +
                        std::to_string(body.size()));
    std::uint32_t csize = 0, usize = 0;
    std::memcpy(&csize, body.data(), 4);
    std::memcpy(&usize, body.data() + 4, 4);
    const std::size_t need = checked_mul(path + ": POINTS x record bytes", n, record);
    if (usize != need)
        fail_offset(path, h.data_offset + 4,
                    "expected an uncompressed size of " + std::to_string(n) + " points x " +
                        std::to_string(record) + " bytes = " + std::to_string(need) + ", found " +
                        std::to_string(usize));
    if (body.size() - 8 < csize)
        fail_offset(path, h.data_offset + body.size(),
                    "expected " + std::to_string(csize) + " bytes of LZF data, found only " +
                        std::to_string(body.size() - 8) + " (file truncated?)");
    if (need > std::uint64_t{csize} * kLzfMaxRatio)
        fail_offset(path, h.data_offset,
                    "expected at most " + std::to_string(kLzfMaxRatio) +
                        " times the compressed size, found " + std::to_string(need) +
                        " bytes declared for " + std::to_string(csize) +
                        " bytes of LZF data (corrupt sizes)");
    check_memory(path, "the uncompressed binary_compressed block", need);
    // Bytes after the LZF block are ignored: PCL's writer leaves padding there.
    std::vector<char> soa(need);
    raw.points.resize(n);
    if (need > 0) {
        const unsigned got =
            lzf_decompress(body.data() + 8, csize, soa.data(), static_cast<unsigned>(need));
        if (got != need)
            fail_offset(path, h.data_offset + 8,
                        "expected LZF data that decompresses to " + std::to_string(need) +
                            " bytes, found corrupt data (decompressed " + std::to_string(got) +
                            ")");
    }
    for (int a = 0; a < 3; ++a) {
        const char* block = soa.data() + n * xyz[a]->offset;
        const std::size_t size = xyz[a]->size;
        for (std::size_t k = 0; k < n; ++k)
            raw.points[k][a] = load_float(block + k * size, size) * scale;
    }
    return raw;
}

Scan read_pcd(const std::string& path, const InputConfig& config) {
    return finish_scan(read_pcd_raw(path, config), config);
}

void write_pcd(const std::string& path, const Scan& scan, PcdEncoding encoding) {
    const std::size_t n = scan.points.size();
    std::string out;
    out.reserve(256 + n * (encoding == PcdEncoding::kAscii ? 36 : 12));
    out += "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\n";
    out += "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
    out += "WIDTH " + std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT";
    const Eigen::Vector3d t = scan.T_world_sensor.translation();
    const Eigen::Quaterniond q(scan.T_world_sensor.rotation());
    for (const double v : {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()}) {
        out += ' ';
        append_number(out, v);
    }
    out += "\nPOINTS " + std::to_string(n) + "\n";
    switch (encoding) {
        case PcdEncoding::kAscii:
            out += "DATA ascii\n";
            for (const auto& p : scan.points) {
                append_number(out, p.x());
                out += ' ';
                append_number(out, p.y());
                out += ' ';
                append_number(out, p.z());
                out += '\n';
            }
            break;
        case PcdEncoding::kBinary:
            out += "DATA binary\n";
            for (const auto& p : scan.points)
                out.append(reinterpret_cast<const char*>(p.data()), 12);
            break;
        case PcdEncoding::kBinaryCompressed: {
            out += "DATA binary_compressed\n";
            std::vector<float> soa(3 * n);
            for (std::size_t k = 0; k < n; ++k)
                for (std::size_t a = 0; a < 3; ++a)
                    soa[a * n + k] = scan.points[k][static_cast<Eigen::Index>(a)];
            const std::size_t usize = 12 * n;
            // LZF can expand incompressible data slightly; this bound always fits.
            std::vector<char> comp(usize + usize / 16 + 64);
            unsigned csize = 0;
            if (usize > 0) {
                csize = lzf_compress(soa.data(), static_cast<unsigned>(usize), comp.data(),
                                     static_cast<unsigned>(comp.size()));
                if (csize == 0)
                    throw std::runtime_error(path + ": LZF compression failed for " +
                                             std::to_string(n) + " points");
            }
            const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(csize),
                                            static_cast<std::uint32_t>(usize)};
            out.append(reinterpret_cast<const char*>(sizes), 8);
            out.append(comp.data(), csize);
            break;
        }
    }
    write_file_atomic(path, out);
}

}  // namespace recur3d::io
