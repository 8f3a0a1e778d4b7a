// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/metrics.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <array>
#include <cstring>
#include <random>
#include <set>

#include "stages/likelihood.hpp"
#include "tests/support/synthetic.hpp"

namespace recur3d {
namespace {

// 2 words (3 + 5 points), 4 instances: 12·8 + 28·4 = 208 model bytes. Data: 6 points in 4
// ε-voxels (two pairs share one): original bytes 12·4 = 48.
TEST(Metrics, CompressionBytesByHand) {
    Dataset d;
    d.scans.push_back(test::make_scan(
        {Point3f(0.101F, 0.101F, 0.1F), Point3f(0.102F, 0.105F, 0.1F), Point3f(0.201F, 0.1F, 0.1F),
         Point3f(0.301F, 0.1F, 0.1F), Point3f(0.305F, 0.102F, 0.1F), Point3f(0.401F, 0.1F, 0.1F)},
        Eigen::Vector3d(0, 0, 2), 0.01));
    const DataCloud cloud(d);
    Alphabet a;
    a.words.resize(2);
    a.words[0].points = {Point3f(0, 0, 0), Point3f(0.01F, 0, 0), Point3f(0, 0.01F, 0)};
    a.words[1].points.assign(5, Point3f(0, 0, 0));
    Model m;
    for (std::uint32_t j = 0; j < 4; ++j) {
        Instance inst;
        inst.word = j % 2;
        inst.feature = j;
        inst.T_world_word.translation() = Eigen::Vector3d(0.1 * (j + 1), 0.1, 0.1);
        inst.T_world_word.linear() =
            Eigen::AngleAxisd(0.3 * j, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        m.instances.push_back(inst);
    }
    const Reconstruction r = reconstruct(a, m, 0.01);
    const LikelihoodConfig lc;
    const auto sig = compute_sigmas(d, lc);
    const Metrics x = compute_metrics(cloud, sig, a, m, r, MetricsConfig{});
    EXPECT_EQ(x.model_bytes, 208u);
    EXPECT_EQ(x.sparse_data_points, 4u);
    EXPECT_EQ(x.original_bytes, 48u);
    EXPECT_DOUBLE_EQ(x.compression_rate, 208.0 / 48.0);
    EXPECT_EQ(x.alphabet_size, 2u);
    EXPECT_EQ(x.instances, 4u);

    // The binary model: word points then (id, t, rotation vector) per instance.
    const auto bin = model_binary(a, m);
    ASSERT_EQ(bin.size(), 208u);
    float v[7];
    std::memcpy(v, bin.data() + 12 * 8 + 28 * 3 + 4, 6 * sizeof(float));
    EXPECT_NEAR(v[0], 0.4, 1e-6);
    EXPECT_NEAR(v[5], 0.9, 1e-6);  // rotation vector = angle about z
    std::uint32_t id = 0;
    std::memcpy(&id, bin.data() + 12 * 8 + 28 * 3, 4);
    EXPECT_EQ(id, 1u);
    // The gzip rate compares zlib sizes of exactly these buffers.
    uLongf size = compressBound(static_cast<uLong>(bin.size()));
    std::vector<Bytef> buf(size);
    ASSERT_EQ(compress2(buf.data(), &size, bin.data(), static_cast<uLong>(bin.size()), 6), Z_OK);
    EXPECT_EQ(x.model_gzip_bytes, size);
    EXPECT_EQ(cloud_binary(sparsify(cloud.points(), 0.01)).size(), 48u);
}

// Inliers and outliers against brute-force nearest neighbours.
TEST(Metrics, CoverageMatchesBruteForce) {
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(0.0F, 0.2F);
    std::normal_distribution<float> n(0.0F, 0.004F);
    PointCloud data;
    for (int i = 0; i < 1500; ++i) data.push_back(Point3f(u(rng), u(rng), 0.0F));
    PointCloud rhat;
    for (int i = 0; i < 1500; ++i)
        rhat.push_back(data[static_cast<std::size_t>(i)] + Point3f(n(rng), n(rng), n(rng)));
    Dataset d;
    d.scans.push_back(test::make_scan(data, Eigen::Vector3d(0.1, 0.1, 0.5), 0.01));
    const auto sig = compute_sigmas(d, LikelihoodConfig{});
    for (double factor : {1.0, 2.0}) {
        std::size_t in = 0, out = 0;
        for (std::size_t i = 0; i < data.size(); ++i) {
            double best = 1e300;
            for (const auto& r : rhat)
                best = std::min(best, (data[i] - r).cast<double>().squaredNorm());
            in += best <= factor * factor * sig[i] * sig[i];
        }
        for (const auto& r : rhat) {
            double best = 1e300;
            std::size_t j = 0;
            for (std::size_t i = 0; i < data.size(); ++i) {
                const double d2 = (data[i] - r).cast<double>().squaredNorm();
                if (d2 < best) {
                    best = d2;
                    j = i;
                }
            }
            out += best > factor * factor * sig[j] * sig[j];
        }
        const CoverageAt c = coverage(data, sig, rhat, factor);
        EXPECT_EQ(c.inliers, in) << factor;
        EXPECT_EQ(c.outliers, out) << factor;
        EXPECT_DOUBLE_EQ(c.inlier_rate, static_cast<double>(in) / 1500.0);
        EXPECT_GT(in, 100u);
        EXPECT_GT(out, 100u);
    }
}

TEST(Metrics, CeilingOfTheSparsifiedDataAndEmptyModel) {
    const Dataset d = test::planes_scene(0.02);
    const DataCloud cloud(d);
    const auto sig = compute_sigmas(d, LikelihoodConfig{});
    Reconstruction empty;
    empty.epsilon_m = 0.001;  // finer than the data: sparsifying keeps every point
    const Metrics x = compute_metrics(cloud, sig, Alphabet{}, Model{}, empty, MetricsConfig{});
    EXPECT_EQ(x.at_sigma.inliers, 0u);
    EXPECT_EQ(x.at_sigma.outliers, 0u);
    EXPECT_DOUBLE_EQ(x.ceiling_inlier_rate, 1.0);
    std::set<std::array<float, 3>> distinct;  // the wall's bottom row repeats the floor's edge
    for (const auto& p : cloud.points()) distinct.insert({p.x(), p.y(), p.z()});
    EXPECT_EQ(x.sparse_data_points, distinct.size());
    empty.epsilon_m = 0.05;  // coarser: fewer points, ceiling below 1
    const Metrics y = compute_metrics(cloud, sig, Alphabet{}, Model{}, empty, MetricsConfig{});
    EXPECT_LT(y.ceiling_inlier_rate, 1.0);
    EXPECT_LE(y.ceiling_inlier_rate, y.ceiling_inlier_rate_2sigma);
}

}  // namespace
}  // namespace recur3d
