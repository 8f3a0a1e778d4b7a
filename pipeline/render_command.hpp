// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Pictures for readers: a rendered view of a (coloured) point cloud and a gallery of the most
// used words of a model, as PNG. Used by `recur3d render`, `recur3d gallery` and reproduce.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "io/model_file.hpp"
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
};

/// Renders points (world frame) with their colours, or coloured by height if rgb is empty, from
/// auto_camera(view) of the points that pass the z slab.
Image render_cloud(const PointCloud& points,
                   const std::vector<Rgb>& rgb,
                   const PictureOptions& options);

/// Reads a PLY (io::read_ply_colored), renders it with render_cloud and writes a PNG.
void render_ply_to_png(const std::string& ply_path,
                       const std::string& png_path,
                       const PictureOptions& options);

/// Word ids with at least one instance, most instances first (ties: lower id first), at most
/// `count` of them.
std::vector<std::uint32_t> most_used_words(const Model& model,
                                           std::size_t alphabet_size,
                                           std::size_t count);

/// A grid of tile_px × tile_px pictures, one per word of most_used_words, in reading order,
/// each word's points in its own frame seen from the same oblique viewpoint at the same scale
/// (a sphere of radius δ fills a tile); the first (most used) word yellow, the others blue. The
/// word id is drawn top-left and its instance count bottom-left in 3×5 digits.
Image render_word_gallery(const io::ModelFile& model, std::size_t count, int tile_px);

}  // namespace recur3d::pipeline
