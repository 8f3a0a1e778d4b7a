# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# The ray-casting simulator: test and demo data, not part of the method.
file(GLOB RECUR3D_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(recur3d_sim STATIC ${RECUR3D_SIM_SOURCES})
target_link_libraries(recur3d_sim PUBLIC recur3d_stages Eigen3::Eigen TBB::tbb)
recur3d_set_target_properties(recur3d_sim)
