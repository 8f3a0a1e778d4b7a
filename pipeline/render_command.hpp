// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Pictures for readers: a rendered view of a (coloured) point cloud and a gallery of the most
// used words of a model, as PNG. Used by `recur3d render`, `recur3d gallery` and reproduce.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "io/model_file.hpp"
#include "render/ceiling.hpp"
#include "render/legend.hpp"
#include "render/render.hpp"

namespace recur3d::pipeline {

/// How a picture is made.
struct PictureOptions {
    CameraView view = CameraView::kPerspective;  ///< auto_camera viewpoint
    int width = 1280;                            ///< pixels, >= 1
    int height = 960;                            ///< pixels, >= 1
    RenderConfig render;                         ///< point size and shading
    double max_z_m = 0.0;  ///< if max_z_m > min_z_m, only points with min_z_m <= z <= max_z_m
    double min_z_m = 0.0;  ///< lower bound of that slab (e.g. to cut a ceiling off), metres
    /// Without a slab, a perspective view drops a ceiling (render/ceiling.hpp) if it finds one.
    bool auto_ceiling = true;
    /// The eye height for the ceiling test (the sensor's z); NaN = the points' mean z.
    double sensor_z_m = std::numeric_limits<double>::quiet_NaN();
    /// Look for the ceiling in these points instead of the drawn ones (e.g. the data behind a
    /// reconstruction, so both pictures cut at the same height); not owned, may be null.
    const PointCloud* ceiling_reference = nullptr;
    bool legend = true;  ///< a legend panel at the right edge (render_with_legend)
};

/// The mean height of the data set's sensors (NaN for none): the eye for ceiling_cut.
double mean_sensor_z(const Dataset& data);

/// What render_cloud did.
struct PictureInfo {
    CeilingCut ceiling;     ///< the ceiling test (found: it dropped the ceiling)
    LegendLayout legend;    ///< where the legend went (width 0 = none)
    std::size_t drawn = 0;  ///< points drawn (inside the slab)
};

/// Renders points (world frame) with their colours, or coloured by height if rgb is empty (the
/// ramp over the points drawn, with a colour bar), from auto_camera(view) of the points that
/// pass the z slab, with `legend` (for rgb empty: the colour bar's; else, if null, "colours from
/// the file") and a scale bar. A ceiling cut or slab is noted in the legend.
Image render_cloud(const PointCloud& points,
                   const std::vector<Rgb>& rgb,
                   const PictureOptions& options,
                   const Legend* legend = nullptr,
                   PictureInfo* info = nullptr);

/// Reads a PLY (io::read_ply_colored), renders it with render_cloud (its legend from the
/// comments reconstruct writes, legend_from_comments) and writes a PNG. `recolour` kHeight or
/// kPlain ignores the file's colours; kWord/kPaper keep them.
void render_ply_to_png(const std::string& ply_path,
                       const std::string& png_path,
                       const PictureOptions& options,
                       ColourScheme recolour = ColourScheme::kWord);

/// The legend as PLY header comments ("recur3d legend ..."), and back; nullopt if the comments
/// hold none.
std::vector<std::string> legend_comments(const Legend& legend);
std::optional<Legend> legend_from_comments(const std::vector<std::string>& comments);

/// Word ids with at least one instance, largest share of R̂ points first (word_shares: instances
/// × word size; ties: lower id first), at most `count` of them.
std::vector<std::uint32_t> most_used_words(const Alphabet& alphabet,
                                           const Model& model,
                                           std::size_t count);

/// Height of the label band under each gallery tile, pixels.
int gallery_label_band(int tile_px);

/// A grid of tiles, one per word of most_used_words, in reading order: each word's points in
/// its own frame in a tile_px square, seen from the same oblique viewpoint at the same scale (a
/// sphere of radius δ fills a tile), coloured as `scheme` colours that word in a reconstruction
/// (kWord: the palette for the 7 most used, grey for the rest; kPaper: the first yellow, the
/// others blue); under each, a label band: "word ID  SHARE %" and "N inst, P pts".
Image render_word_gallery(const io::ModelFile& model,
                          std::size_t count,
                          int tile_px,
                          ColourScheme scheme = ColourScheme::kWord);

}  // namespace recur3d::pipeline
