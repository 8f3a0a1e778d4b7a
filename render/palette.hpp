// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// How reconstructions and scans are coloured in pictures, with the legend that says so.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "render/legend.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// Okabe & Ito's colour-blind-safe qualitative palette without its black (black marks data
/// points no word explains): orange, sky blue, bluish green, yellow, blue, vermilion, purple.
inline constexpr std::array<Rgb, 7> kWordPalette{{{230, 159, 0},
                                                  {86, 180, 233},
                                                  {0, 158, 115},
                                                  {240, 228, 66},
                                                  {0, 114, 178},
                                                  {213, 94, 0},
                                                  {204, 121, 167}}};
inline constexpr Rgb kOtherWordsColour{175, 175, 175};   ///< words beyond the palette
inline constexpr Rgb kPaperMostUsedColour{255, 210, 0};  ///< the paper's yellow
inline constexpr Rgb kPaperOtherColour{40, 110, 230};    ///< the paper's blue
inline constexpr Rgb kUncoveredColour{0, 0, 0};          ///< data points no word explains
inline constexpr Rgb kPlainColour{95, 95, 110};          ///< ColourScheme::kPlain

/// A word's share of the reconstruction: instances × its points (before ε-thinning).
struct WordShare {
    std::uint32_t word = 0;
    std::size_t instances = 0;
    std::size_t points = 0;  ///< instances × |s_w|
    double share = 0.0;      ///< points / Σ points, in [0, 1]
};

/// Every word with at least one instance, largest share first (ties: lower id first). Ranking
/// by points rather than instances: a 3-point word placed in thousands of sparse far cells has
/// the most instances but draws few points, while a wall's word with fewer instances draws much
/// of the scene; the share of points is what a picture shows.
std::vector<WordShare> word_shares(const Alphabet& alphabet, const Model& model);

/// The height ramp of height_colours: z between the 1st and 99th percentile of the points.
struct HeightRamp {
    double z0 = 0.0;  ///< z of the first colour
    double z1 = 1.0;  ///< z of the last colour, > z0
    Rgb at(double z) const;
};
HeightRamp height_ramp(std::span<const Point3f> points);
/// The ramp as a legend colour bar ("height z [m]").
ColourBar height_bar(const HeightRamp& ramp);

/// Colours for R̂ (`word[i]` is the word of point i) and a legend that says what they mean. The
/// `uncovered` data points, if any, are appended to the picture in black by the caller; pass
/// their count so the legend lists them. kHeight colours by z of `points`.
struct Colouring {
    std::vector<Rgb> rgb;  ///< one per R̂ point
    Legend legend;
};
Colouring colour_words(const Alphabet& alphabet,
                       const Model& model,
                       std::span<const Point3f> points,
                       std::span<const std::uint32_t> word,
                       ColourScheme scheme,
                       std::size_t uncovered);

}  // namespace recur3d
