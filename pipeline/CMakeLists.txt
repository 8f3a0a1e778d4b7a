# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
file(GLOB RECUR3D_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM RECUR3D_PIPELINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(recur3d_pipeline STATIC ${RECUR3D_PIPELINE_SOURCES})
target_link_libraries(recur3d_pipeline
    PUBLIC recur3d_io recur3d_web recur3d_codec recur3d_sim recur3d_render recur3d_stages spdlog::spdlog CLI11::CLI11
    PRIVATE yaml-cpp ZLIB::ZLIB)
target_compile_definitions(recur3d_pipeline PRIVATE RECUR3D_BUILT_FROM="${PROJECT_SOURCE_DIR}")
recur3d_set_target_properties(recur3d_pipeline)
if(RECUR3D_MPI)
    # Only pipeline/mpi.cpp includes mpi.h; the rest sees pipeline/mpi.hpp.
    target_link_libraries(recur3d_pipeline PRIVATE MPI::MPI_C)
    target_compile_definitions(recur3d_pipeline PRIVATE RECUR3D_MPI=1)
endif()

add_executable(recur3d main.cpp)
target_link_libraries(recur3d PRIVATE recur3d_pipeline CLI11::CLI11 spdlog::spdlog TBB::tbb)
recur3d_set_target_properties(recur3d)
set_target_properties(recur3d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
