# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# The point-cloud renderer behind `render`, `gallery` and the reproduce pictures.
file(GLOB RECUR3D_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(recur3d_render STATIC ${RECUR3D_RENDER_SOURCES})
target_link_libraries(recur3d_render PUBLIC recur3d_stages Eigen3::Eigen)
recur3d_set_target_properties(recur3d_render)
