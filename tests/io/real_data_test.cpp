// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The real scans in ../shared/data/real read with the counts, boxes and α their READMEs state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "io/dataset_reader.hpp"
#include "io/pcd.hpp"
#include "pipeline/config.hpp"
#include "stages/knn.hpp"

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string real_dir() { return std::string(RECUR3D_SOURCE_DIR) + "/../shared/data/real"; }

#define REQUIRE_REAL(sub)                         \
    const std::string dir = real_dir() + "/" sub; \
    if (!fs::exists(dir)) GTEST_SKIP() << "real data not found at " << dir;

void expect_box(const Scan& s, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double tol) {
    Eigen::Vector3f mn = Eigen::Vector3f::Constant(1e30F), mx = Eigen::Vector3f::Constant(-1e30F);
    for (const auto& p : s.points) {
        mn = mn.cwiseMin(p);
        mx = mx.cwiseMax(p);
    }
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(mn[a], lo[a], tol) << s.name << " axis " << a;
        EXPECT_NEAR(mx[a], hi[a], tol) << s.name << " axis " << a;
    }
}

// Median distance from every 20th point of `moving` within 10 m of its sensor to `fixed`.
double median_nn_distance(const Scan& moving, const Scan& fixed) {
    const KdTree tree(fixed.points);
    std::vector<double> d;
    for (std::size_t i = 0; i < moving.points.size(); i += 20) {
        const Point3f& p = moving.points[i];
        if ((p.cast<double>() - sensor_origin(moving)).norm() > 10.0) continue;
        Neighbor n;
        if (tree.nearest(p, n)) d.push_back(std::sqrt(n.squared_dist));
    }
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    return d[d.size() / 2];
}

TEST(RealData, Scan3dCountsAlphaAndOverlap) {
    REQUIRE_REAL("3dtk_example_scans");
    InputConfig c;
    c.min_range_m = 0.48;
    c.max_range_m = 32.7;
    c.drop_duplicates = false;
    const Dataset d = read_dataset(dir, c);
    ASSERT_EQ(d.scans.size(), 3u);
    const std::size_t valid[3] = {77614, 77831, 77583};
    const std::size_t no_return[3] = {1481, 1313, 1618};
    const std::size_t too_close[3] = {2265, 2216, 2159};
    for (std::size_t i = 0; i < 3; ++i) {
        const Scan& s = d.scans[i];
        EXPECT_EQ(s.name, "scan00" + std::to_string(i));
        EXPECT_EQ(s.raw_points, 81360u);
        EXPECT_EQ(s.points.size(), valid[i]);
        EXPECT_EQ(s.dropped.out_of_range, no_return[i]);
        EXPECT_EQ(s.dropped.zero_range + s.dropped.too_near, too_close[i]);
        EXPECT_NEAR(s.alpha_h_rad / kDeg, 0.5, 0.15 * 0.5);
        EXPECT_NEAR(s.alpha_v_rad / kDeg, 0.517, 0.15 * 0.517);
    }
    // scan000 in the world frame: README box in 3DTK cm, (x, y, z) → (z, −x, y) m.
    expect_box(d.scans[0], {0.0, -1.186, -2.221}, {32.358, 12.553, 9.437}, 0.001);
    // The robot drives ~1.57 m forward (world +x) to scan001.
    EXPECT_NEAR(sensor_origin(d.scans[1]).x(), 1.56917, 1e-6);
    // Posed, scan001 lies on scan000. Moved the wrong way (translation negated, as a sign
    // error in the 3DTK conversion would do) or left unposed, it fits worse.
    const double posed = median_nn_distance(d.scans[1], d.scans[0]);
    auto moved_by = [&](const Eigen::Vector3d& shift) {
        Scan m = d.scans[1];
        for (auto& p : m.points) p = (p.cast<double>() + shift).cast<float>();
        m.T_world_sensor.translation() += shift;
        return median_nn_distance(m, d.scans[0]);
    };
    const Eigen::Vector3d t = d.scans[1].T_world_sensor.translation();
    const double unposed = moved_by(-t), wrong_way = moved_by(-2.0 * t);
    std::printf("scan001 to scan000 median NN distance: posed %.4f, unposed %.4f, wrong way %.4f\n",
                posed, unposed, wrong_way);
    EXPECT_LT(posed, 0.035);
    EXPECT_GT(unposed, 1.5 * posed);
    EXPECT_GT(wrong_way, 2.5 * posed);
    // slam6d's registered .frames poses overlap at least as well.
    c.pose = PoseSource::kFrames;
    const Dataset f = read_dataset(dir, c);
    const double registered = median_nn_distance(f.scans[1], f.scans[0]);
    std::printf("with .frames poses: %.4f\n", registered);
    EXPECT_LT(registered, posed * 1.05);
}

