// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

namespace recur3d {

/// The splitmix64 finaliser: a cheap, well-mixed 64-bit hash of a key, for the open-addressing
/// tables of the voxel grid (voxel_reconstruction) and of the σ-band index (sigma_bands).
inline std::uint64_t mix64(std::uint64_t x) {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

}  // namespace recur3d
