// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "render/render.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "render/text.hpp"

namespace recur3d {
namespace {

constexpr Rgb kYellow{255, 210, 0};
constexpr Rgb kBlue{40, 110, 230};
constexpr Rgb kWhite{250, 250, 250};

// Eye 10 m behind the origin on −y looking along +y, 90° vertical FOV on 200 × 100 pixels:
// focal length f = 50 / tan(45°) = 50 px, right = +x, up = +z, so a point (x, y, z) lands at
// column 100 + 50·x/(y + 10), row 50 − 50·z/(y + 10).
Camera test_camera() {
    Camera c;
    c.eye = Eigen::Vector3d(0.0, -10.0, 0.0);
    c.target = Eigen::Vector3d::Zero();
    c.up = Eigen::Vector3d::UnitZ();
    c.vertical_fov_rad = M_PI / 2.0;
    c.width = 200;
    c.height = 100;
    return c;
}

// No shading, so colours come through exactly.
RenderConfig flat(double radius_px) {
    RenderConfig r;
    r.point_radius_px = radius_px;
    r.depth_fade = 0.0;
    r.edge_shading = 0.0;
    return r;
}

TEST(RenderTest, ProjectMatchesThePinholeModel) {
    const auto p = project(test_camera(), Eigen::Vector3d(-3.9, 0.0, -0.1));
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->x_px, 80.5, 1e-9);  // 100 + 50·(−3.9)/10
    EXPECT_NEAR(p->y_px, 50.5, 1e-9);  // 50 − 50·(−0.1)/10
    EXPECT_NEAR(p->depth, 10.0, 1e-12);
    EXPECT_FALSE(project(test_camera(), Eigen::Vector3d(0.0, -20.0, 0.0)).has_value());
}

TEST(RenderTest, ClustersAppearWhereThePinholeModelPutsThem) {
    // Yellow left of centre at pixel (80, 50); blue right and higher at (120, 45).
    const PointCloud points{Point3f(-3.9F, 0.0F, -0.1F), Point3f(4.1F, 0.0F, 0.9F)};
    const std::vector<Rgb> rgb{kYellow, kBlue};
    const Image image = render_points(points, rgb, test_camera(), flat(3.2));
    ASSERT_EQ(image.width, 200);
    ASSERT_EQ(image.height, 100);
    ASSERT_EQ(image.rgb.size(), 200U * 100U * 3U);
    EXPECT_EQ(image.at(80, 50), kYellow);
    EXPECT_EQ(image.at(120, 45), kBlue);
    // Disc of radius 3.2 px at depth 10 = target depth: pixel centres within 3.2 px are covered.
    EXPECT_EQ(image.at(82, 50), kYellow);  // 2 px right
    EXPECT_EQ(image.at(80, 47), kYellow);  // 3 px up
    EXPECT_EQ(image.at(83, 51), kYellow);  // √10 < 3.2
    EXPECT_EQ(image.at(84, 50), kWhite);   // 4 px right
    EXPECT_EQ(image.at(83, 53), kWhite);   // √18 > 3.2
    // Count: a radius-3.2 disc centred on a pixel centre covers the 37 lattice points with
    // dx² + dy² <= 10 (1 + 4 + 4 + 4 + 8 + 4 + 4 + 8); both discs are whole inside the image.
    std::size_t yellow = 0, blue = 0, other = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const Rgb c = image.at(x, y);
            if (c == kYellow)
                ++yellow;
            else if (c == kBlue)
                ++blue;
            else if (c != kWhite)
                ++other;
        }
    EXPECT_EQ(yellow, 37U);
    EXPECT_EQ(blue, 37U);
    EXPECT_EQ(other, 0U);
    EXPECT_EQ(image.at(0, 0), kWhite);
    EXPECT_EQ(image.at(199, 99), kWhite);
}

