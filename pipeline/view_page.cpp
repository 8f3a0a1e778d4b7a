// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/view_page.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace recur3d::pipeline {
namespace {

constexpr std::string_view kTitleMarker = "__RECUR3D_TITLE__";
constexpr std::string_view kDataMarker = "<!--RECUR3D_DATA-->";

std::size_t count_of(std::string_view text, std::string_view what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string_view::npos;
         at = text.find(what, at + what.size()))
        ++n;
    return n;
}

void append_json_number(std::string& out, double v) {
    if (!std::isfinite(v)) {
        out += "null";  // JSON has no NaN or infinity; the page shows an empty value
        return;
    }
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, end);
}

void append_json_number(std::string& out, std::uint64_t v) {
    char buf[24];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, end);
}

void append_rgb(std::string& out, const ViewRgb& c) {
    out +=
        '[' + std::to_string(c[0]) + ',' + std::to_string(c[1]) + ',' + std::to_string(c[2]) + ']';
}

void append_vec3(std::string& out, const Eigen::Vector3d& v) {
    out += '[';
    for (int i = 0; i < 3; ++i) {
        if (i) out += ',';
        append_json_number(out, v[i]);
    }
    out += ']';
}

// The binary arrays of the page, in the order they are written.
struct Blob {
    std::string name;
    std::string type;  // float32, uint16, uint8
    std::size_t length = 0;
    std::vector<std::uint8_t> bytes;
};

template <class T>
Blob make_blob(std::string name, std::string type, const std::vector<T>& values) {
    Blob b{std::move(name), std::move(type), values.size(), {}};
    b.bytes.resize(values.size() * sizeof(T));
    if (!values.empty()) std::memcpy(b.bytes.data(), values.data(), b.bytes.size());
    return b;
}

