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
#include <sstream>

#include "io/dataset_reader.hpp"
#include "io/ply_color.hpp"
#include "io/png.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/paths.hpp"
#include "render/palette.hpp"
#include "render/text.hpp"
#include "stages/data_cloud.hpp"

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
    std::string colour;  // "" = the file's colours (render) or render.colour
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

ColourScheme parse_colour(const std::string& name) {
    const auto scheme = parse_enum<ColourScheme>(name);
    if (!scheme)
        throw UsageError("--colour must be " + enum_choices<ColourScheme>() + ", found '" + name +
                         "'");
    return *scheme;
}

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
    if (o.ply.empty() && o.model.empty()) throw UsageError("render needs --input or --model");
    const bool colour_given = !o.colour.empty();
    const ColourScheme colour = colour_given ? parse_colour(o.colour) : ColourScheme::kWord;
    if (o.model.empty() && colour_given &&
        (colour == ColourScheme::kWord || colour == ColourScheme::kPaper))
        throw UsageError("--colour " + o.colour +
                         " needs --model (the words of the points); a PLY keeps its colours");
    check_output_path(o.out);
    const OutputLock lock(o.out);
    if (!o.model.empty()) {
        // R̂ of the model, coloured by word; with --input, the data it leaves unexplained black.
        const io::ModelFile model = io::read_model_file(o.model);
        const Reconstruction r = reconstruct(model.alphabet, model.model, model.epsilon_m);
        PointCloud uncovered;
        if (!o.ply.empty()) {
            const PipelineConfig mc = model_config(model, o.model);
            const Dataset data = io::read_dataset(o.ply, mc.input);
            const DataCloud cloud(data);
            const auto sigmas = compute_sigmas(data, mc.likelihood);
            uncovered = uncovered_points(cloud.points(), sigmas, r.points, 2.0);
            p.sensor_z_m = mean_sensor_z(data);
        }
        const ColouredCloud c =
            colour_reconstruction(model, r, o.ply.empty() ? nullptr : &uncovered,
                                  colour_given ? colour : p.render.colour);
        spdlog::info("{}: {} reconstructed points, {} unexplained data points", o.model,
                     r.points.size(), uncovered.size());
        write_image(o.out, render_cloud(c.points, c.rgb, p, &c.legend));
        return 0;
    }
    std::string ext = std::filesystem::path(o.ply).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".ply") {  // its own colours, if it has them
        render_ply_to_png(o.ply, o.out, p, colour);
        return 0;
    }
    // Any other input: read as `inspect` would (the config's input section), every scan in the
    // world frame, coloured by height.
    const Dataset data = io::read_dataset(o.ply, config.input);
    PointCloud points;
    for (const Scan& s : data.scans) points.insert(points.end(), s.points.begin(), s.points.end());
    spdlog::info("read {}: {} scans, {} points ({})", o.ply, data.scans.size(), points.size(),
                 colour_given && colour == ColourScheme::kPlain ? "plain" : "coloured by height");
    p.sensor_z_m = mean_sensor_z(data);
    if (colour_given && colour == ColourScheme::kPlain) {
        Legend legend;
        legend.title = "points";
        legend.entries.push_back({kPlainColour, std::to_string(points.size()) + " points"});
        write_image(
            o.out, render_cloud(points, std::vector<Rgb>(points.size(), kPlainColour), p, &legend));
    } else {
        write_image(o.out, render_cloud(points, {}, p));
    }
    return 0;
}

int run_gallery(const RenderCommandOptions& o) {
    const ColourScheme colour = o.colour.empty() ? ColourScheme::kWord : parse_colour(o.colour);
    check_output_path(o.out);
    const OutputLock lock(o.out);
    const io::ModelFile model = io::read_model_file(o.model);
    const Image image = render_word_gallery(model, o.count, o.tile_px, colour);
    spdlog::info("{}: {} words, {} instances; gallery of the {} most used", o.model,
                 model.alphabet.words.size(), model.model.instances.size(),
                 most_used_words(model.alphabet, model.model, o.count).size());
    write_image(o.out, image);
    return 0;
}