TEST(RenderTest, RadiusFallsWithDepth) {
    // At depth 20 (y = 10) the radius is 5·10/20 = 2.5 px; the point lands at (100.5, 50.5).
    const PointCloud far{Point3f(0.2F, 10.0F, -0.2F)};
    const Image image = render_points(far, std::vector<Rgb>{kBlue}, test_camera(), flat(5.0));
    EXPECT_EQ(image.at(100, 50), kBlue);
    EXPECT_EQ(image.at(102, 50), kBlue);
    EXPECT_EQ(image.at(103, 50), kWhite);
    // A point size in metres: r = 1 m · 50 px / 20 m = 2.5 px, whatever point_radius_px says.
    RenderConfig metric = flat(0.5);
    metric.point_radius_m = 1.0;
    const Image m = render_points(far, std::vector<Rgb>{kBlue}, test_camera(), metric);
    EXPECT_EQ(m.at(102, 50), kBlue);
    EXPECT_EQ(m.at(103, 50), kWhite);
}

TEST(RenderTest, NearerPointWinsTheZBufferInEitherOrder) {
    // Both project to the centre of pixel (100, 50): column 100 + 50·x/d = 100.5 → x = d/100.
    const Point3f near(0.05F, -5.0F, -0.05F);  // depth 5
    const Point3f far(0.15F, 5.0F, -0.15F);    // depth 15
    const auto near_first = render_points(PointCloud{near, far}, std::vector<Rgb>{kYellow, kBlue},
                                          test_camera(), flat(1.0));
    const auto far_first = render_points(PointCloud{far, near}, std::vector<Rgb>{kBlue, kYellow},
                                         test_camera(), flat(1.0));
    EXPECT_EQ(near_first.at(100, 50), kYellow);
    EXPECT_EQ(far_first.at(100, 50), kYellow);
    // Equal depth: the lower index wins.
    const auto tie = render_points(PointCloud{far, far}, std::vector<Rgb>{kBlue, kYellow},
                                   test_camera(), flat(1.0));
    EXPECT_EQ(tie.at(100, 50), kBlue);
}

TEST(RenderTest, PointsBehindTheCameraAreNotDrawn) {
    const PointCloud behind{Point3f(0.0F, -12.0F, 0.0F)};
    const Image image = render_points(behind, std::vector<Rgb>{kBlue}, test_camera(), flat(3.0));
    for (std::size_t i = 0; i < image.rgb.size(); ++i) ASSERT_EQ(image.rgb[i], 250);
}

TEST(RenderTest, ShadingDarkensTheFartherButKeepsTheNearColour) {
    // Two points side by side at depths 10 and 20 with fade 0.5: the nearer keeps its colour,
    // the farther is scaled by 1 − 0.5 = 0.5.
    RenderConfig r = flat(1.0);
    r.depth_fade = 0.5;
    const PointCloud points{Point3f(-3.9F, 0.0F, -0.1F), Point3f(2.0F * 4.1F, 10.0F, -0.2F)};
    const Image image = render_points(points, std::vector<Rgb>{kYellow, kYellow}, test_camera(), r);
    EXPECT_EQ(image.at(80, 50), kYellow);
    // Far point: column 100 + 50·8.2/20 = 120.5, row 50 + 50·0.2/20 = 50.5.
    EXPECT_EQ(image.at(120, 50), (Rgb{128, 105, 0}));  // 255·0.5 = 127.5 → 128, 210·0.5 = 105
}

TEST(RenderTest, EdgeShadingDarkensTheFartherSideOfASilhouetteOnly) {
    // A near wall (depth 5) over a far wall (depth 20): far pixels next to the near ones
    // darken; pixels of the near wall and far pixels away from the edge do not.
    PointCloud points;
    std::vector<Rgb> rgb;
    for (int row = 0; row < 100; ++row)
        for (int col = 0; col < 200; ++col) {
            const bool near = col < 100;
            const double d = near ? 5.0 : 20.0;
            points.emplace_back(static_cast<float>((col + 0.5 - 100.0) * d / 50.0),
                                static_cast<float>(d - 10.0),
                                static_cast<float>((50.0 - row - 0.5) * d / 50.0));
            rgb.push_back(kBlue);
        }
    RenderConfig r = flat(0.5);
    r.max_radius_px = 0.5;  // one pixel per point, so the edge stays between columns 99 and 100
    r.edge_shading = 1.0;
    const Image image = render_points(points, rgb, test_camera(), r);
    EXPECT_EQ(image.at(99, 50), kBlue);   // near side of the edge
    EXPECT_EQ(image.at(150, 50), kBlue);  // far wall, far from the edge
    const Rgb edge = image.at(100, 50);   // far side, next to the near wall
    EXPECT_LT(edge[2], kBlue[2]);
}