TEST(RealData, PclRoomCompressedEqualsDerivedBinary) {
    REQUIRE_REAL("pcl_room_scans");
    InputConfig c;
    c.drop_duplicates = false;
    const std::size_t counts[2] = {112586, 112624};
    const Eigen::Vector3d lo[2] = {{-13.800, -6.493, -1.352}, {-12.552, -10.919, -1.718}};
    const Eigen::Vector3d hi[2] = {{15.447, 7.980, 1.709}, {12.299, 10.050, 1.882}};
    for (int i = 0; i < 2; ++i) {
        const std::string n = std::to_string(i + 1);
        const Scan a = read_pcd(dir + "/room_scan" + n + ".pcd", c);
        const Scan b = read_pcd(dir + "/derived/room_scan" + n + "_binary.pcd", c);
        ASSERT_EQ(a.points.size(), counts[i]);
        ASSERT_EQ(b.points.size(), counts[i]);
        EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), counts[i] * sizeof(Point3f)), 0);
        expect_box(a, lo[i], hi[i], 0.0015);
        EXPECT_TRUE(a.T_world_sensor.isApprox(Eigen::Isometry3d::Identity()));
        EXPECT_NEAR(a.alpha_v_rad / kDeg, 0.972, 0.15 * 0.972);
        EXPECT_NEAR(a.alpha_h_rad / kDeg, 1.2, 0.15 * 1.2);
    }
    // The README's self-hit gate: about 22,400 points within 0.5 m of the sensor.
    c.min_range_m = 0.5;
    const Scan g = read_pcd(dir + "/room_scan1.pcd", c);
    EXPECT_NEAR(static_cast<double>(g.dropped.too_near), 22400.0, 300.0);
    EXPECT_EQ(g.dropped.zero_range, 0u);
}

TEST(RealData, KittiCountsBoxesAndAlpha) {
    REQUIRE_REAL("kitti_hdl64_patchwork");
    const Dataset d = read_dataset(dir);
    ASSERT_EQ(d.scans.size(), 6u);
    const std::size_t counts[6] = {124668, 124605, 124478, 124167, 123969, 123924};
    const double box[6][6] = {{-78.087, 77.967, -55.723, 44.879, -11.557, 2.825},
                              {-79.161, 79.741, -54.585, 51.219, -11.296, 2.817},
                              {-79.461, 78.974, -53.133, 44.133, -11.030, 2.840},
                              {-79.271, 79.231, -43.661, 46.468, -10.755, 2.852},
                              {-80.000, 78.434, -43.271, 44.287, -10.485, 2.869},
                              {-77.549, 78.125, -41.430, 44.004, -10.202, 2.882}};
    for (std::size_t i = 0; i < 6; ++i) {
        const Scan& s = d.scans[i];
        EXPECT_EQ(s.raw_points, counts[i]);
        EXPECT_EQ(s.points.size(), counts[i]);  // no NaN, no zeros, no duplicates
        expect_box(s, {box[i][0], box[i][2], box[i][4]}, {box[i][1], box[i][3], box[i][5]}, 0.0015);
        EXPECT_NEAR(s.alpha_h_rad / kDeg, 0.18, 0.15 * 0.18);
        EXPECT_GE(s.alpha_v_rad / kDeg, 0.36 * 0.85);
        EXPECT_LE(s.alpha_v_rad / kDeg, 0.53 * 1.15);
    }
}

// configs/real_*.yaml parse as pipeline configs and read their data sets with the given α.
TEST(RealData, ConfigsParseAndApply) {
    const std::string configs = std::string(RECUR3D_SOURCE_DIR) + "/configs/";
    const struct {
        const char* config;
        const char* data;
        double alpha_h_deg, alpha_v_deg;
    } cases[] = {{"real_3dtk.yaml", "3dtk_example_scans", 0.5, 0.517},
                 {"real_pcl_room.yaml", "pcl_room_scans", 1.2, 0.972},
                 {"real_kitti.yaml", "kitti_hdl64_patchwork", 0.18, 0.4}};
    for (const auto& c : cases) {
        const pipeline::PipelineConfig pc = pipeline::load_config_file(configs + c.config);
        EXPECT_EQ(pc.input.alpha_h_deg, c.alpha_h_deg) << c.config;
        EXPECT_EQ(pc.input.alpha_v_deg, c.alpha_v_deg) << c.config;
        const std::string dir = real_dir() + "/" + c.data;
        if (!fs::exists(dir)) continue;
        const Dataset d = read_dataset(dir, pc.input);
        ASSERT_FALSE(d.scans.empty());
        for (const Scan& s : d.scans) {
            EXPECT_NEAR(s.alpha_h_rad / kDeg, c.alpha_h_deg, 1e-12) << s.name;
            EXPECT_NEAR(s.alpha_v_rad / kDeg, c.alpha_v_deg, 1e-12) << s.name;
            EXPECT_EQ(s.alpha_source, "config");
            EXPECT_EQ(s.raw_points, s.points.size() + s.dropped.total());
        }
    }
}

}  // namespace
}  // namespace recur3d::io