std::string metres_text(double z) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f m", z);
    return buf;
}

constexpr std::string_view kLegendPrefix = "recur3d legend ";

}  // namespace

double mean_sensor_z(const Dataset& data) {
    double s = 0.0;
    for (const Scan& scan : data.scans) s += scan.T_world_sensor.translation().z();
    return data.scans.empty() ? std::numeric_limits<double>::quiet_NaN()
                              : s / static_cast<double>(data.scans.size());
}

Image render_cloud(const PointCloud& points,
                   const std::vector<Rgb>& rgb,
                   const PictureOptions& options,
                   const Legend* legend,
                   PictureInfo* info) {
    if (!rgb.empty() && rgb.size() != points.size())
        throw std::invalid_argument("render_cloud needs one colour per point or none");
    PictureInfo local;
    PictureInfo& out = info != nullptr ? *info : local;
    out = PictureInfo{};
    double lo = options.min_z_m, hi = options.max_z_m;
    bool slab = hi > lo;
    std::vector<std::string> notes;
    if (slab) {
        notes.push_back("z from " + metres_text(lo) + " to " + metres_text(hi));
    } else if (options.auto_ceiling && options.view == CameraView::kPerspective) {
        const PointCloud& probe =
            options.ceiling_reference != nullptr ? *options.ceiling_reference : points;
        const double eye = std::isnan(options.sensor_z_m) ? mean_z(probe) : options.sensor_z_m;
        out.ceiling = ceiling_cut(probe, eye);
        spdlog::debug(
            "ceiling test: top layer at z = {:.2f} m, {:.1f} % of the points, {:.0f} % of the "
            "footprint, eye at {:.2f} m: {}",
            out.ceiling.layer_z_m, 100.0 * out.ceiling.share, 100.0 * out.ceiling.coverage, eye,
            out.ceiling.found ? "a ceiling" : "no ceiling");
        if (out.ceiling.found) {
            slab = true;
            lo = -std::numeric_limits<double>::infinity();
            hi = out.ceiling.cut_z_m;
            notes.push_back("ceiling cut above " + metres_text(hi));
            spdlog::info(
                "ceiling at z = {:.2f} m ({:.0f} % of the points, {:.0f} % of the footprint): "
                "drawn up to z = {:.2f} m (--z-range MIN MAX to choose)",
                out.ceiling.layer_z_m, 100.0 * out.ceiling.share, 100.0 * out.ceiling.coverage, hi);
        }
    }
    PointCloud kept;
    std::vector<Rgb> kept_rgb;
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (slab && !(points[i].z() >= lo && points[i].z() <= hi)) continue;
        kept.push_back(points[i]);
        if (!rgb.empty()) kept_rgb.push_back(rgb[i]);
    }
    out.drawn = kept.size();
    Legend shown;
    if (rgb.empty()) {
        // The ramp over what is drawn, so a cut ceiling does not take half the colours.
        const HeightRamp ramp = height_ramp(kept);
        kept_rgb.reserve(kept.size());
        for (const Point3f& q : kept) kept_rgb.push_back(ramp.at(q.z()));
        if (legend != nullptr) shown = *legend;
        if (shown.title.empty()) shown.title = "colour: height";
        shown.bar = height_bar(ramp);
    } else if (legend != nullptr) {
        shown = *legend;
    } else {
        shown.title = "colours from the file";
    }
    shown.notes.insert(shown.notes.end(), notes.begin(), notes.end());
    if (!options.legend)
        return render_points(kept, kept_rgb,
                             auto_camera(kept, options.view, options.width, options.height),
                             options.render);
    return render_with_legend(kept, kept_rgb, options.view, options.width, options.height,
                              options.render, shown, &out.legend);
}

