# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/<folder>/<unit>_test.cpp is its own executable (small_gicp's layout).
file(GLOB_RECURSE RECUR3D_TEST_SOURCES CONFIGURE_DEPENDS
    ${CMAKE_CURRENT_SOURCE_DIR}/stages/*_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/sim/*_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/codec/*_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/render/*_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/io/*_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*_test.cpp)
foreach(source ${RECUR3D_TEST_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE recur3d_pipeline GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
        RECUR3D_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        RECUR3D_BINARY="$<TARGET_FILE:recur3d>")
    if(RECUR3D_MPI)
        target_compile_definitions(${name} PRIVATE RECUR3D_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    endif()
    recur3d_set_target_properties(${name})
    add_dependencies(${name} recur3d)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()
# The hostile-input tests write malformed HDF5 files with the C API.
target_link_libraries(hostile_input_test PRIVATE hdf5::hdf5)

if(RECUR3D_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
    file(GLOB RECUR3D_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
    foreach(source ${RECUR3D_BENCH_SOURCES})
        get_filename_component(name ${source} NAME_WE)
        add_executable(${name} ${source})
        target_link_libraries(${name} PRIVATE recur3d_pipeline benchmark::benchmark)
        target_compile_definitions(${name} PRIVATE RECUR3D_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
        recur3d_set_target_properties(${name})
    endforeach()
endif()

if(RECUR3D_FUZZ)
    add_subdirectory(fuzz)
endif()
