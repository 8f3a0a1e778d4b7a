// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/model_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "io/hdf5.hpp"

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) {
    const auto dir =
        fs::temp_directory_path() / ("recur3d_model_file_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir / name;
}

ModelFile example() {
    ModelFile m;
    m.alphabet.delta_m = 0.1;
    m.alphabet.patch_size = 2;
    for (int w = 0; w < 3; ++w) {
        Word word;
        word.descriptor = {0.1F * static_cast<float>(w), -1.0F, 0.5F, 1.0F};
        for (int p = 0; p <= w; ++p)
            word.points.emplace_back(0.01F * static_cast<float>(p), 0.02F, -0.03F);
        word.source_scan = static_cast<std::uint32_t>(w);
        word.source_feature = static_cast<std::uint32_t>(10 + w);
        m.alphabet.words.push_back(word);
    }
    for (std::uint32_t i = 0; i < 5; ++i) {
        Instance inst;
        inst.word = i % 3;
        inst.feature = 100 + i;
        inst.T_world_word = Eigen::Translation3d(1.0 * i, 2.0, 3.0) *
                            Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d(1, 2, 3).normalized());
        m.model.instances.push_back(inst);
    }
    m.epsilon_m = 0.01;
    m.history.push_back(RoundRecord{0, 0, 0, 10.5, -5.25, 0, 0, 0, -1, 0});
    m.history.push_back(RoundRecord{1, 4, 1, 9.5, -3.0, 3, 5, 7, 12, 0});
    m.accepted_features = {12};
    m.has_metrics = true;
    m.metrics.alphabet_size = 3;
    m.metrics.instances = 5;
    m.metrics.compression_rate = 0.25;
    m.metrics.at_sigma.sigma_factor = 1.0;
    m.metrics.at_sigma.inliers = 17;
    m.metrics.at_2sigma.sigma_factor = 2.0;
    m.metrics.at_2sigma.outlier_rate = 0.125;
    m.has_reduction = true;
    m.reduction.removed = 2;
    m.reduction.log_likelihood_after = -2.5;
    m.timings_s = {{"features", 1.5}, {"learning", 2.5}, {"total", 4.0}};
    m.command = "learn";
    m.config_yaml = "seed: 3\n";
    m.input_name = "tiny";
    m.input_path = "tiny.h5";
    m.input_hash = 0x123456789abcdefULL;
    m.input_points = 1234;
    m.seed = 3;
    m.bic = 9.5;
    m.log_likelihood = -3.0;
    return m;
}

TEST(ModelFile, RoundTripKeepsEveryField) {
    const auto path = temp_path("round_trip.h5").string();
    const ModelFile a = example();
    write_model_file(path, a);
    EXPECT_FALSE(fs::exists(path + ".tmp"));
    const ModelFile b = read_model_file(path);
    ASSERT_EQ(b.alphabet.words.size(), 3u);
    EXPECT_EQ(b.alphabet.patch_size, 2);
    EXPECT_EQ(b.alphabet.delta_m, 0.1);
    for (std::size_t w = 0; w < 3; ++w) {
        EXPECT_EQ(b.alphabet.words[w].points, a.alphabet.words[w].points);
        EXPECT_EQ(b.alphabet.words[w].descriptor, a.alphabet.words[w].descriptor);
        EXPECT_EQ(b.alphabet.words[w].source_feature, a.alphabet.words[w].source_feature);
    }
    ASSERT_EQ(b.model.instances.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) {
        EXPECT_EQ(b.model.instances[i].word, a.model.instances[i].word);
        EXPECT_EQ(b.model.instances[i].feature, a.model.instances[i].feature);
        EXPECT_TRUE(b.model.instances[i].T_world_word.matrix() ==
                    a.model.instances[i].T_world_word.matrix());
    }
    ASSERT_EQ(b.history.size(), 2u);
    EXPECT_EQ(b.history[1].accepted_feature, 12);
    EXPECT_EQ(b.history[1].bic, 9.5);
    EXPECT_EQ(b.history[0].accepted_feature, -1);
    EXPECT_EQ(b.accepted_features, a.accepted_features);
    EXPECT_TRUE(b.has_metrics);
    EXPECT_EQ(b.metrics.at_sigma.inliers, 17u);
    EXPECT_EQ(b.metrics.at_2sigma.outlier_rate, 0.125);
    EXPECT_EQ(b.metrics.compression_rate, 0.25);
    EXPECT_TRUE(b.has_reduction);
    EXPECT_EQ(b.reduction.removed, 2u);
    EXPECT_EQ(b.timings_s, a.timings_s);
    EXPECT_EQ(b.config_yaml, a.config_yaml);
    EXPECT_EQ(b.input_hash, a.input_hash);
    EXPECT_EQ(b.epsilon_m, 0.01);
    EXPECT_EQ(b.command, "learn");
    // The alphabet alone, as encode reads it.
    const Alphabet alone = read_alphabet(path);
    EXPECT_EQ(alone.words.size(), 3u);
    EXPECT_EQ(alone.words[2].points, a.alphabet.words[2].points);
    // What encoding with the alphabet reads: the same head, the instances and history unread.
    const ModelFile head = read_model_alphabet(path);
    EXPECT_EQ(head.config_yaml, a.config_yaml);
    EXPECT_EQ(head.epsilon_m, 0.01);
    EXPECT_EQ(head.command, "learn");
    ASSERT_EQ(head.alphabet.words.size(), 3u);
    EXPECT_EQ(head.alphabet.words[1].points, a.alphabet.words[1].points);
    EXPECT_EQ(head.alphabet.words[1].descriptor, a.alphabet.words[1].descriptor);
    EXPECT_TRUE(head.model.instances.empty());
    EXPECT_TRUE(head.history.empty());
    EXPECT_FALSE(head.has_metrics);
}

TEST(ModelFile, RefusesAnotherFormatNamingTheFile) {
    const auto path = temp_path("foreign.h5").string();
    {
        H5File f = H5File::create(path);
        write_format(f, "recur3d.dataset", 1);
        f.commit();
    }
    try {
        read_model_file(path);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("recur3d.model"), std::string::npos) << e.what();
    }
}

TEST(ModelFile, RefusesAnInstanceOfAMissingWord) {
    ModelFile m = example();
    m.model.instances[1].word = 7;
    const auto path = temp_path("bad_word.h5").string();
    write_model_file(path, m);
    try {
        read_model_file(path);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("model/word[1] = 7 but the alphabet has 3 words"),
                  std::string::npos)
            << e.what();
    }
}

TEST(ModelFile, MissingFileIsAClearError) {
    EXPECT_THROW(read_model_file(temp_path("does_not_exist.h5").string()), std::runtime_error);
    EXPECT_THROW(read_model_alphabet(temp_path("does_not_exist.h5").string()), std::runtime_error);
}

TEST(ModelFile, DatasetHashSeesPointsAndPoses) {
    Dataset d;
    d.scans.resize(1);
    d.scans[0].points = {Point3f(1, 2, 3), Point3f(4, 5, 6)};
    const auto h = dataset_hash(d);
    EXPECT_EQ(h, dataset_hash(d));
    Dataset moved = d;
    moved.scans[0].points[1].x() = 4.0001F;
    EXPECT_NE(h, dataset_hash(moved));
    Dataset posed = d;
    posed.scans[0].T_world_sensor.translation().x() = 1.0;
    EXPECT_NE(h, dataset_hash(posed));
}

}  // namespace
}  // namespace recur3d::io
