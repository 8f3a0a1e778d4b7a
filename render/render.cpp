// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "render/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/palette.hpp"

namespace recur3d {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Orthonormal camera axes: forward, right, image up.
struct Axes {
    Eigen::Vector3d forward, right, up;
};

Axes camera_axes(const Camera& camera) {
    Axes a;
    a.forward = (camera.target - camera.eye).normalized();
    Eigen::Vector3d r = a.forward.cross(camera.up);
    // Looking along the up hint (the top view with up = z) leaves the roll open: take +y.
    if (r.norm() < 1e-9 * std::max(1.0, camera.up.norm()))
        r = a.forward.cross(Eigen::Vector3d::UnitY());
    if (r.norm() < 1e-9) r = a.forward.cross(Eigen::Vector3d::UnitX());
    a.right = r.normalized();
    a.up = a.right.cross(a.forward);
    return a;
}

double focal_px(const Camera& camera) {
    return 0.5 * camera.height / std::tan(0.5 * camera.vertical_fov_rad);
}

void check_camera(const Camera& camera) {
    if (camera.width < 1 || camera.height < 1)
        throw std::invalid_argument("camera width and height must be >= 1");
    if (!(camera.vertical_fov_rad > 0.0 && camera.vertical_fov_rad < kPi))
        throw std::invalid_argument("camera vertical_fov_rad must be in (0, pi)");
    if (!((camera.target - camera.eye).norm() > 0.0) || !camera.eye.allFinite() ||
        !camera.target.allFinite())
        throw std::invalid_argument("camera eye and target must be finite and distinct");
    if (!(camera.near_m > 0.0)) throw std::invalid_argument("camera near_m must be > 0");
}

// Nearest-rank q-quantile of one coordinate (q in [0, 1]).
float coordinate_quantile(std::span<const Point3f> points, int axis, double q) {
    std::vector<float> v(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) v[i] = points[i][axis];
    const auto k = static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

std::uint8_t to_byte(double value) {
    return static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
}

}  // namespace

std::optional<Projection> project(const Camera& camera, const Eigen::Vector3d& p) {
    const Axes a = camera_axes(camera);
    const Eigen::Vector3d d = p - camera.eye;
    const double depth = d.dot(a.forward);
    if (!(depth >= camera.near_m)) return std::nullopt;
    const double f = focal_px(camera);
    Projection out;
    out.x_px = 0.5 * camera.width + f * d.dot(a.right) / depth;
    out.y_px = 0.5 * camera.height - f * d.dot(a.up) / depth;
    out.depth = depth;
    return out;
}

Image render_points(std::span<const Point3f> points,
                    std::span<const Rgb> rgb,
                    const Camera& camera,
                    const RenderConfig& config) {
    if (rgb.size() != points.size())
        throw std::invalid_argument("render_points needs one colour per point");
    check_camera(camera);
    config.validate();
    const int w = camera.width, h = camera.height;
    const std::size_t pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    const Axes a = camera_axes(camera);
    const double f = focal_px(camera);
    const double target_depth = (camera.target - camera.eye).dot(a.forward);
    constexpr float kEmpty = std::numeric_limits<float>::infinity();
    std::vector<float> zbuf(pixels, kEmpty);
    std::vector<std::uint32_t> owner(pixels, 0);

    // Serial on purpose: the z-test with index tie-break is then trivially deterministic, and
    // a million splats take well under a second.
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Eigen::Vector3d d = points[i].cast<double>() - camera.eye;
        const double depth = d.dot(a.forward);
        if (!(depth >= camera.near_m) || !std::isfinite(depth)) continue;
        const double cx = 0.5 * w + f * d.dot(a.right) / depth;
        const double cy = 0.5 * h - f * d.dot(a.up) / depth;
        double r = config.point_radius_m > 0.0 ? config.point_radius_m * f / depth
                                               : config.point_radius_px * target_depth / depth;
        r = std::clamp(r, config.min_radius_px, config.max_radius_px);
        if (cx + r < 0.0 || cy + r < 0.0 || cx - r >= w || cy - r >= h) continue;
        const int px = static_cast<int>(std::floor(cx)), py = static_cast<int>(std::floor(cy));
        const int x0 = std::max(0, static_cast<int>(std::floor(cx - r)));
        const int x1 = std::min(w - 1, static_cast<int>(std::floor(cx + r)));
        const int y0 = std::max(0, static_cast<int>(std::floor(cy - r)));
        const int y1 = std::min(h - 1, static_cast<int>(std::floor(cy + r)));
        const auto z = static_cast<float>(depth);
        for (int y = y0; y <= y1; ++y) {
            for (int x = x0; x <= x1; ++x) {
                const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
                // The pixel holding the projection always counts, so no point vanishes.
                if (dx * dx + dy * dy > r * r && !(x == px && y == py)) continue;
                const std::size_t k = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                                      static_cast<std::size_t>(x);
                if (z < zbuf[k]) {
                    zbuf[k] = z;
                    owner[k] = static_cast<std::uint32_t>(i);
                }
            }
        }
    }

