// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Finding a ceiling, so that perspective views of indoor scans show the room rather than its lid.
#pragma once

#include <optional>
#include <span>

#include "stages/types.hpp"

namespace recur3d {

/// What ceiling_cut found.
struct CeilingCut {
    bool found = false;      ///< a ceiling: the numbers below passed the thresholds
    double cut_z_m = 0.0;    ///< draw only points with z <= this
    double layer_z_m = 0.0;  ///< height of the ceiling layer (its densest z bin)
    double share = 0.0;      ///< share of the points in the layer, (0, 1]
    double coverage = 0.0;   ///< share of the footprint's xy cells the layer covers, (0, 1]
};

/// A ceiling: a dense horizontal layer in the top 15 % of the z range (1st–99.5th percentile;
/// the densest 1 % bin there, ± 2 bins) that lies above `eye_z_m` (the sensor's height if
/// known, else pass the points' mean z), holds a share s >= 2 % of the points and covers a
/// share c >= 30 % of the xy cells the whole cloud covers (a 48 × 48 grid over its 1st–99th
/// percentile box), with s·c >= 0.03 (a room seen through a door spreads the footprint, but then
/// its ceiling holds a third of the points). If found, draw below cut_z_m (the layer's lower edge
/// less one bin). Outdoor scans have trees, poles and roofs at the top of the range, but none of
/// them covers the footprint. Needs at least 200 points and a z range over 0.5 m (else nothing is
/// measured).
CeilingCut ceiling_cut(std::span<const Point3f> points, double eye_z_m);

/// The mean z of the points (0 for none).
double mean_z(std::span<const Point3f> points);

}  // namespace recur3d
