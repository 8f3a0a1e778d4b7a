// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/xyz.hpp"

#include <stdexcept>
#include <string_view>

namespace recur3d::io {

RawScan read_xyz_raw(const std::string& path, const InputConfig& config) {
    const std::string bytes = read_file_bytes(path);
    if (bytes.empty()) throw std::runtime_error(path + ": empty file, expected lines of 'x y z'");
    const double scale = unit_scale(config, 1.0);
    RawScan raw;
    raw.name = file_stem(path);
    raw.source = path;
    LineReader lines(bytes);
    std::string_view line;
    while (lines.next(line)) {
        const std::size_t hash = line.find('#');
        if (hash != std::string_view::npos) line = line.substr(0, hash);
        const auto tok = split_tokens(line, true);
        if (tok.empty()) continue;
        const std::string where = path + ": line " + std::to_string(lines.line_number()) + ": ";
        if (tok.size() < 3)
            throw std::runtime_error(where + "expected at least 3 numbers (x y z), found " +
                                     std::to_string(tok.size()));
        Eigen::Vector3d p;
        for (int a = 0; a < 3; ++a) {
            const auto v = parse_double(tok[static_cast<std::size_t>(a)]);
            if (!v)
                throw std::runtime_error(where + "column " + std::to_string(a + 1) +
                                         ": expected a number, found '" +
                                         std::string(tok[static_cast<std::size_t>(a)]) + "'");
            p[a] = *v * scale;
        }
        raw.points.push_back(p);
    }
    if (raw.points.empty())
        throw std::runtime_error(path +
                                 ": expected lines of 'x y z', found no points (only "
                                 "comments or blank lines)");
    return raw;
}

Scan read_xyz(const std::string& path, const InputConfig& config) {
    return finish_scan(read_xyz_raw(path, config), config);
}

void write_xyz(const std::string& path, const PointCloud& points) {
    if (points.empty())
        throw std::runtime_error(path + ": refusing to write an empty XYZ file (no points)");
    std::string out;
    out.reserve(points.size() * 36 + 32);
    out += "# x y z (written by recur3d)\n";
    for (const auto& p : points) {
        append_number(out, p.x());
        out += ' ';
        append_number(out, p.y());
        out += ' ';
        append_number(out, p.z());
        out += '\n';
    }
    write_file_atomic(path, out);
}

}  // namespace recur3d::io
