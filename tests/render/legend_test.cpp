// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "render/legend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "io/dataset_reader.hpp"
#include "pipeline/config.hpp"
#include "render/ceiling.hpp"
#include "render/palette.hpp"
#include "render/text.hpp"
#include "sim/simulator.hpp"

namespace recur3d {
namespace {

constexpr Rgb kInk{40, 40, 40};

// A flat square of side `side_m` at height z, on a grid of `step` metres.
PointCloud square(double side_m, double step, float z) {
    PointCloud p;
    const int n = static_cast<int>(std::lround(side_m / step));
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j)
            p.emplace_back(static_cast<float>(i * step - side_m / 2),
                           static_cast<float>(j * step - side_m / 2), z);
    return p;
}

std::size_t ink_pixels(const Image& image, int x0, int y0, int w, int h) {
    std::size_t n = 0;
    for (int y = y0; y < y0 + h; ++y)
        for (int x = x0; x < x0 + w; ++x) n += image.at(x, y) == kInk;
    return n;
}

TEST(LegendTest, ScaleBarIsARoundLengthThatMatchesTheTopView) {
    // A 4 m square seen from straight above: its width in pixels gives the true pixels per metre
    // at its depth, independently of scale_bar_for's formula.
    const PointCloud points = square(4.0, 0.02, 0.0F);
    const std::vector<Rgb> rgb(points.size(), Rgb{200, 30, 30});
    Legend legend;
    legend.title = "test";
    LegendLayout layout;
    const Image image = render_with_legend(points, rgb, CameraView::kTop, 800, 600, RenderConfig{},
                                           legend, &layout);
    ASSERT_GT(layout.width, 0);
    int left = image.width, right = -1;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < layout.x0; ++x)
            if (image.at(x, y)[0] > image.at(x, y)[2] + 60) {
                left = std::min(left, x);
                right = std::max(right, x);
            }
    ASSERT_GT(right, left);
    const double px_per_m = (right - left) / 4.0;  // the disc radius adds ~2 px over ~500
    const double m = layout.scale_bar.length_m;
    const double mantissa = m / std::pow(10.0, std::floor(std::log10(m) + 1e-9));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                std::abs(mantissa - 5) < 1e-9)
        << m;
    EXPECT_NEAR(layout.scale_bar.length_px / m, px_per_m, 0.02 * px_per_m);
    // The bar is drawn with that length, inside the panel, and labelled.
    EXPECT_EQ(layout.scale[2], static_cast<int>(std::lround(layout.scale_bar.length_px)));
    EXPECT_GE(layout.scale[0], layout.x0);
    EXPECT_LE(layout.scale[0] + layout.scale[2], image.width);
    for (int x = layout.scale[0]; x < layout.scale[0] + layout.scale[2]; ++x)
        EXPECT_EQ(image.at(x, layout.scale[1]), kInk) << x;
    EXPECT_GT(ink_pixels(image, layout.scale[0], layout.scale[1] - 12, 40, 9), 10U);
}

TEST(LegendTest, FormatLengthPicksTheUnit) {
    EXPECT_EQ(format_length(2.0), "2 m");
    EXPECT_EQ(format_length(0.5), "50 cm");
    EXPECT_EQ(format_length(0.005), "5 mm");
    EXPECT_EQ(format_length(2000.0), "2 km");
    EXPECT_EQ(format_length(2.5), "2.5 m");
}

