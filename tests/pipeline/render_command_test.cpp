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

TEST(RenderCommandTest, MostUsedWordsOrdersByCountThenId) {
    const io::ModelFile m = small_model();
    EXPECT_EQ(most_used_words(m.model, 4, 16), (std::vector<std::uint32_t>{1, 2, 0}));
    EXPECT_EQ(most_used_words(m.model, 4, 2), (std::vector<std::uint32_t>{1, 2}));
    Model tie;
    for (const std::uint32_t w : {3U, 1U, 3U, 1U}) tie.instances.push_back(Instance{w, {}, 0});
    EXPECT_EQ(most_used_words(tie, 4, 16), (std::vector<std::uint32_t>{1, 3}));
    EXPECT_TRUE(most_used_words(Model{}, 4, 16).empty());
}

TEST(RenderCommandTest, GalleryPutsTheMostUsedWordFirstInYellow) {
    const int tile = 64;
    const Image g = render_word_gallery(small_model(), 16, tile);
    // Three used words → a 2 × 2 grid with 6-pixel gaps.
    ASSERT_EQ(g.width, 2 * tile + 3 * 6);
    ASSERT_EQ(g.height, 2 * tile + 3 * 6);
    auto count = [&](int tx, int ty, bool (*pred)(const Rgb&)) {
        int n = 0;
        for (int y = 0; y < tile; ++y)
            for (int x = 0; x < tile; ++x)
                if (pred(g.at(6 + tx * (tile + 6) + x, 6 + ty * (tile + 6) + y))) ++n;
        return n;
    };
    EXPECT_GT(count(0, 0, is_yellowish), 200);  // word 1, the most used
    EXPECT_EQ(count(0, 0, is_blueish), 0);
    EXPECT_GT(count(1, 0, is_blueish), 200);  // word 2
    EXPECT_GT(count(0, 1, is_blueish), 200);  // word 0
    EXPECT_EQ(count(1, 1, is_blueish), 0);    // empty slot
    EXPECT_EQ(g.at(6 + tile + 6 + tile / 2, 6 + tile + 6 + tile / 2), (Rgb{205, 205, 205}));
    // Same input, same bytes.
    EXPECT_EQ(render_word_gallery(small_model(), 16, tile).rgb, g.rgb);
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
    o.view = CameraView::kTop;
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
    EXPECT_EQ(be32(g, 20), 50U + 2U * 6U);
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