TEST(RenderTest, DeterministicBytes) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-3.0F, 3.0F);
    PointCloud points;
    std::vector<Rgb> rgb;
    for (int i = 0; i < 20000; ++i) {
        points.emplace_back(u(rng), u(rng), u(rng));
        rgb.push_back(i % 3 == 0 ? kYellow : kBlue);
    }
    const Camera camera = auto_camera(points, CameraView::kPerspective, 320, 240);
    const Image a = render_points(points, rgb, camera, RenderConfig{});
    const Image b = render_points(points, rgb, camera, RenderConfig{});
    EXPECT_EQ(a.rgb, b.rgb);
    EXPECT_EQ(auto_camera(points, CameraView::kPerspective, 320, 240).eye,
              auto_camera(points, CameraView::kPerspective, 320, 240).eye);
}

TEST(RenderTest, AutoCameraFramesTheWholeBox) {
    // A 10 × 4 × 3 m box of points (corners and a grid): every point must project inside.
    PointCloud points;
    for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 8; ++j)
            for (int k = 0; k <= 6; ++k)
                points.emplace_back(5.0F + 0.5F * static_cast<float>(i),
                                    -2.0F + 0.5F * static_cast<float>(j),
                                    1.0F + 0.5F * static_cast<float>(k));
    for (const CameraView view : {CameraView::kPerspective, CameraView::kTop}) {
        const Camera c = auto_camera(points, view, 400, 300);
        std::size_t inside = 0;
        double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
        for (const Point3f& p : points) {
            const auto q = project(c, p.cast<double>());
            ASSERT_TRUE(q.has_value());
            if (q->x_px >= 0 && q->x_px < 400 && q->y_px >= 0 && q->y_px < 300) ++inside;
            min_x = std::min(min_x, q->x_px);
            max_x = std::max(max_x, q->x_px);
            min_y = std::min(min_y, q->y_px);
            max_y = std::max(max_y, q->y_px);
        }
        EXPECT_EQ(inside, points.size());
        // The bound is tight: the outermost corner sits 4 % inside an image edge.
        const double reach = std::max({(max_x - 200.0) / 200.0, (200.0 - min_x) / 200.0,
                                       (max_y - 150.0) / 150.0, (150.0 - min_y) / 150.0});
        EXPECT_NEAR(reach, 0.96, 1e-6);
        // The box centre is on the optical axis.
        const auto centre = project(c, Eigen::Vector3d(10.0, 0.0, 2.5));
        EXPECT_NEAR(centre->x_px, 200.0, 1e-6);
        EXPECT_NEAR(centre->y_px, 150.0, 1e-6);
    }
    // Top view: straight down, +y up in the image, +x to the right.
    const Camera top = auto_camera(points, CameraView::kTop, 400, 300);
    EXPECT_NEAR((top.target - top.eye).normalized().z(), -1.0, 1e-12);
    const auto a = project(top, Eigen::Vector3d(10.0, 1.0, 2.5));
    const auto b = project(top, Eigen::Vector3d(11.0, 0.0, 2.5));
    EXPECT_LT(a->y_px, 150.0);
    EXPECT_NEAR(a->x_px, 200.0, 1e-6);
    EXPECT_GT(b->x_px, 200.0);
    // Perspective: looking down by 35°.
    const Camera persp = auto_camera(points, CameraView::kPerspective, 400, 300);
    const Eigen::Vector3d f = (persp.target - persp.eye).normalized();
    EXPECT_NEAR(std::asin(-f.z()), 35.0 * M_PI / 180.0, 1e-9);
}

TEST(RenderTest, AutoCameraIgnoresAFewStrayPoints) {
    PointCloud points;
    for (int i = 0; i < 1000; ++i)
        points.emplace_back(static_cast<float>(i % 10), static_cast<float>(i / 100), 0.0F);
    const Camera tight = auto_camera(points, CameraView::kTop, 200, 200);
    points.emplace_back(500.0F, 500.0F, 0.0F);  // one stray return, under the 1 % tails
    const Camera with_stray = auto_camera(points, CameraView::kTop, 200, 200);
    EXPECT_NEAR((with_stray.eye - tight.eye).norm(), 0.0, 1e-9);
}

