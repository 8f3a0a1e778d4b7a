# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
file(GLOB RECUR3D_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(recur3d_io STATIC ${RECUR3D_IO_SOURCES})
target_link_libraries(recur3d_io
    PUBLIC recur3d_codec recur3d_stages
    PRIVATE hdf5::hdf5 liblzf::liblzf ZLIB::ZLIB yaml-cpp spdlog::spdlog)
recur3d_set_target_properties(recur3d_io)
