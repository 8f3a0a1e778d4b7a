// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `render` and `gallery`.
#include "pipeline/render_command.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numeric>

#include "io/dataset_reader.hpp"
#include "io/ply_color.hpp"
#include "io/png.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/paths.hpp"

namespace recur3d::pipeline {
namespace {

constexpr double kPi = 3.14159265358979323846;

void write_image(const std::string& path, const Image& image) {
    io::write_png(path, static_cast<std::size_t>(image.width),
                  static_cast<std::size_t>(image.height), image.rgb);
    spdlog::info("wrote {} ({}×{})", path, image.width, image.height);
}

struct RenderCommandOptions {
    std::string ply;
    std::string model;
    std::string out;
    std::string view = "perspective";
    int width = 1280;
    int height = 960;
    double point_size_px = RenderConfig{}.point_radius_px;
    double point_size_m = 0.0;
    bool point_size_px_given = false;
    bool point_size_m_given = false;
    ConfigOptions config;  // its render section; --point-size and --point-size-m override it
    std::vector<double> z_range;
    std::size_t count = 16;
    int tile_px = 240;
};

int run_render(const RenderCommandOptions& o) {
    PictureOptions p;
    PipelineConfig config;
    try {
        p.view = parse_camera_view(o.view);
        p.width = o.width;
        p.height = o.height;
        config = o.config.resolve();
        p.render = config.render;
        if (o.point_size_px_given) p.render.point_radius_px = o.point_size_px;
        if (o.point_size_m_given) p.render.point_radius_m = o.point_size_m;
        p.render.validate();
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    if (o.z_range.size() == 2) {
        p.min_z_m = o.z_range[0];
        p.max_z_m = o.z_range[1];
        if (!(p.max_z_m > p.min_z_m)) throw UsageError("--z-range needs MIN < MAX");
    }
    check_output_path(o.out);
    const OutputLock lock(o.out);
    std::string ext = std::filesystem::path(o.ply).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".ply") {  // its own colours, if it has them
        render_ply_to_png(o.ply, o.out, p);
        return 0;
    }
    // Any other input: read as `inspect` would (the config's input section), every scan in the
    // world frame, coloured by height.
    const Dataset data = io::read_dataset(o.ply, config.input);
    PointCloud points;
    for (const Scan& s : data.scans) points.insert(points.end(), s.points.begin(), s.points.end());
    spdlog::info("read {}: {} scans, {} points (coloured by height)", o.ply, data.scans.size(),
                 points.size());
    write_image(o.out, render_cloud(points, {}, p));
    return 0;
}

int run_gallery(const RenderCommandOptions& o) {
    check_output_path(o.out);
    const OutputLock lock(o.out);
    const io::ModelFile model = io::read_model_file(o.model);
    const Image image = render_word_gallery(model, o.count, o.tile_px);
    spdlog::info("{}: {} words, {} instances; gallery of the {} most used", o.model,
                 model.alphabet.words.size(), model.model.instances.size(),
                 most_used_words(model.model, model.alphabet.words.size(), o.count).size());
    write_image(o.out, image);
    return 0;
}

}  // namespace

Image render_cloud(const PointCloud& points,
                   const std::vector<Rgb>& rgb,
                   const PictureOptions& options) {
    if (!rgb.empty() && rgb.size() != points.size())
        throw std::invalid_argument("render_cloud needs one colour per point or none");
    const std::vector<Rgb> colours = rgb.empty() ? height_colours(points) : rgb;
    PointCloud kept;
    std::vector<Rgb> kept_rgb;
    const bool slab = options.max_z_m > options.min_z_m;
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (slab && !(points[i].z() >= options.min_z_m && points[i].z() <= options.max_z_m))
            continue;
        kept.push_back(points[i]);
        kept_rgb.push_back(colours[i]);
    }
    const Camera camera = auto_camera(kept, options.view, options.width, options.height);
    return render_points(kept, kept_rgb, camera, options.render);
}

void render_ply_to_png(const std::string& ply_path,
                       const std::string& png_path,
                       const PictureOptions& options) {
    const io::ColoredPly cloud = io::read_ply_colored(ply_path);
    spdlog::info("read {}: {} points{}", ply_path, cloud.points.size(),
                 cloud.has_colour ? " with colours" : " without colours (coloured by height)");
    write_image(png_path, render_cloud(cloud.points, cloud.rgb, options));
}

std::vector<std::uint32_t> most_used_words(const Model& model,
                                           std::size_t alphabet_size,
                                           std::size_t count) {
    std::vector<std::size_t> uses(alphabet_size, 0);
    for (const Instance& inst : model.instances)
        if (inst.word < alphabet_size) ++uses[inst.word];
    std::vector<std::uint32_t> ids;
    for (std::uint32_t w = 0; w < alphabet_size; ++w)
        if (uses[w] > 0) ids.push_back(w);
    std::stable_sort(ids.begin(), ids.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return uses[a] > uses[b]; });
    if (ids.size() > count) ids.resize(count);
    return ids;
}

