// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/cell_key.hpp"

#include <sstream>
#include <stdexcept>

namespace recur3d::detail {

void throw_cell_out_of_range(
    std::int64_t x, std::int64_t y, std::int64_t z, const Point3f* p, double cell_m) {
    const int axis = !cell_fits(x) ? 0 : !cell_fits(y) ? 1 : 2;
    const std::int64_t c = axis == 0 ? x : axis == 1 ? y : z;
    std::ostringstream s;
    s << "cell key: "
      << "xyz"[axis] << " = ";
    if (p != nullptr)
        s << (*p)[axis] << " m";  // the cell coordinate may be clamped (floor_to_cell)
    else
        s << c;
    s << " is outside the " << kCellAxisBits << "-bit cell range [" << kCellCoordMin << ", "
      << kCellCoordMax << "]";
    if (p != nullptr)
        s << " of " << cell_m << " m cells, i.e. [" << static_cast<double>(kCellCoordMin) * cell_m
          << ", " << static_cast<double>(kCellCoordMax + 1) * cell_m << ") m";
    throw std::out_of_range(s.str());
}

}  // namespace recur3d::detail
