// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/features_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "io/hdf5.hpp"

namespace recur3d::io {
namespace {

std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() /
            ("recur3d_features_" + std::to_string(::getpid()) + "_" + name))
        .string();
}

DatasetFeatures sample() {
    DatasetFeatures d;
    d.scan_begin = {0};
    for (std::uint32_t s = 0; s < 3; ++s) {
        const std::uint32_t n = s == 1 ? 0 : 4 + s;  // scan 1 has no features
        for (std::uint32_t k = 0; k < n; ++k) {
            Feature f;
            f.T_world_feature =
                Eigen::Translation3d(0.1 * k, -2.0 + s, 1.0 / 3.0) *
                Eigen::AngleAxisd(0.3 * k + 0.1, Eigen::Vector3d(1, 2, 3).normalized());
            f.descriptor.resize(4);
            for (std::size_t i = 0; i < 4; ++i)
                f.descriptor[i] = 0.1F * static_cast<float>(i + k) - 0.5F;
            f.kind = k % 2 ? FeatureKind::kInterest : FeatureKind::kUniform;
            f.normal_source = static_cast<NormalSource>(k % 3);
            f.scan = s;
            f.point_index = 1000 * s + k;
            f.support = 7 * k;
            d.features.push_back(f);
        }
        FeatureCounts c;
        c.points = 100 + s;
        c.interest = n / 2;
        c.uniform = n - n / 2;
        c.normal_delta = 1;
        c.normal_view = 2;
        c.rejected_support = s;
        c.interest_candidates = 9;
        d.scans.push_back(c);
        d.scan_begin.push_back(d.features.size());
    }
    return d;
}

TEST(FeaturesFile, RoundTripIsExact) {
    const DatasetFeatures d = sample();
    FeaturesFileInfo info;
    info.dataset_name = "synthetic";
    info.scan_names = {"a", "b", "c"};
    info.delta_m = 0.1;
    info.patch_size = 2;
    info.config_yaml = "seed: 1\n";
    const std::string path = temp_path("rt.h5");
    write_features_h5(path, d, info);
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    FeaturesFileInfo back_info;
    const DatasetFeatures back = read_features_h5(path, &back_info);
    EXPECT_EQ(back_info.dataset_name, "synthetic");
    EXPECT_EQ(back_info.scan_names, info.scan_names);
    EXPECT_EQ(back_info.delta_m, 0.1);
    EXPECT_EQ(back_info.patch_size, 2);
    EXPECT_EQ(back_info.config_yaml, info.config_yaml);
    EXPECT_EQ(back.scan_begin, d.scan_begin);
    ASSERT_EQ(back.features.size(), d.features.size());
    for (std::size_t k = 0; k < d.features.size(); ++k) {
        const Feature& a = d.features[k];
        const Feature& b = back.features[k];
        EXPECT_TRUE(a.T_world_feature.matrix() == b.T_world_feature.matrix()) << k;
        EXPECT_EQ(a.descriptor, b.descriptor);
        EXPECT_EQ(a.kind, b.kind);
        EXPECT_EQ(a.normal_source, b.normal_source);
        EXPECT_EQ(a.scan, b.scan);
        EXPECT_EQ(a.point_index, b.point_index);
        EXPECT_EQ(a.support, b.support);
    }
    ASSERT_EQ(back.scans.size(), 3u);
    for (std::size_t s = 0; s < 3; ++s) {
        EXPECT_EQ(back.scans[s].points, d.scans[s].points);
        EXPECT_EQ(back.scans[s].rejected_support, d.scans[s].rejected_support);
        EXPECT_EQ(back.scans[s].interest, d.scans[s].interest);
    }
    // The translation + quaternion datasets agree with the 4×4 poses.
    const H5File f = H5File::open_read(path);
    const auto q = f.read_2d<double>("scans/000000/quaternion_wxyz", 4, 4);
    const Eigen::Quaterniond q0(q.values[0], q.values[1], q.values[2], q.values[3]);
    EXPECT_NEAR((q0.toRotationMatrix() - d.features[0].T_world_feature.linear()).norm(), 0.0,
                1e-12);
    std::filesystem::remove(path);
}

TEST(FeaturesFile, RejectsOtherFormats) {
    const std::string path = temp_path("other.h5");
    {
        H5File f = H5File::create(path);
        write_format(f, "recur3d.dataset", 1);
        f.commit();
    }
    try {
        read_features_h5(path);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("not a recur3d.features file"), std::string::npos)
            << e.what();
    }
    std::filesystem::remove(path);
    EXPECT_THROW(read_features_h5(temp_path("missing.h5")), std::runtime_error);
}

}  // namespace
}  // namespace recur3d::io