TEST(LegendTest, SwatchesShowTheEntryColoursInsideThePanel) {
    const PointCloud points = square(2.0, 0.05, 0.0F);
    const std::vector<Rgb> rgb(points.size(), Rgb{120, 120, 120});
    Legend legend;
    legend.title = "colour: word";
    legend.entries = {{kWordPalette[0], "word 3  40.0 %"},
                      {kWordPalette[1], "word 1  30.0 %"},
                      {kUncoveredColour, "data not explained"}};
    LegendLayout layout;
    const Image image = render_with_legend(points, rgb, CameraView::kPerspective, 640, 480,
                                           RenderConfig{}, legend, &layout);
    ASSERT_GT(layout.width, 0);
    EXPECT_EQ(layout.x0 + layout.width, image.width);
    EXPECT_EQ(layout.width, legend_panel_width(legend, legend_text_scale(480)));
    ASSERT_EQ(layout.swatches.size(), 3U);
    for (std::size_t e = 0; e < 3; ++e) {
        const auto [x, y, w, h] = layout.swatches[e];
        EXPECT_GE(x, layout.x0);
        ASSERT_GT(w, 0);
        for (int yy = y; yy < y + h; ++yy)
            for (int xx = x; xx < x + w; ++xx)
                ASSERT_EQ(image.at(xx, yy), legend.entries[e].colour) << e;
        // Its label is drawn to the right of it.
        EXPECT_GT(ink_pixels(image, x + w + 2, y - 1, 60, h + 2), 20U) << e;
    }
    // The scene is not drawn under the panel.
    for (int y = 0; y < image.height; ++y)
        for (int x = layout.x0; x < image.width; ++x)
            ASSERT_NE(image.at(x, y), (Rgb{120, 120, 120}));
}

TEST(LegendTest, ColourBarRunsMonotonicallyWithLabelledMetres) {
    PointCloud points;
    for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 40; ++j)
            points.emplace_back(0.1F * static_cast<float>(i), 0.1F * static_cast<float>(j),
                                0.075F * static_cast<float>(i));  // z from 0 to 2.9 m
    const HeightRamp ramp = height_ramp(points);
    std::vector<Rgb> rgb;
    for (const Point3f& p : points) rgb.push_back(ramp.at(p.z()));
    Legend legend;
    legend.bar = height_bar(ramp);
    LegendLayout layout;
    const Image image = render_with_legend(points, rgb, CameraView::kPerspective, 640, 480,
                                           RenderConfig{}, legend, &layout);
    const auto [x, y, w, h] = layout.bar;
    ASSERT_GT(h, 20);
    // From the bottom up, every channel moves one way only (the ramp's stops are monotone), the
    // ends are the ramp's ends and the top is brighter.
    const Rgb bottom = image.at(x + w / 2, y + h - 1), top = image.at(x + w / 2, y);
    EXPECT_EQ(bottom, ramp.at(ramp.z0));
    EXPECT_EQ(top, ramp.at(ramp.z1));
    for (int ch = 0; ch < 3; ++ch) {
        const int dir = top[ch] > bottom[ch] ? 1 : -1;
        for (int r = y + h - 1; r > y; --r)
            EXPECT_GE(dir * (image.at(x + w / 2, r - 1)[ch] - image.at(x + w / 2, r)[ch]), 0)
                << "channel " << ch << " row " << r;
    }
    EXPECT_GT(top[0] + top[1] + top[2], bottom[0] + bottom[1] + bottom[2]);
    // Tick labels to the right of the bar, at least three of them spread over its height.
    int labelled_rows = 0;
    for (int r = y - 4; r < y + h + 4; ++r)
        labelled_rows += ink_pixels(image, x + w + 3, r, 40, 1) > 0;
    EXPECT_GT(labelled_rows, 3 * kGlyphHeight);
}

TEST(LegendTest, TinyImagesGetNoLegend) {
    const PointCloud points = square(1.0, 0.05, 0.0F);
    const std::vector<Rgb> rgb(points.size(), Rgb{120, 120, 120});
    Legend legend;
    legend.title = "a long title that does not fit";
    LegendLayout layout;
    const Image image =
        render_with_legend(points, rgb, CameraView::kTop, 80, 80, RenderConfig{}, legend, &layout);
    EXPECT_EQ(layout.width, 0);
    EXPECT_EQ(image.width, 80);
}

