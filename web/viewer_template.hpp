// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The page template of `recur3d view`, built from web/ by web/build.mjs (three.js bundled with
// web/src/viewer.js) and embedded into the binary by web/embed.cmake, so the binary needs no
// file next to it. Empty if the build machine had no node or no web/node_modules.
#pragma once

#include <string_view>

namespace recur3d::web {

/// The template's HTML; empty when it was not built (see web/README.md).
std::string_view viewer_template();

}  // namespace recur3d::web
