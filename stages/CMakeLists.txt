# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
file(GLOB RECUR3D_STAGES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(recur3d_stages STATIC ${RECUR3D_STAGES_SOURCES})
target_link_libraries(recur3d_stages PUBLIC Eigen3::Eigen TBB::tbb nanoflann::nanoflann)
target_link_libraries(recur3d_stages PRIVATE ZLIB::ZLIB)
recur3d_set_target_properties(recur3d_stages)