void render_ply_to_png(const std::string& ply_path,
                       const std::string& png_path,
                       const PictureOptions& options,
                       ColourScheme recolour) {
    const io::ColoredPly cloud = io::read_ply_colored(ply_path);
    const bool keep =
        cloud.has_colour && (recolour == ColourScheme::kWord || recolour == ColourScheme::kPaper);
    spdlog::info("read {}: {} points{}", ply_path, cloud.points.size(),
                 keep ? " with colours" : " (coloured by height)");
    if (recolour == ColourScheme::kPlain) {
        Legend legend;
        legend.title = "points";
        legend.entries.push_back({kPlainColour, std::to_string(cloud.points.size()) + " points"});
        write_image(png_path,
                    render_cloud(cloud.points, std::vector<Rgb>(cloud.points.size(), kPlainColour),
                                 options, &legend));
        return;
    }
    if (!keep) {
        write_image(png_path, render_cloud(cloud.points, {}, options));
        return;
    }
    const std::optional<Legend> legend = legend_from_comments(cloud.comments);
    write_image(png_path,
                render_cloud(cloud.points, cloud.rgb, options, legend ? &*legend : nullptr));
}

std::vector<std::string> legend_comments(const Legend& legend) {
    std::vector<std::string> out;
    const std::string prefix(kLegendPrefix);
    out.push_back(prefix + "title " + legend.title);
    for (const LegendEntry& e : legend.entries)
        out.push_back(prefix + "entry " + std::to_string(e.colour[0]) + " " +
                      std::to_string(e.colour[1]) + " " + std::to_string(e.colour[2]) + " " +
                      e.label);
    if (legend.bar) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "bar %.17g %.17g", legend.bar->low, legend.bar->high);
        out.push_back(prefix + buf);
    }
    return out;
}

std::optional<Legend> legend_from_comments(const std::vector<std::string>& comments) {
    Legend legend;
    bool any = false;
    for (const std::string& c : comments) {
        if (c.rfind(kLegendPrefix, 0) != 0) continue;
        std::istringstream in(c.substr(kLegendPrefix.size()));
        std::string kind;
        in >> kind;
        std::string rest;
        if (kind == "title") {
            std::getline(in >> std::ws, rest);
            legend.title = rest;
            any = true;
        } else if (kind == "entry") {
            int r = -1, g = -1, b = -1;
            in >> r >> g >> b;
            std::getline(in >> std::ws, rest);
            if (!in.fail() && r >= 0 && r <= 255 && g >= 0 && g <= 255 && b >= 0 && b <= 255) {
                legend.entries.push_back(
                    {Rgb{static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g),
                         static_cast<std::uint8_t>(b)},
                     rest});
                any = true;
            }
        } else if (kind == "bar") {
            double low = 0.0, high = 0.0;
            in >> low >> high;
            if (!in.fail() && high > low) {
                legend.bar = height_bar(HeightRamp{low, high});
                any = true;
            }
        }
    }
    if (!any) return std::nullopt;
    return legend;
}

std::vector<std::uint32_t> most_used_words(const Alphabet& alphabet,
                                           const Model& model,
                                           std::size_t count) {
    std::vector<std::uint32_t> ids;
    for (const WordShare& s : word_shares(alphabet, model)) {
        if (ids.size() == count) break;
        ids.push_back(s.word);
    }
    return ids;
}

int gallery_label_band(int tile_px) {
    const int scale = std::max(1, tile_px / 240);
    return (2 * 11 + 4) * scale;
}

