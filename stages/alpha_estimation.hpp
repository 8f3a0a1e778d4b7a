// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>

#include "stages/types.hpp"

namespace recur3d {

/// Angular resolution estimated from the data, seen from the scan's sensor origin.
struct AlphaEstimate {
    double alpha_h_rad = 0.0;  ///< median step between neighbours along azimuth, radians
    double alpha_v_rad = 0.0;  ///< median step between neighbours along elevation, radians
    std::size_t samples = 0;   ///< points whose neighbourhoods were used
    bool valid = false;        ///< false if the scan had too few points to tell
};

/// Estimates (α_h, α_v) as the median angle between neighbouring points seen from the sensor,
/// split by whether the step runs along azimuth or elevation. Deterministic: uses an evenly
/// strided sample of at most max_samples points.
AlphaEstimate estimate_alpha(const Scan& scan, std::size_t max_samples = 20000);

}  // namespace recur3d