Image render_word_gallery(const io::ModelFile& model, std::size_t count, int tile_px) {
    if (tile_px < 16) throw std::invalid_argument("gallery tile size must be >= 16 pixels");
    const auto& words = model.alphabet.words;
    const std::vector<std::uint32_t> ids = most_used_words(model.model, words.size(), count);
    std::vector<std::size_t> uses(words.size(), 0);
    for (const Instance& inst : model.model.instances)
        if (inst.word < words.size()) ++uses[inst.word];

    // One scale for every tile: a sphere of radius δ (or of the largest word if δ is unset).
    double radius = model.alphabet.delta_m;
    if (!(radius > 0.0)) {
        for (const Word& w : words)
            for (const Point3f& p : w.points) radius = std::max(radius, double(p.norm()));
        if (!(radius > 0.0)) radius = 1.0;
    }
    // Word frame: z = surface normal toward the sensor, y = upright. Seen from the front
    // (normal side), 40° off the normal, from the upper right, so height relief shows.
    Camera camera;
    camera.width = tile_px;
    camera.height = tile_px;
    camera.vertical_fov_rad = 30.0 * kPi / 180.0;
    const Eigen::Vector3d dir = Eigen::Vector3d(0.45, 0.45, 0.77).normalized();
    const double dist = 1.08 * radius / std::sin(0.5 * camera.vertical_fov_rad);
    camera.target = Eigen::Vector3d::Zero();
    camera.eye = dist * dir;
    camera.up = Eigen::Vector3d::UnitY();
    RenderConfig render;
    render.point_radius_px = std::max(1.5, tile_px / 70.0);
    render.max_radius_px = std::max(6.0, tile_px / 20.0);
    render.depth_fade = 0.3;

    const int n = static_cast<int>(ids.size());
    const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))));
    const int rows = std::max(1, (n + cols - 1) / cols);
    constexpr int kGap = 6;
    Image canvas = blank_image(cols * tile_px + (cols + 1) * kGap,
                               rows * tile_px + (rows + 1) * kGap, Rgb{205, 205, 205});
    const int digit_scale = std::max(1, tile_px / 80);
    for (int t = 0; t < n; ++t) {
        const Word& word = words[ids[static_cast<std::size_t>(t)]];
        const std::vector<Rgb> rgb(word.points.size(),
                                   t == 0 ? kMostFrequentColour : kOtherWordColour);
        Image tile = render_points(word.points, rgb, camera, render);
        const Rgb ink{90, 90, 90};
        draw_digits(tile, std::to_string(ids[static_cast<std::size_t>(t)]), 3 * digit_scale,
                    3 * digit_scale, digit_scale, ink);
        draw_digits(tile, std::to_string(uses[ids[static_cast<std::size_t>(t)]]), 3 * digit_scale,
                    tile_px - 8 * digit_scale, digit_scale, ink);
        paste(canvas, tile, kGap + (t % cols) * (tile_px + kGap),
              kGap + (t / cols) * (tile_px + kGap));
    }
    return canvas;
}

void register_render_commands(CLI::App& app, const GlobalOptions& /*global*/, Action& action) {
    auto o = std::make_shared<RenderCommandOptions>();

    auto* render =
        app.add_subcommand("render", "render a point cloud or any supported input to PNG");
    render
        ->add_option("--input,-i,--ply", o->ply,
                     "a PLY file (its red green blue if present) or any other supported input: a "
                     "scan, a folder, a data set (coloured by height; the config's input: "
                     "section says how to read it)")
        ->required()
        ->check(CLI::ExistingPath);
    render->add_option("--out,-o", o->out, "PNG file to write")->required();
    render->add_option("--view", o->view, "viewpoint: perspective (oblique, 35 deg down) or top")
        ->check(CLI::IsMember({"perspective", "top"}));
    render->add_option("--width", o->width, "image width, pixels")->check(CLI::Range(1, 16384));
    render->add_option("--height", o->height, "image height, pixels")->check(CLI::Range(1, 16384));
    render
        ->add_option("--point-size", o->point_size_px,
                     "disc radius in pixels at the scene centre's depth (shrinks with depth; "
                     "overrides render.point_radius_px)")
        ->check(CLI::PositiveNumber)
        ->each([o](const std::string&) { o->point_size_px_given = true; });
    render
        ->add_option("--point-size-m", o->point_size_m,
                     "disc radius in metres instead (projected; overrides --point-size and "
                     "render.point_radius_m)")
        ->check(CLI::NonNegativeNumber)
        ->each([o](const std::string&) { o->point_size_m_given = true; });
    render
        ->add_option("--z-range", o->z_range,
                     "draw only points with MIN <= z <= MAX (e.g. to cut a ceiling off)")
        ->expected(2)
        ->type_name("MIN MAX");
    o->config.add_to(*render);  // the render.* keys: point sizes, background, shading
    render->callback([o, &action] { action = [o] { return run_render(*o); }; });

    auto* gallery = app.add_subcommand("gallery", "render the most used words of a model to PNG");
    gallery->add_option("--model,-m", o->model, "model file (.h5)")
        ->required()
        ->check(CLI::ExistingFile);
    gallery->add_option("--out,-o", o->out, "PNG file to write")->required();
    gallery->add_option("--count", o->count, "number of words (most instances first)")
        ->check(CLI::Range(1, 1024));
    gallery->add_option("--tile", o->tile_px, "tile size, pixels")->check(CLI::Range(16, 2048));
    gallery->callback([o, &action] { action = [o] { return run_gallery(*o); }; });
}

}  // namespace recur3d::pipeline