    float zmin = kEmpty, zmax = 0.0F;
    for (const float z : zbuf) {
        if (z == kEmpty) continue;
        zmin = std::min(zmin, z);
        zmax = std::max(zmax, z);
    }
    const double zspan = zmax > zmin ? static_cast<double>(zmax - zmin) : 1.0;

    Image image;
    image.width = w;
    image.height = h;
    image.rgb.assign(3 * pixels, static_cast<std::uint8_t>(config.background));
    // Eye-dome lighting: a pixel darkens by how much nearer its neighbours (2 px away) are, in
    // log depth, so silhouettes and creases show without normals.
    constexpr int kOffsets[8][2] = {{2, 0}, {-2, 0}, {0, 2},  {0, -2},
                                    {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
    constexpr double kEdgeGain = 60.0;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const std::size_t k = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                                  static_cast<std::size_t>(x);
            if (zbuf[k] == kEmpty) continue;
            const double lz = std::log(static_cast<double>(zbuf[k]));
            double response = 0.0;
            for (const auto& o : kOffsets) {
                const int nx = x + o[0], ny = y + o[1];
                if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
                const float nz = zbuf[static_cast<std::size_t>(ny) * static_cast<std::size_t>(w) +
                                      static_cast<std::size_t>(nx)];
                if (nz == kEmpty) continue;
                response += std::max(0.0, lz - std::log(static_cast<double>(nz)));
            }
            const double edge = std::exp(-config.edge_shading * kEdgeGain * response / 8.0);
            const double fade = 1.0 - config.depth_fade * (zbuf[k] - zmin) / zspan;
            const double shade = edge * fade;
            const Rgb& c = rgb[owner[k]];
            for (int ch = 0; ch < 3; ++ch)
                image.rgb[3 * k + static_cast<std::size_t>(ch)] =
                    to_byte(shade * c[static_cast<std::size_t>(ch)]);
        }
    }
    return image;
}

CameraView parse_camera_view(std::string_view name) {
    if (name == "perspective") return CameraView::kPerspective;
    if (name == "top") return CameraView::kTop;
    throw std::invalid_argument("view must be perspective or top, found '" + std::string(name) +
                                "'");
}