// The q-quantile of v (nearest rank), v reordered.
float quantile(std::vector<float>& v, double q) {
    if (v.empty()) return 0.0f;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

void check_layer(const ViewLayer& layer) {
    if (layer.key.empty() ||
        layer.key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
        throw std::invalid_argument("view layer key '" + layer.key + "': use [a-z0-9_]+");
    if (!layer.ids.empty() && layer.ids.size() != layer.points.size())
        throw std::invalid_argument("view layer " + layer.key + ": " +
                                    std::to_string(layer.ids.size()) + " ids for " +
                                    std::to_string(layer.points.size()) + " points");
}

}  // namespace

std::string base64_encode(std::span<const std::uint8_t> bytes) {
    static constexpr char kAlphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve(4 * ((bytes.size() + 2) / 3));
    std::size_t i = 0;
    for (; i + 3 <= bytes.size(); i += 3) {
        const std::uint32_t v =
            (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8) | bytes[i + 2];
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += kAlphabet[(v >> 6) & 63];
        out += kAlphabet[v & 63];
    }
    if (const std::size_t rest = bytes.size() - i; rest > 0) {
        std::uint32_t v = std::uint32_t{bytes[i]} << 16;
        if (rest == 2) v |= std::uint32_t{bytes[i + 1]} << 8;
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

std::string json_string(std::string_view text) {
    std::string out = "\"";
    const auto hex4 = [&out](unsigned v) {
        static constexpr char kHex[] = "0123456789abcdef";
        out += "\\u";
        for (int shift = 12; shift >= 0; shift -= 4) out += kHex[(v >> shift) & 15];
    };
    for (std::size_t i = 0; i < text.size();) {
        const auto c = static_cast<unsigned char>(text[i]);
        if (c < 0x80) {
            switch (c) {
                case '"':
                    out += "\\\"";
                    break;
                case '\\':
                    out += "\\\\";
                    break;
                case '\n':
                    out += "\\n";
                    break;
                case '\t':
                    out += "\\t";
                    break;
                case '\r':
                    out += "\\r";
                    break;
                case '<':
                case '>':
                case '&':
                    hex4(c);
                    break;
                default:
                    if (c < 0x20 || c == 0x7f)
                        hex4(c);
                    else
                        out += static_cast<char>(c);
            }
            ++i;
            continue;
        }
        // A UTF-8 sequence: copied if well-formed, U+2028/U+2029 escaped (they end a line in
        // older JavaScript), anything else replaced by U+FFFD.
        const std::size_t len = c >= 0xf0 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 ? 2 : 0;
        bool ok = len > 0 && c < 0xf5 && i + len <= text.size();
        std::uint32_t cp = len == 4 ? c & 7u : len == 3 ? c & 15u : c & 31u;
        for (std::size_t k = 1; ok && k < len; ++k) {
            const auto cc = static_cast<unsigned char>(text[i + k]);
            ok = (cc & 0xc0) == 0x80;
            cp = (cp << 6) | (cc & 63u);
        }
        ok = ok && !(len == 3 && (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff))) &&
             !(len == 4 && (cp < 0x10000 || cp > 0x10ffff));
        if (!ok) {
            hex4(0xfffd);
            ++i;
        } else if (cp == 0x2028 || cp == 0x2029) {
            hex4(cp);
            i += len;
        } else {
            out.append(text.substr(i, len));
            i += len;
        }
    }
    return out + "\"";
}

std::string html_text(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&#39;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::vector<std::uint32_t> view_order(std::size_t n, std::uint64_t seed) {
    if (n > std::numeric_limits<std::uint32_t>::max())
        throw std::invalid_argument("view_order: more than 2^32 points in a layer");
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
    std::uint64_t state = seed;
    const auto next = [&state] {  // SplitMix64
        std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    };
    // Fisher–Yates; j = next() mod (i+1) is biased by at most (i+1)/2^64, nothing a picture shows.
    for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[next() % i]);
    return order;
}

std::string render_view_page(const ViewPage& page, std::string_view html_template) {
    if (count_of(html_template, kTitleMarker) != 1 || count_of(html_template, kDataMarker) != 1)
        throw std::invalid_argument("the view page template must hold " +
                                    std::string(kTitleMarker) + " and " + std::string(kDataMarker) +
                                    " once each (rebuild it: node web/build.mjs)");
    for (std::size_t i = 0; i < page.layers.size(); ++i) {
        check_layer(page.layers[i]);
        for (std::size_t k = 0; k < i; ++k)
            if (page.layers[k].key == page.layers[i].key)
                throw std::invalid_argument("view layer key " + page.layers[i].key + " used twice");
    }
    for (const ViewWord& w : page.words)
        if (w.id >= kViewNoWord)
            throw std::invalid_argument("word id " + std::to_string(w.id) +
                                        " does not fit the page's 16-bit word ids");

    // Centre: the middle of the bounding box of every layer, so that float32 keeps its
    // precision near the scene (positions are stored relative to it).
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    std::size_t total = 0;
    for (const ViewLayer& l : page.layers) {
        total += l.points.size();
        for (const Point3f& p : l.points) {
            lo = lo.cwiseMin(p.cast<double>());
            hi = hi.cwiseMax(p.cast<double>());
        }
    }
    if (total == 0) lo = hi = Eigen::Vector3d::Zero();
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    const auto rel = [&centre](const Point3f& p) {
        return (p.cast<double>() - centre).cast<float>();
    };

    // The initial view fits the 1–99 % box of a sample (as render/auto_camera), and the
    // height colours span the 1–99 % z range of the height-coloured layers (all if none).
    const std::size_t stride = std::max<std::size_t>(1, total / 400000);
    std::array<std::vector<float>, 3> sample;
    std::vector<float> z_sample;
    const bool any_height =
        std::any_of(page.layers.begin(), page.layers.end(),
                    [](const ViewLayer& l) { return l.colouring == ViewColouring::kHeight; });
    std::size_t seen = 0;
    for (const ViewLayer& l : page.layers)
        for (const Point3f& p : l.points)
            if (seen++ % stride == 0) {
                const Point3f r = rel(p);
                for (int a = 0; a < 3; ++a) sample[a].push_back(r[a]);
                if (!any_height || l.colouring == ViewColouring::kHeight) z_sample.push_back(r.z());
            }
    Eigen::Vector3d box_lo, box_hi;
    for (int a = 0; a < 3; ++a) {
        box_lo[a] = quantile(sample[a], 0.01);
        box_hi[a] = quantile(sample[a], 0.99);
    }
    const double z_lo = quantile(z_sample, 0.01), z_hi = quantile(z_sample, 0.99);

    std::vector<Blob> blobs;
    std::string layers_json = "[";
    for (std::size_t li = 0; li < page.layers.size(); ++li) {
        const ViewLayer& l = page.layers[li];
        // Written in a fixed random order: the first k points are a uniform sample.
        const std::vector<std::uint32_t> order =
            view_order(l.points.size(), 0x7265637572336400ull + li);
        std::vector<float> xyz(3 * l.points.size());
        for (std::size_t i = 0; i < order.size(); ++i) {
            const Point3f r = rel(l.points[order[i]]);
            for (int a = 0; a < 3; ++a) xyz[3 * i + static_cast<std::size_t>(a)] = r[a];
        }
        blobs.push_back(make_blob(l.key + "_xyz", "float32", xyz));
        std::string ids_name;
        if (!l.ids.empty()) {
            ids_name = l.key + "_ids";
            const std::uint16_t max_id = *std::max_element(l.ids.begin(), l.ids.end());
            if (max_id < 256) {
                std::vector<std::uint8_t> ids(order.size());
                for (std::size_t i = 0; i < order.size(); ++i)
                    ids[i] = static_cast<std::uint8_t>(l.ids[order[i]]);
                blobs.push_back(make_blob(ids_name, "uint8", ids));
            } else {
                std::vector<std::uint16_t> ids(order.size());
                for (std::size_t i = 0; i < order.size(); ++i) ids[i] = l.ids[order[i]];
                blobs.push_back(make_blob(ids_name, "uint16", ids));
            }
        }
        static constexpr const char* kColouring[] = {"constant", "word", "height"};
        if (li) layers_json += ',';
        layers_json += "{\"key\":" + json_string(l.key) + ",\"label\":" + json_string(l.label) +
                       ",\"note\":" + json_string(l.note) + ",\"colouring\":\"" +
                       kColouring[static_cast<int>(l.colouring)] + "\",\"colour\":";
        append_rgb(layers_json, l.colour);
        layers_json += ",\"visible\":" + std::string(l.visible ? "true" : "false") +
                       ",\"points\":" + std::to_string(l.points.size()) +
                       ",\"positions\":" + json_string(l.key + "_xyz") +
                       ",\"ids\":" + (ids_name.empty() ? "null" : json_string(ids_name)) + "}";
    }
    layers_json += "]";

    // Words (CSR: each word's points at `offset` in word_points) and instances (row-major
    // rotation, then the translation relative to the centre: 12 float32 each).
    std::vector<float> word_points;
    std::string words_json = "[";
    for (std::size_t i = 0; i < page.words.size(); ++i) {
        const ViewWord& w = page.words[i];
        if (i) words_json += ',';
        words_json += "{\"id\":" + std::to_string(w.id) +
                      ",\"instances\":" + std::to_string(w.instances) +
                      ",\"points\":" + std::to_string(w.points.size()) +
                      ",\"offset\":" + std::to_string(word_points.size() / 3) + "}";
        for (const Point3f& p : w.points)
            word_points.insert(word_points.end(), {p.x(), p.y(), p.z()});
    }
    words_json += "]";
    std::vector<std::uint16_t> instance_words;
    std::vector<float> transforms;
    for (const ViewInstance& inst : page.instances) {
        if (inst.word >= kViewNoWord)
            throw std::invalid_argument("instance of word " + std::to_string(inst.word) +
                                        ": does not fit the page's 16-bit word ids");
        instance_words.push_back(static_cast<std::uint16_t>(inst.word));
        const Eigen::Matrix3d R = inst.T_world_word.linear();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) transforms.push_back(static_cast<float>(R(r, c)));
        const Eigen::Vector3d t = inst.T_world_word.translation() - centre;
        for (int a = 0; a < 3; ++a) transforms.push_back(static_cast<float>(t[a]));
    }
    blobs.push_back(make_blob("word_points", "float32", word_points));
    blobs.push_back(make_blob("instance_words", "uint16", instance_words));
    blobs.push_back(make_blob("instance_transforms", "float32", transforms));

    std::string meta =
        "{\"format\":\"recur3d.view\",\"version\":1,\"title\":" + json_string(page.title) +
        ",\"subtitle\":" + json_string(page.subtitle) + ",\"centre\":";
    append_vec3(meta, centre);
    meta += ",\"box\":{\"lo\":";
    append_vec3(meta, box_lo);
    meta += ",\"hi\":";
    append_vec3(meta, box_hi);
    meta += "},\"zRange\":[";
    append_json_number(meta, z_lo);
    meta += ',';
    append_json_number(meta, z_hi);
    meta += "],\"zExtent\":[";
    append_json_number(meta, total ? lo.z() - centre.z() : 0.0);
    meta += ',';
    append_json_number(meta, total ? hi.z() - centre.z() : 0.0);
    meta += "],\"clipZ\":";
    if (page.clip_z_m)
        append_json_number(meta, *page.clip_z_m - centre.z());
    else
        meta += "null";
    meta += ",\"background\":";
    append_rgb(meta, page.background);
    meta += ",\"colours\":{\"mostFrequent\":";
    append_rgb(meta, kViewMostFrequent);
    meta += ",\"otherWords\":";
    append_rgb(meta, kViewOtherWords);
    meta += ",\"uncovered\":";
    append_rgb(meta, kViewUncovered);
    meta += ",\"highlight\":";
    append_rgb(meta, kViewHighlight);
    meta += ",\"direct\":";
    append_rgb(meta, kViewDirect);
    meta += "},\"layers\":" + layers_json;
    meta += ",\"deltaM\":";
    append_json_number(meta, page.delta_m);
    meta += ",\"mostFrequentWord\":" + (page.most_frequent_word >= kViewNoWord
                                            ? std::string("-1")
                                            : std::to_string(page.most_frequent_word));
    meta += ",\"noWordId\":" + std::to_string(kViewNoWord) + ",\"words\":" + words_json +
            ",\"wordPoints\":\"word_points\",\"instanceWords\":\"instance_words\","
            "\"instanceTransforms\":\"instance_transforms\",\"scans\":[";
    for (std::size_t i = 0; i < page.scans.size(); ++i) {
        if (i) meta += ',';
        meta += "{\"name\":" + json_string(page.scans[i].first) +
                ",\"points\":" + std::to_string(page.scans[i].second) + "}";
    }
    meta += "],\"history\":{";
    const auto column = [&](const char* name, auto get) {
        meta += json_string(name) + ":[";
        for (std::size_t i = 0; i < page.history.size(); ++i) {
            if (i) meta += ',';
            append_json_number(meta, get(page.history[i]));
        }
        meta += ']';
    };
    column("round", [](const RoundRecord& r) { return std::uint64_t{r.round}; });
    meta += ',';
    column("alphabetSize", [](const RoundRecord& r) { return std::uint64_t{r.alphabet_size}; });
    meta += ',';
    column("bic", [](const RoundRecord& r) { return r.bic; });
    meta += ',';
    column("accepted",
           [](const RoundRecord& r) { return std::uint64_t{r.accepted_feature >= 0 ? 1u : 0u}; });
    meta += "},\"metrics\":[";
    for (std::size_t i = 0; i < page.metrics.size(); ++i) {
        if (i) meta += ',';
        meta += '[';
        meta += json_string(page.metrics[i].first);
        meta += ',';
        meta += json_string(page.metrics[i].second);
        meta += ']';
    }
    meta += "],\"blobs\":{";
    for (std::size_t i = 0; i < blobs.size(); ++i) {
        if (i) meta += ',';
        meta += json_string(blobs[i].name) + ":{\"type\":\"" + blobs[i].type +
                "\",\"length\":" + std::to_string(blobs[i].length) + "}";
    }
    meta += "}}";

    std::string data =
        "<script type=\"application/json\" id=\"recur3d-meta\">" + meta + "</script>\n";
    for (const Blob& b : blobs) {
        data += "<script type=\"application/octet-stream\" id=\"recur3d-blob-" + b.name +
                "\" data-type=\"" + b.type + "\" data-length=\"" + std::to_string(b.length) +
                "\" data-bytes=\"" + std::to_string(b.bytes.size()) + "\">";
        data += base64_encode(b.bytes);
        data += "</script>\n";
    }

    std::string html;
    html.reserve(html_template.size() + data.size() + page.title.size() * 6);
    const std::size_t t = html_template.find(kTitleMarker);
    const std::size_t d = html_template.find(kDataMarker);
    if (t > d) throw std::invalid_argument("the view page template has its data before its title");
    html.append(html_template.substr(0, t));
    html += html_text(page.title);
    html.append(html_template.substr(t + kTitleMarker.size(), d - t - kTitleMarker.size()));
    html += data;
    html.append(html_template.substr(d + kDataMarker.size()));
    return html;
}

}  // namespace recur3d::pipeline
