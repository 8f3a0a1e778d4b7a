// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/input_config.hpp"

#include <cmath>
#include <string>

namespace recur3d::io {

void InputConfig::validate() const {
    // Finite first: `x < 0` lets NaN and +inf through.
    const std::pair<const char*, double> numbers[] = {{"unit_scale", unit_scale},
                                                      {"min_range_m", min_range_m},
                                                      {"max_range_m", max_range_m},
                                                      {"alpha_h_deg", alpha_h_deg},
                                                      {"alpha_v_deg", alpha_v_deg}};
    for (const auto& [key, value] : numbers)
        if (!std::isfinite(value))
            throw std::invalid_argument(std::string(key) + " must be a finite number");
    if (unit_scale < 0.0) throw std::invalid_argument("unit_scale must be >= 0");
    if (min_range_m < 0.0) throw std::invalid_argument("min_range_m must be >= 0");
    if (max_range_m < 0.0) throw std::invalid_argument("max_range_m must be >= 0");
    if (max_range_m > 0.0 && max_range_m <= min_range_m)
        throw std::invalid_argument("max_range_m must exceed min_range_m");
    if (alpha_h_deg < 0.0 || alpha_v_deg < 0.0 || alpha_h_deg > 180.0 || alpha_v_deg > 180.0)
        throw std::invalid_argument("alpha_h_deg and alpha_v_deg must be in [0, 180]");
}

}  // namespace recur3d::io