TEST(PaletteTest, WordsRankByShareOfPointsNotInstances) {
    Alphabet a;
    a.words.resize(3);
    a.words[0].points.resize(3);   // a small word in many sparse cells
    a.words[1].points.resize(40);  // a wall's word
    a.words[2].points.resize(10);
    Model m;
    for (int i = 0; i < 10; ++i) m.instances.push_back(Instance{0, {}, 0});
    for (int i = 0; i < 2; ++i) m.instances.push_back(Instance{1, {}, 0});
    m.instances.push_back(Instance{2, {}, 0});
    const auto s = word_shares(a, m);
    ASSERT_EQ(s.size(), 3U);
    EXPECT_EQ(s[0].word, 1U);  // 80 points from 2 instances
    EXPECT_EQ(s[0].points, 80U);
    EXPECT_EQ(s[1].word, 0U);  // 30 points from 10 instances
    EXPECT_EQ(s[1].instances, 10U);
    EXPECT_EQ(s[2].word, 2U);
    EXPECT_DOUBLE_EQ(s[0].share + s[1].share + s[2].share, 1.0);
    EXPECT_DOUBLE_EQ(s[0].share, 80.0 / 120.0);

    // Colouring: the palette in rank order, grey beyond it, a legend line per colour.
    const PointCloud pts(3, Point3f::Zero());
    const std::vector<std::uint32_t> word{0, 1, 2};
    const Colouring c = colour_words(a, m, pts, word, ColourScheme::kWord, 5);
    EXPECT_EQ(c.rgb[1], kWordPalette[0]);
    EXPECT_EQ(c.rgb[0], kWordPalette[1]);
    EXPECT_EQ(c.rgb[2], kWordPalette[2]);
    ASSERT_EQ(c.legend.entries.size(), 4U);  // three words and the unexplained data
    EXPECT_EQ(c.legend.entries[0].label, "word 1  66.7 %");
    EXPECT_EQ(c.legend.entries[3].colour, kUncoveredColour);
    const Colouring paper = colour_words(a, m, pts, word, ColourScheme::kPaper, 0);
    EXPECT_EQ(paper.rgb[1], kPaperMostUsedColour);
    EXPECT_EQ(paper.rgb[0], kPaperOtherColour);
    ASSERT_EQ(paper.legend.entries.size(), 2U);
    EXPECT_EQ(paper.legend.entries[1].label, "2 other words  33.3 %");

    // Beyond seven words the rest are grey and counted in one line.
    Alphabet big;
    big.words.resize(10);
    Model many;
    for (std::uint32_t w = 0; w < 10; ++w) {
        big.words[w].points.resize(20 - w);
        many.instances.push_back(Instance{w, {}, 0});
    }
    const PointCloud ten(10, Point3f::Zero());
    std::vector<std::uint32_t> ids(10);
    for (std::uint32_t w = 0; w < 10; ++w) ids[w] = w;
    const Colouring g = colour_words(big, many, ten, ids, ColourScheme::kWord, 0);
    EXPECT_EQ(g.rgb[6], kWordPalette[6]);
    EXPECT_EQ(g.rgb[7], kOtherWordsColour);
    EXPECT_EQ(g.rgb[9], kOtherWordsColour);
    ASSERT_EQ(g.legend.entries.size(), 8U);
    EXPECT_EQ(g.legend.entries[7].label.substr(0, 14), "3 other words ");
    // The palette is seven distinct colours, none grey or black.
    for (std::size_t i = 0; i < kWordPalette.size(); ++i) {
        EXPECT_NE(kWordPalette[i], kOtherWordsColour);
        EXPECT_NE(kWordPalette[i], kUncoveredColour);
        for (std::size_t j = 0; j < i; ++j) EXPECT_NE(kWordPalette[i], kWordPalette[j]);
    }
}

// A closed box room: floor, walls and ceiling sampled on a 5 cm grid.
PointCloud box_room(double x_m, double y_m, double h_m) {
    PointCloud p;
    const double s = 0.05;
    for (double x = 0; x <= x_m; x += s)
        for (double y = 0; y <= y_m; y += s) {
            p.emplace_back(x, y, 0.0);
            p.emplace_back(x, y, h_m);
        }
    for (double z = 0; z <= h_m; z += s) {
        for (double x = 0; x <= x_m; x += s) {
            p.emplace_back(x, 0.0, z);
            p.emplace_back(x, y_m, z);
        }
        for (double y = 0; y <= y_m; y += s) {
            p.emplace_back(0.0, y, z);
            p.emplace_back(x_m, y, z);
        }
    }
    return p;
}