Image render_word_gallery(const io::ModelFile& model,
                          std::size_t count,
                          int tile_px,
                          ColourScheme scheme) {
    if (tile_px < 16) throw std::invalid_argument("gallery tile size must be >= 16 pixels");
    const auto& words = model.alphabet.words;
    const std::vector<WordShare> shares = word_shares(model.alphabet, model.model);
    const std::size_t n_tiles = std::min(count, shares.size());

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

    // The colour each word has in a reconstruction picture of the same scheme.
    const auto colour_of = [&](std::size_t rank) {
        if (scheme == ColourScheme::kPaper)
            return rank == 0 ? kPaperMostUsedColour : kPaperOtherColour;
        if (scheme == ColourScheme::kWord)
            return rank < kWordPalette.size() ? kWordPalette[rank] : kOtherWordsColour;
        return kPlainColour;
    };
    const int n = static_cast<int>(n_tiles);
    const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))));
    const int rows = std::max(1, (n + cols - 1) / cols);
    constexpr int kGap = 6;
    const int band = gallery_label_band(tile_px);
    const int cell_h = tile_px + band;
    Image canvas = blank_image(cols * tile_px + (cols + 1) * kGap,
                               rows * cell_h + (rows + 1) * kGap, Rgb{205, 205, 205});
    const int scale = std::max(1, tile_px / 240);
    const Rgb ink{40, 40, 40};
    for (int t = 0; t < n; ++t) {
        const WordShare& s = shares[static_cast<std::size_t>(t)];
        const Word& word = words[s.word];
        const std::vector<Rgb> rgb(word.points.size(), colour_of(static_cast<std::size_t>(t)));
        const int x0 = kGap + (t % cols) * (tile_px + kGap);
        const int y0 = kGap + (t / cols) * (cell_h + kGap);
        paste(canvas, render_points(word.points, rgb, camera, render), x0, y0);
        fill_rect(canvas, x0, y0 + tile_px, tile_px, band, Rgb{255, 255, 255});
        char line1[64], line2[64];
        std::snprintf(line1, sizeof line1, "word %u  %.1f %%", s.word, 100.0 * s.share);
        std::snprintf(line2, sizeof line2, "%zu inst, %zu pts", s.instances, word.points.size());
        draw_text(canvas, line1, x0 + 3 * scale, y0 + tile_px + 3 * scale, scale, ink);
        draw_text(canvas, line2, x0 + 3 * scale, y0 + tile_px + 14 * scale, scale, ink);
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
                     "section says how to read it); with --model, the data the model explains")
        ->check(CLI::ExistingPath);
    render
        ->add_option("--model,-m", o->model,
                     "a model file (.h5): draw its reconstruction coloured by --colour (with "
                     "--input, the data points it leaves unexplained in black)")
        ->check(CLI::ExistingFile);
    render
        ->add_option("--colour,--color", o->colour,
                     "word (the 7 words with the largest share of points, the rest grey), paper "
                     "(the most used word yellow, the rest blue), height or plain; word and paper "
                     "need --model (default: render.colour there, else the PLY's own colours)")
        ->check(CLI::IsMember({"word", "paper", "height", "plain"}));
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
                     "draw only points with MIN <= z <= MAX (without it, a perspective view drops "
                     "a ceiling it finds)")
        ->expected(2)
        ->type_name("MIN MAX");
    o->config.add_to(*render);  // the render.* keys: point sizes, background, shading
    render->callback([o, &action] { action = [o] { return run_render(*o); }; });

    auto* gallery = app.add_subcommand("gallery", "render the most used words of a model to PNG");
    gallery->add_option("--model,-m", o->model, "model file (.h5)")
        ->required()
        ->check(CLI::ExistingFile);
    gallery->add_option("--out,-o", o->out, "PNG file to write")->required();
    gallery
        ->add_option("--count", o->count,
                     "number of words (largest share of reconstructed points first)")
        ->check(CLI::Range(1, 1024));
    gallery
        ->add_option("--colour,--color", o->colour,
                     "word (as reconstructions: the 7 most used in the palette, the rest grey), "
                     "paper (the first yellow, the rest blue) or plain")
        ->check(CLI::IsMember({"word", "paper", "plain"}));
    gallery->add_option("--tile", o->tile_px, "tile size, pixels")->check(CLI::Range(16, 2048));
    gallery->callback([o, &action] { action = [o] { return run_gallery(*o); }; });
}

}  // namespace recur3d::pipeline
