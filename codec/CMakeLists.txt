# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Entropy coding and quantisation of the compact file: pure functions, no I/O.
file(GLOB RECUR3D_CODEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(recur3d_codec STATIC ${RECUR3D_CODEC_SOURCES})
target_link_libraries(recur3d_codec PUBLIC recur3d_stages Eigen3::Eigen TBB::tbb)
recur3d_set_target_properties(recur3d_codec)