TEST(RenderTest, EmptyAndMismatchedInputs) {
    const Image empty =
        render_points(PointCloud{}, std::vector<Rgb>{}, test_camera(), RenderConfig{});
    EXPECT_EQ(empty.rgb, std::vector<std::uint8_t>(200 * 100 * 3, 250));
    const Camera c = auto_camera(PointCloud{}, CameraView::kPerspective, 64, 48);
    EXPECT_TRUE(c.eye.allFinite());
    EXPECT_THROW(render_points(PointCloud{Point3f::Zero()}, std::vector<Rgb>{}, test_camera(),
                               RenderConfig{}),
                 std::invalid_argument);
    Camera bad = test_camera();
    bad.width = 0;
    EXPECT_THROW(render_points(PointCloud{}, std::vector<Rgb>{}, bad, RenderConfig{}),
                 std::invalid_argument);
    RenderConfig cfg;
    cfg.depth_fade = 1.0;
    EXPECT_THROW(cfg.validate(), std::invalid_argument);
    EXPECT_THROW(parse_camera_view("side"), std::invalid_argument);
    EXPECT_EQ(parse_camera_view("top"), CameraView::kTop);
}

TEST(RenderTest, TextUsesTheBitmapFont) {
    Image image = blank_image(20, 9, kWhite);
    draw_text(image, "1m", 0, 1, 1, Rgb{0, 0, 0});
    // "1" and "m" of the 5×7 table, drawn by hand; columns 5 and 11 are the gaps.
    const char* expected[7] = {"..#.. .....", ".##.. .....", "..#.. ##.#.", "..#.. #.#.#",
                               "..#.. #.#.#", "..#.. #...#", ".###. #...#"};
    for (int row = 0; row < 7; ++row)
        for (int col = 0; col < 11; ++col)
            EXPECT_EQ(image.at(col, row + 1) == (Rgb{0, 0, 0}), expected[row][col] == '#')
                << row << "," << col;
    for (int col = 0; col < 20; ++col) EXPECT_EQ(image.at(col, 0), kWhite);  // above the text
    EXPECT_EQ(text_width("1m", 1), 11);
    EXPECT_EQ(text_width("1m", 3), 33);
    EXPECT_EQ(text_width("", 2), 0);
    // Every printable character draws something but the space; others draw as '?'.
    for (char ch = 33; ch < 127; ++ch) {
        Image g = blank_image(6, 7, kWhite);
        draw_text(g, std::string(1, ch), 0, 0, 1, Rgb{0, 0, 0});
        EXPECT_NE(g.rgb, blank_image(6, 7, kWhite).rgb) << ch;
    }
    Image q = blank_image(6, 7, kWhite), u = blank_image(6, 7, kWhite);
    draw_text(q, "?", 0, 0, 1, Rgb{0, 0, 0});
    draw_text(u, "\x01", 0, 0, 1, Rgb{0, 0, 0});
    EXPECT_EQ(q.rgb, u.rgb);
    EXPECT_THROW(draw_text(image, "1", 0, 0, 0, kWhite), std::invalid_argument);
}

TEST(RenderTest, HeightColoursRampFromLowToHigh) {
    PointCloud points;
    for (int i = 0; i <= 100; ++i) points.emplace_back(0.0F, 0.0F, static_cast<float>(i));
    const auto c = height_colours(points);
    ASSERT_EQ(c.size(), points.size());
    EXPECT_EQ(c[0], (Rgb{55, 65, 95}));       // below the 1st percentile: the low stop
    EXPECT_EQ(c[100], (Rgb{230, 195, 140}));  // above the 99th: the high stop
    EXPECT_LT(c[10][0], c[90][0]);
}

TEST(RenderTest, PasteClipsToTheCanvas) {
    Image canvas = blank_image(4, 4, kWhite);
    const Image tile = blank_image(3, 3, kBlue);
    paste(canvas, tile, 2, -1);
    EXPECT_EQ(canvas.at(2, 0), kBlue);
    EXPECT_EQ(canvas.at(3, 1), kBlue);
    EXPECT_EQ(canvas.at(3, 2), kWhite);
    EXPECT_EQ(canvas.at(1, 0), kWhite);
}

}  // namespace
}  // namespace recur3d