Camera auto_camera(std::span<const Point3f> points,
                   CameraView view,
                   int width,
                   int height,
                   double vertical_fov_rad) {
    Camera camera;
    camera.width = width;
    camera.height = height;
    camera.vertical_fov_rad = vertical_fov_rad;
    check_camera(camera);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(-1.0), hi = Eigen::Vector3d::Constant(1.0);
    if (!points.empty()) {
        for (int axis = 0; axis < 3; ++axis) {
            lo[axis] = coordinate_quantile(points, axis, 0.01);
            hi[axis] = coordinate_quantile(points, axis, 0.99);
        }
    }
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    // A flat or single-point box still needs a finite distance.
    const Eigen::Vector3d half = (0.5 * (hi - lo)).cwiseMax(1e-3);

    Eigen::Vector3d to_eye;  // unit vector from the target to the eye
    if (view == CameraView::kTop) {
        to_eye = Eigen::Vector3d::UnitZ();
        camera.up = Eigen::Vector3d::UnitY();
    } else {
        // Behind the scene (−y), turned 30° in azimuth so walls are not seen edge-on, 35° down.
        const double elevation = 35.0 * kPi / 180.0, azimuth = 30.0 * kPi / 180.0;
        to_eye = Eigen::Vector3d(-std::sin(azimuth) * std::cos(elevation),
                                 -std::cos(azimuth) * std::cos(elevation), std::sin(elevation));
        camera.up = Eigen::Vector3d::UnitZ();
    }
    camera.target = centre;
    camera.eye = centre + to_eye;  // provisional, only to get the axes
    const Axes a = camera_axes(camera);

    // Distance at which every box corner projects inside the image with a 4 % margin: for a
    // corner at c + q, x = q·right and y = q·up do not depend on the distance, its depth is
    // dist + q·forward, so each corner gives a linear lower bound.
    const double margin = 0.96;
    const double tan_v = std::tan(0.5 * vertical_fov_rad) * margin;
    const double tan_h = tan_v * width / height;
    double dist = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d q((corner & 1) ? half.x() : -half.x(),
                                (corner & 2) ? half.y() : -half.y(),
                                (corner & 4) ? half.z() : -half.z());
        const double s = q.dot(a.forward);
        dist = std::max(dist, std::abs(q.dot(a.right)) / tan_h - s);
        dist = std::max(dist, std::abs(q.dot(a.up)) / tan_v - s);
        dist = std::max(dist, 1e-3 - s);
    }
    camera.eye = centre + dist * to_eye;
    // Points nearer than a tenth of the nearest box corner are stray returns close to the
    // camera that would cover the picture with huge discs.
    double nearest = std::numeric_limits<double>::infinity();
    for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d q((corner & 1) ? half.x() : -half.x(),
                                (corner & 2) ? half.y() : -half.y(),
                                (corner & 4) ? half.z() : -half.z());
        nearest = std::min(nearest, dist + q.dot(a.forward));
    }
    camera.near_m = std::max(1e-3, 0.1 * nearest);
    return camera;
}

std::vector<Rgb> height_colours(std::span<const Point3f> points) {
    const HeightRamp ramp = height_ramp(points);
    std::vector<Rgb> out(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) out[i] = ramp.at(points[i].z());
    return out;
}

Image blank_image(int width, int height, Rgb colour) {
    if (width < 0 || height < 0) throw std::invalid_argument("image size must be >= 0");
    Image image;
    image.width = width;
    image.height = height;
    image.rgb.resize(3 * static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
    for (std::size_t i = 0; i < image.rgb.size(); i += 3) {
        image.rgb[i] = colour[0];
        image.rgb[i + 1] = colour[1];
        image.rgb[i + 2] = colour[2];
    }
    return image;
}

void paste(Image& canvas, const Image& tile, int x0, int y0) {
    for (int y = 0; y < tile.height; ++y) {
        const int cy = y0 + y;
        if (cy < 0 || cy >= canvas.height) continue;
        for (int x = 0; x < tile.width; ++x) {
            const int cx = x0 + x;
            if (cx < 0 || cx >= canvas.width) continue;
            const std::size_t src =
                3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(tile.width) +
                     static_cast<std::size_t>(x));
            const std::size_t dst =
                3 * (static_cast<std::size_t>(cy) * static_cast<std::size_t>(canvas.width) +
                     static_cast<std::size_t>(cx));
            std::copy_n(tile.rgb.begin() + static_cast<std::ptrdiff_t>(src), 3,
                        canvas.rgb.begin() + static_cast<std::ptrdiff_t>(dst));
        }
    }
}

}  // namespace recur3d
