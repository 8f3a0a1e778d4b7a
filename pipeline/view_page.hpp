// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The page of `recur3d view`: what it shows (ViewPage, plain data) and the writer that puts it
// into the page template built from web/ (three.js and web/src/viewer.js). The writer centres
// the points, writes every layer in a fixed pseudo-random order (so that the page decimates by
// drawing a prefix), and embeds the arrays as base64 (float32 positions, uint8/uint16 ids) and
// the rest as one JSON object; the format is in web/README.md.
//
// Usage:
//   ViewPage page;                     // filled by pipeline/view_command.cpp
//   page.layers.push_back(...);
//   const std::string html = render_view_page(page, web::viewer_template());
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "stages/learning_records.hpp"
#include "stages/types.hpp"

namespace recur3d::pipeline {

using ViewRgb = std::array<std::uint8_t, 3>;

/// Id of a point of a word-coloured layer that belongs to no word (an .r3d's directly coded
/// points); word ids must be below it.
inline constexpr std::uint16_t kViewNoWord = 0xFFFF;

/// How the page colours a layer's points.
enum class ViewColouring {
    kConstant,  ///< ViewLayer::colour
    kWord,      ///< by id: the most frequent word, other words, kViewNoWord, the selected word
    kHeight,    ///< by z (or by scan, ids = scan index, when the user picks it)
};

/// One layer of points with its own toggle.
struct ViewLayer {
    std::string key;    ///< [a-z0-9_]+, unique: element id "layer-KEY" and array names
    std::string label;  ///< next to the toggle
    std::string note;   ///< a line under the toggle ("" = none)
    ViewColouring colouring = ViewColouring::kConstant;
    ViewRgb colour{0, 0, 0};         ///< for kConstant
    bool visible = true;             ///< when the page opens
    PointCloud points;               ///< world frame, metres
    std::vector<std::uint16_t> ids;  ///< per point (word id or scan index), or empty
};

/// A word of the gallery.
struct ViewWord {
    std::uint32_t id = 0;       ///< index into the alphabet, < kViewNoWord
    std::size_t instances = 0;  ///< instances of it in the model, >= 1
    PointCloud points;          ///< in the word's own frame, metres
};

/// An instance, for the highlight of its word: the word's points placed by T (Eq. 2).
struct ViewInstance {
    std::uint32_t word = 0;
    Eigen::Isometry3d T_world_word = Eigen::Isometry3d::Identity();
};

/// Everything the page shows.
struct ViewPage {
    std::string title;
    std::string subtitle;  ///< the files it was made from; '\n' breaks lines
    std::vector<ViewLayer> layers;
    std::vector<ViewWord> words;          ///< words with instances (the gallery)
    std::vector<ViewInstance> instances;  ///< every instance of those words
    double delta_m = 0.0;                 ///< word radius δ (the gallery's scale); 0 = unknown
    std::uint32_t most_frequent_word = kViewNoWord;  ///< coloured yellow; kViewNoWord = none
    std::vector<std::pair<std::string, std::size_t>> scans;    ///< name and points of each scan
    std::vector<RoundRecord> history;                          ///< the BIC curve (may be empty)
    std::vector<std::pair<std::string, std::string>> metrics;  ///< label, formatted value
    std::optional<double> clip_z_m;  ///< world z above which nothing is drawn at first
    ViewRgb background{255, 255, 255};
};

/// The colours the page uses (the paper's figures: the most frequent word yellow, other words
/// blue, uncovered data points black; the selected word magenta).
inline constexpr ViewRgb kViewMostFrequent{255, 210, 0};
inline constexpr ViewRgb kViewOtherWords{40, 110, 230};
inline constexpr ViewRgb kViewUncovered{0, 0, 0};
inline constexpr ViewRgb kViewHighlight{230, 0, 140};
inline constexpr ViewRgb kViewDirect{20, 150, 110};  ///< an .r3d's directly coded points

/// The page: `html_template` (web/build.mjs's output) with its title marker replaced by the
/// escaped title and its data marker by the data scripts. Throws std::invalid_argument for a bad
/// layer (key, ids of the wrong length, a word id >= kViewNoWord) or a template without exactly
/// one of each marker.
std::string render_view_page(const ViewPage& page, std::string_view html_template);

/// RFC 4648 base64 with padding: 4·ceil(n/3) characters.
std::string base64_encode(std::span<const std::uint8_t> bytes);

/// A JSON string literal (quotes included) that is also safe inside an HTML <script> element:
/// '<', '>' and '&' are written \u003c, \u003e, \u0026 (so no "</script" or "<!--" can appear),
/// U+2028/U+2029 escaped, control characters as \uXXXX. Invalid UTF-8 bytes become U+FFFD.
std::string json_string(std::string_view text);

/// Text for an HTML element or attribute: & < > " ' as character references.
std::string html_text(std::string_view text);

/// A permutation of 0..n-1 from `seed` (SplitMix64 and Fisher–Yates), the same on every
/// machine: the order the page's layers are written in.
std::vector<std::uint32_t> view_order(std::size_t n, std::uint64_t seed);

}  // namespace recur3d::pipeline
