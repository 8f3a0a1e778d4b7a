// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "render/palette.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace recur3d {
namespace {

// Dark slate low, grey-green middle, sand high: floors and walls read apart.
constexpr std::array<Rgb, 3> kHeightStops{{{55, 65, 95}, {125, 150, 130}, {230, 195, 140}}};

std::string percent(double share) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * share);
    return buf;
}

// Nearest-rank q-quantile of z.
double z_quantile(std::span<const Point3f> points, double q) {
    std::vector<float> v(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) v[i] = points[i].z();
    const auto k = static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

}  // namespace

std::vector<WordShare> word_shares(const Alphabet& alphabet, const Model& model) {
    std::vector<WordShare> all(alphabet.words.size());
    for (std::uint32_t w = 0; w < all.size(); ++w) all[w].word = w;
    std::size_t total = 0;
    for (const Instance& inst : model.instances) {
        if (inst.word >= all.size()) continue;
        ++all[inst.word].instances;
        all[inst.word].points += alphabet.words[inst.word].points.size();
        total += alphabet.words[inst.word].points.size();
    }
    std::vector<WordShare> used;
    for (WordShare& s : all) {
        if (s.instances == 0) continue;
        s.share = total > 0 ? static_cast<double>(s.points) / static_cast<double>(total) : 0.0;
        used.push_back(s);
    }
    std::stable_sort(used.begin(), used.end(),
                     [](const WordShare& a, const WordShare& b) { return a.points > b.points; });
    return used;
}

Rgb HeightRamp::at(double z) const {
    const double t = std::clamp((z - z0) / (z1 - z0), 0.0, 1.0);
    const std::size_t seg = t < 0.5 ? 0 : 1;
    const double u = t < 0.5 ? 2.0 * t : 2.0 * t - 1.0;
    Rgb c;
    for (std::size_t ch = 0; ch < 3; ++ch)
        c[ch] = static_cast<std::uint8_t>(
            std::clamp(std::lround(kHeightStops[seg][ch] +
                                   u * (kHeightStops[seg + 1][ch] - kHeightStops[seg][ch])),
                       0L, 255L));
    return c;
}

HeightRamp height_ramp(std::span<const Point3f> points) {
    HeightRamp r;
    if (points.empty()) return r;
    r.z0 = z_quantile(points, 0.01);
    r.z1 = z_quantile(points, 0.99);
    if (!(r.z1 > r.z0)) r.z1 = r.z0 + 1.0;
    return r;
}

ColourBar height_bar(const HeightRamp& ramp) {
    ColourBar bar;
    bar.title = "height z [m]";
    bar.low = ramp.z0;
    bar.high = ramp.z1;
    bar.ramp.assign(kHeightStops.begin(), kHeightStops.end());
    return bar;
}

Colouring colour_words(const Alphabet& alphabet,
                       const Model& model,
                       std::span<const Point3f> points,
                       std::span<const std::uint32_t> word,
                       ColourScheme scheme,
                       std::size_t uncovered) {
    Colouring out;
    out.rgb.resize(points.size(), kPlainColour);
    const std::vector<WordShare> shares = word_shares(alphabet, model);
    std::vector<Rgb> of_word(alphabet.words.size(), kOtherWordsColour);
    switch (scheme) {
        case ColourScheme::kWord: {
            out.legend.title = "colour: word (share of points)";
            const std::size_t n = std::min(shares.size(), kWordPalette.size());
            double rest = 1.0;
            for (std::size_t i = 0; i < n; ++i) {
                of_word[shares[i].word] = kWordPalette[i];
                out.legend.entries.push_back(
                    {kWordPalette[i],
                     "word " + std::to_string(shares[i].word) + "  " + percent(shares[i].share)});
                rest -= shares[i].share;
            }
            if (shares.size() > n)
                out.legend.entries.push_back({kOtherWordsColour, std::to_string(shares.size() - n) +
                                                                     " other words  " +
                                                                     percent(std::max(0.0, rest))});
            break;
        }
        case ColourScheme::kPaper: {
            out.legend.title = "colour: as the paper";
            std::fill(of_word.begin(), of_word.end(), kPaperOtherColour);
            if (!shares.empty()) {
                of_word[shares.front().word] = kPaperMostUsedColour;
                out.legend.entries.push_back(
                    {kPaperMostUsedColour, "word " + std::to_string(shares.front().word) + "  " +
                                               percent(shares.front().share)});
            }
            if (shares.size() > 1)
                out.legend.entries.push_back(
                    {kPaperOtherColour, std::to_string(shares.size() - 1) + " other words  " +
                                            percent(std::max(0.0, 1.0 - shares.front().share))});
            break;
        }
        case ColourScheme::kHeight: {
            const HeightRamp ramp = height_ramp(points);
            for (std::size_t i = 0; i < points.size(); ++i) out.rgb[i] = ramp.at(points[i].z());
            out.legend.title = "colour: height";
            out.legend.bar = height_bar(ramp);
            break;
        }
        case ColourScheme::kPlain:
            out.legend.title = "reconstruction";
            out.legend.entries.push_back({kPlainColour, "word points"});
            break;
    }
    if (scheme == ColourScheme::kWord || scheme == ColourScheme::kPaper)
        for (std::size_t i = 0; i < points.size() && i < word.size(); ++i)
            if (word[i] < of_word.size()) out.rgb[i] = of_word[word[i]];
    if (uncovered > 0) out.legend.entries.push_back({kUncoveredColour, "data not explained"});
    return out;
}

}  // namespace recur3d
