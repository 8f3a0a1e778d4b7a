// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/render_command.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "io/model_file.hpp"
#include "io/ply.hpp"
#include "io/ply_color.hpp"
#include "pipeline/evaluation.hpp"

namespace recur3d::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) {
    const auto dir =
        fs::temp_directory_path() / ("recur3d_render_cmd_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir / name;
}

int run(const std::string& command) {
    const int status = std::system((command + " >/dev/null 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_all(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

std::uint32_t be32(const std::string& s, std::size_t at) {
    return (std::uint32_t(std::uint8_t(s[at])) << 24) |
           (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

// A model of 4 words (flat discs of radius 0.1 m in the word frame), instance counts
// word 0: 1, word 1: 3, word 2: 2, word 3: 0.
io::ModelFile small_model() {
    io::ModelFile m;
    m.alphabet.delta_m = 0.1;
    m.alphabet.patch_size = 2;
    for (int w = 0; w < 4; ++w) {
        Word word;
        word.descriptor = {0.0F, 0.5F, -0.5F, 1.0F};
        for (int i = -5; i <= 5; ++i)
            for (int j = -5; j <= 5; ++j)
                if (i * i + j * j <= 25)
                    word.points.emplace_back(0.018F * static_cast<float>(i),
                                             0.018F * static_cast<float>(j),
                                             0.01F * static_cast<float>(w * i) / 5.0F);
        m.alphabet.words.push_back(word);
    }
    for (const std::uint32_t w : {1U, 2U, 1U, 0U, 2U, 1U}) {
        Instance inst;
        inst.word = w;
        m.model.instances.push_back(inst);
    }
    m.epsilon_m = 0.01;  // read_model_file refuses an ε that is not a length > 0
    m.history.push_back(RoundRecord{0, 0, 0, 100.0, -40.0, 0, 0, 0, -1, 0});
    m.history.push_back(RoundRecord{1, 5, 1, 80.0, -30.0, 3, 4, 50, 7, 0});
    m.history.push_back(RoundRecord{2, 9, 1, 80.0, -30.0, 3, 4, 50, -1, 1});
    m.history.push_back(RoundRecord{3, 14, 2, 70.0, -20.0, 6, 6, 90, 9, 0});
    m.accepted_features = {7, 9};
    m.command = "learn";
    m.config_yaml = "seed: 1\n";
    m.input_name = "test";
    return m;
}

bool is_yellowish(const Rgb& c) { return c[0] > c[2] + 60 && c[1] > c[2] + 40; }
bool is_blueish(const Rgb& c) { return c[2] > c[0] + 60; }

TEST(RenderCommandTest, MostUsedWordsOrdersBySharedPointsThenId) {
    const io::ModelFile m = small_model();  // equal word sizes: the instance counts decide
    EXPECT_EQ(most_used_words(m.alphabet, m.model, 16), (std::vector<std::uint32_t>{1, 2, 0}));
    EXPECT_EQ(most_used_words(m.alphabet, m.model, 2), (std::vector<std::uint32_t>{1, 2}));
    Model tie;
    for (const std::uint32_t w : {3U, 1U, 3U, 1U}) tie.instances.push_back(Instance{w, {}, 0});
    EXPECT_EQ(most_used_words(m.alphabet, tie, 16), (std::vector<std::uint32_t>{1, 3}));
    EXPECT_TRUE(most_used_words(m.alphabet, Model{}, 16).empty());
    // A word of half the points with one more instance than another ranks below it.
    io::ModelFile h = small_model();
    h.alphabet.words[2].points.resize(h.alphabet.words[1].points.size() / 3);
    h.model.instances.push_back(Instance{2, {}, 0});  // word 2: 3 instances, word 1: 3
    h.model.instances.push_back(Instance{2, {}, 0});  // word 2: 4 instances of a third the size
    EXPECT_EQ(most_used_words(h.alphabet, h.model, 16), (std::vector<std::uint32_t>{1, 2, 0}));
    EXPECT_EQ(most_frequent_word(h.alphabet, h.model), 1U);
}

// Pixels of tile (tx, ty) of a gallery of `tile`-pixel tiles.
int count_in_tile(const Image& g, int tile, int tx, int ty, bool (*pred)(const Rgb&)) {
    const int cell_h = tile + gallery_label_band(tile);
    int n = 0;
    for (int y = 0; y < tile; ++y)
        for (int x = 0; x < tile; ++x)
            if (pred(g.at(6 + tx * (tile + 6) + x, 6 + ty * (cell_h + 6) + y))) ++n;
    return n;
}

TEST(RenderCommandTest, GalleryInThePapersColoursPutsTheMostUsedWordFirstInYellow) {
    const int tile = 64;
    const Image g = render_word_gallery(small_model(), 16, tile, ColourScheme::kPaper);
    // Three used words → a 2 × 2 grid with 6-pixel gaps, each tile with its label band.
    const int band = gallery_label_band(tile);
    ASSERT_EQ(g.width, 2 * tile + 3 * 6);
    ASSERT_EQ(g.height, 2 * (tile + band) + 3 * 6);
    EXPECT_GT(count_in_tile(g, tile, 0, 0, is_yellowish), 200);  // word 1, the most used
    EXPECT_EQ(count_in_tile(g, tile, 0, 0, is_blueish), 0);
    EXPECT_GT(count_in_tile(g, tile, 1, 0, is_blueish), 200);  // word 2
    EXPECT_GT(count_in_tile(g, tile, 0, 1, is_blueish), 200);  // word 0
    EXPECT_EQ(count_in_tile(g, tile, 1, 1, is_blueish), 0);    // empty slot
    EXPECT_EQ(g.at(6 + tile + 6 + tile / 2, 6 + tile + band + 6 + tile / 2), (Rgb{205, 205, 205}));
    // Same input, same bytes.
    EXPECT_EQ(render_word_gallery(small_model(), 16, tile, ColourScheme::kPaper).rgb, g.rgb);
}

TEST(RenderCommandTest, GalleryTilesHaveTheirWordsColourAndALabel) {
    const int tile = 120;
    const Image g = render_word_gallery(small_model(), 16, tile);
    const int band = gallery_label_band(tile), cell_h = tile + band;
    const std::uint32_t order[3] = {1, 2, 0};
    for (int t = 0; t < 4; ++t) {
        const int x0 = 6 + (t % 2) * (tile + 6), y0 = 6 + (t / 2) * (cell_h + 6);
        // The word's palette colour (shaded: the hue's channel order) in its tile.
        int matching = 0;
        for (int y = y0; y < y0 + tile; ++y)
            for (int x = x0; x < x0 + tile; ++x) {
                const Rgb c = g.at(x, y);
                if (t < 3 && c != Rgb{250, 250, 250}) {
                    const Rgb& p = kWordPalette[static_cast<std::size_t>(t)];
                    matching += (c[0] > c[2]) == (p[0] > p[2]) && (c[1] > c[2]) == (p[1] > p[2]);
                }
            }
        // Dark label pixels in the band, two lines of text.
        int ink = 0, rows = 0;
        for (int y = y0 + tile; y < y0 + cell_h; ++y) {
            int in_row = 0;
            for (int x = x0; x < x0 + tile; ++x) in_row += g.at(x, y) == (Rgb{40, 40, 40});
            ink += in_row;
            rows += in_row > 0;
        }
        if (t < 3) {
            EXPECT_GT(matching, 200) << "tile " << t << " word " << order[t];
            EXPECT_GT(ink, 100) << "tile " << t;
            EXPECT_GE(rows, 12) << "tile " << t;  // two 7-row lines
        } else {
            EXPECT_EQ(ink, 0);  // the empty slot has no label
        }
    }
}

TEST(RenderCommandTest, RenderCloudKeepsColoursAndCutsTheSlab) {
    PointCloud points;
    std::vector<Rgb> rgb;
    for (int i = 0; i < 400; ++i) {
        points.emplace_back(static_cast<float>(i % 20) * 0.1F, static_cast<float>(i / 20) * 0.1F,
                            0.0F);
        rgb.push_back(kOtherWordColour);
        points.emplace_back(static_cast<float>(i % 20) * 0.1F, static_cast<float>(i / 20) * 0.1F,
                            3.0F);
        rgb.push_back(kMostFrequentColour);  // a "ceiling" above the floor
    }
    PictureOptions o;
    o.view = CameraView::kTop;  // (a top view keeps a ceiling: only perspective views cut it)
    o.width = 80;
    o.height = 80;
    int yellow = 0, blue = 0;
    for (const int b : {0, 1}) {
        if (b == 1) {
            o.min_z_m = -1.0;
            o.max_z_m = 1.0;  // cut the ceiling
        }
        const Image img = render_cloud(points, rgb, o);
        yellow = blue = 0;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x) {
                yellow += is_yellowish(img.at(x, y));
                blue += is_blueish(img.at(x, y));
            }
        if (b == 0) {
            EXPECT_GT(yellow, 1000);  // seen from above, the ceiling hides the floor
            EXPECT_GT(yellow, 3 * blue);
        }
    }
    EXPECT_EQ(yellow, 0);
    EXPECT_GT(blue, 1000);
}

// A box room 5 × 4 × 2.6 m: floor, four walls and a ceiling on a 5 cm grid.
PointCloud box_room() {
    PointCloud p;
    const auto f = [](int i) { return 0.05F * static_cast<float>(i); };
    for (int i = 0; i <= 100; ++i)
        for (int j = 0; j <= 80; ++j) {
            p.emplace_back(f(i), f(j), 0.0F);
            p.emplace_back(f(i), f(j), 2.6F);
        }
    for (int k = 0; k <= 52; ++k) {
        for (int i = 0; i <= 100; ++i) {
            p.emplace_back(f(i), 0.0F, f(k));
            p.emplace_back(f(i), 4.0F, f(k));
        }
        for (int j = 0; j <= 80; ++j) {
            p.emplace_back(0.0F, f(j), f(k));
            p.emplace_back(5.0F, f(j), f(k));
        }
    }
    return p;
}

TEST(RenderCommandTest, PerspectiveViewsOfARoomDropTheCeilingUnlessASlabIsGiven) {
    const PointCloud room = box_room();
    std::vector<Rgb> rgb;
    for (const Point3f& p : room) rgb.push_back(p.z() > 2.5F ? Rgb{255, 0, 0} : Rgb{0, 0, 255});
    const auto red = [](const Image& img, int x_end) {
        int n = 0;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < x_end; ++x)
                n += img.at(x, y)[0] > 150 && img.at(x, y)[1] < 80 && img.at(x, y)[2] < 80;
        return n;
    };
    PictureOptions o;
    o.width = 640;
    o.height = 480;
    PictureInfo info;
    const Image cut = render_cloud(room, rgb, o, nullptr, &info);
    ASSERT_TRUE(info.ceiling.found);
    EXPECT_NEAR(info.ceiling.layer_z_m, 2.6, 0.05);
    EXPECT_GT(info.legend.width, 0);
    EXPECT_EQ(red(cut, info.legend.x0), 0);  // no ceiling point drawn
    EXPECT_LT(info.drawn, room.size());
    // The explicit slab wins, so the ceiling shows again; so does a top view (never cut).
    o.min_z_m = -1.0;
    o.max_z_m = 3.0;
    const Image kept = render_cloud(room, rgb, o, nullptr, &info);
    EXPECT_FALSE(info.ceiling.found);
    EXPECT_EQ(info.drawn, room.size());
    EXPECT_GT(red(kept, info.legend.x0), 5000);
    o.min_z_m = o.max_z_m = 0.0;
    o.auto_ceiling = false;
    render_cloud(room, rgb, o, nullptr, &info);
    EXPECT_EQ(info.drawn, room.size());
}

TEST(RenderCommandTest, LegendSurvivesThePlyCommentsAndReachesThePicture) {
    Legend l;
    l.title = "colour: word (share of points)";
    l.entries = {{kWordPalette[0], "word 3  40.0 %"}, {kUncoveredColour, "data not explained"}};
    l.bar = ColourBar{"height z [m]", -1.25, 2.5, {}};
    const auto back = legend_from_comments(legend_comments(l));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->title, l.title);
    ASSERT_EQ(back->entries.size(), 2U);
    EXPECT_EQ(back->entries[0].colour, kWordPalette[0]);
    EXPECT_EQ(back->entries[0].label, "word 3  40.0 %");
    ASSERT_TRUE(back->bar.has_value());
    EXPECT_EQ(back->bar->low, -1.25);
    EXPECT_EQ(back->bar->high, 2.5);
    EXPECT_FALSE(legend_from_comments({"written by recur3d", "recur3d scan s0 points 3"}));

    // reconstruct --colour paper → a PLY whose comments say so → render draws those swatches.
    const std::string bin = RECUR3D_BINARY;
    const fs::path model = temp_path("legend_model.h5"), ply = temp_path("legend_recon.ply"),
                   png = temp_path("legend_recon.png");
    io::ModelFile m = small_model();
    for (std::size_t i = 0; i < m.model.instances.size(); ++i) {  // spread the instances out
        m.model.instances[i].T_world_word.translation() =
            Eigen::Vector3d(0.5 * static_cast<double>(i), 0.2 * static_cast<double>(i % 2), 0.0);
        m.model.instances[i].feature = static_cast<std::uint32_t>(i);
    }
    io::write_model_file(model.string(), m);
    ASSERT_EQ(run(bin + " reconstruct --model " + model.string() + " --out " + ply.string() +
                  " --colour paper"),
              0);
    const io::ColoredPly read = io::read_ply_colored(ply.string());
    const auto legend = legend_from_comments(read.comments);
    ASSERT_TRUE(legend.has_value());
    ASSERT_EQ(legend->entries.size(), 2U);
    EXPECT_EQ(legend->entries[0].colour, kPaperMostUsedColour);
    EXPECT_EQ(legend->entries[0].label, "word 1  50.0 %");
    ASSERT_EQ(run(bin + " render --input " + ply.string() + " --out " + png.string() +
                  " --width 640 --height 480"),
              0);
    ASSERT_EQ(run(bin + " render --model " + model.string() + " --colour word --out " +
                  temp_path("legend_model.png").string() + " --width 640 --height 480"),
              0);
    EXPECT_EQ(run(bin + " render --input " + ply.string() + " --colour word --out " + png.string()),
              2);  // word colours need the model
}

TEST(RenderCommandTest, RenderAndGalleryCommandsWritePngs) {
    const fs::path ply = temp_path("cloud.ply"), png = temp_path("cloud.png");
    PointCloud points;
    std::vector<std::array<std::uint8_t, 3>> rgb;
    for (int i = 0; i < 500; ++i) {
        points.emplace_back(static_cast<float>(i % 25) * 0.1F, static_cast<float>(i / 25) * 0.1F,
                            static_cast<float>(i % 7) * 0.05F);
        rgb.push_back(i % 2 ? kMostFrequentColour : kOtherWordColour);
    }
    io::write_ply(ply.string(), points, &rgb, io::PlyEncoding::kBinaryLittleEndian);
    const std::string bin = RECUR3D_BINARY;
    ASSERT_EQ(run(bin + " render --ply " + ply.string() + " --out " + png.string() +
                  " --width 160 --height 120 --view top --point-size 2"),
              0);
    const std::string file = read_all(png);
    ASSERT_GT(file.size(), 33U);
    EXPECT_EQ(file.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_EQ(be32(file, 16), 160U);
    EXPECT_EQ(be32(file, 20), 120U);
    EXPECT_NE(
        run(bin + " render --ply " + temp_path("missing.ply").string() + " --out " + png.string()),
        0);
    EXPECT_EQ(
        run(bin + " render --ply " + ply.string() + " --out " + png.string() + " --view side"), 2);

    const fs::path model = temp_path("model.h5"), gallery = temp_path("words.png");
    io::write_model_file(model.string(), small_model());
    ASSERT_EQ(run(bin + " gallery --model " + model.string() + " --out " + gallery.string() +
                  " --count 2 --tile 50"),
              0);
    const std::string g = read_all(gallery);
    EXPECT_EQ(be32(g, 16), 2U * 50U + 3U * 6U);  // 2 words → 2 columns, 1 row
    EXPECT_EQ(be32(g, 20), 50U + static_cast<unsigned>(gallery_label_band(50)) + 2U * 6U);
}

TEST(RenderCommandTest, PlotScriptWritesBothPlotsAndRejectsForeignFiles) {
    if (run("/usr/bin/python3 -c 'import matplotlib, h5py, numpy'") != 0)
        GTEST_SKIP() << "python3-matplotlib, python3-h5py or python3-numpy not installed";
    const fs::path model = temp_path("plot_model.h5"), out = temp_path("plots");
    io::write_model_file(model.string(), small_model());
    const std::string script = std::string(RECUR3D_SOURCE_DIR) + "/scripts/plot_model.py";
    ASSERT_EQ(run("/usr/bin/python3 " + script + " " + model.string() + " --out " + out.string() +
                  " --label small"),
              0);
    for (const char* name : {"small_bic.png", "small_instances.png"}) {
        const std::string f = read_all(out / name);
        ASSERT_GT(f.size(), 8U) << name;
        EXPECT_EQ(f.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << name;
    }
    // Axes that count words (|A|, word rank, instances) tick at whole numbers only, even for a
    // model of two words, where matplotlib's default puts ticks at 1.25, 1.5, ...
    const fs::path check = temp_path("ticks.py");
    {
        std::ofstream(check)
            << "import sys, matplotlib\n"
               "matplotlib.use('Agg')\n"
               "sys.path.insert(0, sys.argv[1])\n"
               "import plot_model\n"
               "seen = []\n"
               "def keep(fig, path):\n"
               "    fig.canvas.draw()\n"
               "    seen.append(fig)\n"
               "plot_model.save = keep\n"
               "plot_model.main([sys.argv[2], '--out', sys.argv[3]])\n"
               "axes = [('bic', seen[0].axes[0].xaxis),\n"
               "        ('rank', seen[1].axes[0].xaxis),\n"
               "        ('instances', seen[1].axes[0].yaxis)]\n"
               "for name, axis in axes:\n"
               "    lo, hi = axis.get_view_interval()\n"
               "    ticks = [t for t in axis.get_majorticklocs() if lo <= t <= hi]\n"
               "    assert ticks and all(t == int(t) for t in ticks), (name, ticks)\n";
    }
    EXPECT_EQ(run("/usr/bin/python3 " + check.string() + " " + std::string(RECUR3D_SOURCE_DIR) +
                  "/scripts " + model.string() + " " + out.string()),
              0);

    const fs::path foreign = temp_path("foreign.h5");
    { std::ofstream(foreign) << "not hdf5"; }
    EXPECT_EQ(run("/usr/bin/python3 " + script + " " + foreign.string() + " --out " + out.string()),
              1);
    EXPECT_EQ(run("/usr/bin/python3 " + script + " " + temp_path("none.h5").string() + " --out " +
                  out.string()),
              1);
}

}  // namespace
}  // namespace recur3d::pipeline
