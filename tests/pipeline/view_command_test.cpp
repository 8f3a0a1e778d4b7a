// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `recur3d view` through the binary: the layers of a model's page hold the numbers of its own
// metrics (|R̂|, and N minus the inliers at 2σ uncovered), a compact file's page holds exactly
// the points `decompress` gives (coloured by word when it has instances), and bad input is an
// error that writes nothing. (What the page does in a browser: web/test/view_test.mjs.)
#include "pipeline/view_command.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

#include "io/hdf5_dataset.hpp"
#include "io/model_file.hpp"
#include "io/ply.hpp"
#include "tests/support/cli.hpp"

namespace recur3d {
namespace {

namespace fs = std::filesystem;

// The page's JSON (yaml-cpp reads JSON) and the size of one of its arrays.
YAML::Node page_meta(const std::string& html) {
    const std::string open = "id=\"recur3d-meta\">";
    const std::size_t a = html.find(open);
    EXPECT_NE(a, std::string::npos);
    const std::size_t b = html.find("</script>", a);
    return YAML::Load(html.substr(a + open.size(), b - a - open.size()));
}
std::size_t blob_bytes(const std::string& html, const std::string& name) {
    const std::size_t a = html.find("id=\"recur3d-blob-" + name + "\"");
    EXPECT_NE(a, std::string::npos) << name;
    const std::size_t b = html.find("data-bytes=\"", a) + 12;
    return std::stoul(html.substr(b, html.find('"', b) - b));
}
YAML::Node layer(const YAML::Node& meta, const std::string& key) {
    for (const auto& l : meta["layers"])
        if (l["key"].as<std::string>() == key) return l;
    ADD_FAILURE() << "no layer " << key;
    return {};
}

class ViewCommand : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = fs::temp_directory_path() / ("view_command_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        const std::string scene = (dir_ / "tiny.h5").string();
        ASSERT_EQ(test::run_recur3d("simulate --preset tiny --out " + scene), 0);
        ASSERT_EQ(
            test::run_recur3d("learn --input " + scene + " --out " + (dir_ / "model.h5").string() +
                              " --set learning.max_candidates=60"),
            0);
        // A non-default input key: the file's CONF section holds it ("input.min_range_m: 0.01").
        ASSERT_EQ(
            test::run_recur3d("compress --input " + scene + " --out " +
                              (dir_ / "direct.r3d").string() + " --set input.min_range_m=0.01"),
            0);
        // The learner's placement keeps instances that do not pay (the default placement
        // codes such a scan directly): a file with word instances to show.
        ASSERT_EQ(test::run_recur3d("compress --input " + scene + " --alphabet " +
                                    (dir_ / "model.h5").string() + " --out " +
                                    (dir_ / "words.r3d").string() +
                                    " --set codec.known_alphabet=learner"),
                  0);
    }
    static void TearDownTestSuite() { fs::remove_all(dir_); }
    static fs::path dir_;
};
fs::path ViewCommand::dir_;

TEST_F(ViewCommand, ModelPageHoldsTheModelsNumbers) {
    if (!pipeline::view_template_available()) GTEST_SKIP() << "built without the page template";
    const fs::path out = dir_ / "model_view.html";
    ASSERT_EQ(test::run_recur3d("view --model " + (dir_ / "model.h5").string() + " --input " +
                                (dir_ / "tiny.h5").string() + " --out " + out.string()),
              0);
    EXPECT_FALSE(fs::exists(out.string() + ".tmp"));
    const std::string html = test::file_bytes(out);
    const YAML::Node meta = page_meta(html);
    const io::ModelFile model = io::read_model_file((dir_ / "model.h5").string());
    ASSERT_TRUE(model.has_metrics);
    const Metrics& m = model.metrics;
    EXPECT_EQ(layer(meta, "original")["points"].as<std::size_t>(), m.data_points);
    EXPECT_EQ(layer(meta, "reconstruction")["points"].as<std::size_t>(), m.reconstruction_points);
    // Uncovered = no R̂ point within 2σ_i: what the metrics count as not an inlier at 2σ.
    EXPECT_EQ(layer(meta, "uncovered")["points"].as<std::size_t>(),
              m.data_points - m.at_2sigma.inliers);
    EXPECT_EQ(blob_bytes(html, "reconstruction_xyz"), 12 * m.reconstruction_points);
    EXPECT_EQ(blob_bytes(html, "original_xyz"), 12 * m.data_points);
    // Word ids of R̂ below 256 here: one byte each.
    EXPECT_EQ(blob_bytes(html, "reconstruction_ids"), m.reconstruction_points);

    std::size_t instances = 0;
    for (const auto& w : meta["words"]) instances += w["instances"].as<std::size_t>();
    EXPECT_EQ(instances, m.instances);
    EXPECT_EQ(blob_bytes(html, "instance_transforms"), 48 * m.instances);
    EXPECT_EQ(meta["history"]["bic"].size(), model.history.size());
    EXPECT_EQ(meta["metrics"][0][0].as<std::string>(), "|A|");
    EXPECT_EQ(meta["metrics"][0][1].as<std::string>(), std::to_string(m.alphabet_size));
}

TEST_F(ViewCommand, WithoutInputTheModelsOwnDataSet) {
    if (!pipeline::view_template_available()) GTEST_SKIP() << "built without the page template";
    const fs::path out = dir_ / "own_data.html";
    ASSERT_EQ(test::run_recur3d("view --model " + (dir_ / "model.h5").string() + " --out " +
                                out.string() + " --title 'A & B'"),
              0);
    const YAML::Node meta = page_meta(test::file_bytes(out));
    EXPECT_EQ(meta["title"].as<std::string>(), "A & B");
    EXPECT_EQ(meta["layers"].size(), 3u);  // original, reconstruction, uncovered
}

TEST_F(ViewCommand, CompactFilePageHoldsTheDecodedPoints) {
    if (!pipeline::view_template_available()) GTEST_SKIP() << "built without the page template";
    for (const std::string name : {"direct", "words"}) {
        SCOPED_TRACE(name);
        const fs::path r3d = dir_ / (name + ".r3d"), out = dir_ / (name + "_view.html");
        const fs::path ply = dir_ / (name + "_decoded.ply");
        ASSERT_EQ(test::run_recur3d("decompress " + r3d.string() + " --out " + ply.string()), 0);
        const std::size_t decoded = io::read_ply(ply.string()).points.size();
        ASSERT_EQ(test::run_recur3d("view --model " + r3d.string() + " --input " +
                                    (dir_ / "tiny.h5").string() + " --out " + out.string()),
                  0);
        const std::string html = test::file_bytes(out);
        const YAML::Node meta = page_meta(html);
        const YAML::Node rec = layer(meta, "reconstruction");
        EXPECT_EQ(rec["points"].as<std::size_t>(), decoded);
        EXPECT_EQ(blob_bytes(html, "reconstruction_xyz"), 12 * decoded);
        EXPECT_EQ(layer(meta, "original")["points"].as<std::size_t>(),
                  io::read_dataset_h5((dir_ / "tiny.h5").string()).total_points());
        if (name == "direct") {
            EXPECT_EQ(rec["colouring"].as<std::string>(), "constant");
            EXPECT_TRUE(rec["ids"].IsNull());
            EXPECT_EQ(meta["words"].size(), 0u);
        } else {
            EXPECT_EQ(rec["colouring"].as<std::string>(), "word");
            EXPECT_GT(meta["words"].size(), 0u);
            EXPECT_GE(meta["mostFrequentWord"].as<int>(), 0);
        }
    }
}

TEST_F(ViewCommand, BadInputIsAnErrorAndWritesNothing) {
    const fs::path out = dir_ / "bad.html";
    // A data set is not a model file.
    EXPECT_EQ(
        test::run_recur3d("view --model " + (dir_ / "tiny.h5").string() + " --out " + out.string()),
        1);
    EXPECT_EQ(test::run_recur3d("view --model " + (dir_ / "model.h5").string() + " --input " +
                                (dir_ / "missing.pcd").string() + " --out " + out.string()),
              1);
    EXPECT_EQ(test::run_recur3d("view --model " + (dir_ / "missing.h5").string() + " --out " +
                                out.string()),
              2);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(out.string() + ".tmp"));
}

}  // namespace
}  // namespace recur3d