TEST(CeilingTest, FindsTheCeilingOfARoomButNotOfOpenGround) {
    const PointCloud room = box_room(5.0, 4.0, 2.6);
    const CeilingCut c = ceiling_cut(room, 1.2);
    EXPECT_TRUE(c.found);
    EXPECT_NEAR(c.layer_z_m, 2.6, 0.05);
    EXPECT_LT(c.cut_z_m, 2.6);
    EXPECT_GT(c.cut_z_m, 2.3);
    EXPECT_GT(c.coverage, 0.9);
    // A sensor above the "ceiling" (a view of a courtyard from a roof) sees no ceiling.
    EXPECT_FALSE(ceiling_cut(room, 3.0).found);
    // Open ground with a few poles and tree crowns: the top of the range is sparse.
    PointCloud outdoor = square(40.0, 0.25, 0.0F);
    for (int t = 0; t < 6; ++t)
        for (double z = 0.0; z < 6.0; z += 0.05) {
            outdoor.emplace_back(-15.0 + 6.0 * t, 5.0, z);
            for (int k = 0; k < 8; ++k)
                if (z > 4.0)
                    outdoor.emplace_back(-15.0 + 6.0 * t + 0.8 * std::cos(k * 0.785),
                                         5.0 + 0.8 * std::sin(k * 0.785), z);
        }
    EXPECT_FALSE(ceiling_cut(outdoor, 1.7).found);
    EXPECT_FALSE(ceiling_cut(PointCloud{}, 0.0).found);
}

TEST(CeilingTest, SimulatedIndoorPresetsHaveACeilingOutdoorOnesNot) {
    const SimulatorConfig config;
    {
        const char* preset = "corridor_person";
        const Dataset d = simulate_preset(preset, 1, config);
        PointCloud all;
        double eye = 0.0;
        for (const Scan& s : d.scans) {
            all.insert(all.end(), s.points.begin(), s.points.end());
            eye += s.T_world_sensor.translation().z() / static_cast<double>(d.scans.size());
        }
        const CeilingCut c = ceiling_cut(all, eye);
        EXPECT_TRUE(c.found) << preset << ": share " << c.share << ", coverage " << c.coverage;
    }
    // Outdoors, and a room without a ceiling (tiny_multi: floor and four walls).
    for (const char* preset : {"campus_360", "tiny_multi"}) {
        const Dataset d = simulate_preset(preset, 1, config);
        const Scan& s = d.scans.front();
        const CeilingCut c = ceiling_cut(s.points, s.T_world_sensor.translation().z());
        EXPECT_FALSE(c.found) << preset << ": share " << c.share << ", coverage " << c.coverage;
    }
}

TEST(CeilingTest, RealRoomScansHaveACeilingOutdoorAndCorridorScansNot) {
    const std::filesystem::path real =
        std::filesystem::path(RECUR3D_SOURCE_DIR) / "../shared/data/real";
    if (!std::filesystem::exists(real / "README.md"))
        GTEST_SKIP() << "real data not found at " << real.string()
                     << " (a symlink to /work/shared/data/real in the worktrees)";
    const auto cut_of = [&](const std::string& input, const std::string& config) {
        const pipeline::PipelineConfig c =
            pipeline::load_config_file(std::string(RECUR3D_SOURCE_DIR) + "/configs/" + config);
        const Dataset d = io::read_dataset((real / input).string(), c.input);
        PointCloud all;
        for (const Scan& s : d.scans) all.insert(all.end(), s.points.begin(), s.points.end());
        return ceiling_cut(all, d.scans.front().T_world_sensor.translation().z());
    };
    for (const char* room : {"pcl_room_scans/room_scan1.pcd", "pcl_room_scans/room_scan2.pcd"}) {
        const CeilingCut c = cut_of(room, "real_pcl_room.yaml");
        EXPECT_TRUE(c.found) << room << ": share " << c.share << ", coverage " << c.coverage;
        // `--z-range -2 1.4` was the hand-made cut of issue 17: the ceiling is just above it.
        EXPECT_GT(c.cut_z_m, 1.3) << room;
        EXPECT_LT(c.cut_z_m, 1.7) << room;
    }
    const CeilingCut kitti = cut_of("kitti_hdl64_patchwork/000000.bin", "real_kitti.yaml");
    EXPECT_FALSE(kitti.found) << "share " << kitti.share << ", coverage " << kitti.coverage;
    const CeilingCut dtk = cut_of("3dtk_example_scans", "real_3dtk.yaml");
    EXPECT_FALSE(dtk.found) << "share " << dtk.share << ", coverage " << dtk.coverage;
}

}  // namespace
}  // namespace recur3d
