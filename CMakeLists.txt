# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(recur3d VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 test-compiles a C file

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RECUR3D_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/bench" OFF)
option(RECUR3D_WERROR "Treat warnings as errors (CI)" OFF)
option(RECUR3D_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; implies ASan+UBSan)" OFF)
option(RECUR3D_MPI "Build with Open MPI: mpirun -np N recur3d compress/learn across processes" OFF)
set(RECUR3D_SANITIZE "" CACHE STRING
    "Sanitizers for every target, e.g. address,undefined or thread (a separate build dir)")

include(CTest)

find_package(TBB REQUIRED)                   # TBB::tbb
find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # Eigen3::Eigen
find_package(nanoflann REQUIRED)             # nanoflann::nanoflann
find_package(HDF5 REQUIRED COMPONENTS C)     # hdf5::hdf5 (CMake's FindHDF5)
find_package(spdlog REQUIRED)                # spdlog::spdlog
find_package(CLI11 REQUIRED)                 # CLI11::CLI11
find_package(yaml-cpp REQUIRED)              # plain `yaml-cpp` target in 0.7
find_package(liblzf REQUIRED)                # liblzf::liblzf
find_package(ZLIB REQUIRED)                  # ZLIB::ZLIB
if(RECUR3D_MPI)
    find_package(MPI REQUIRED COMPONENTS C)  # MPI::MPI_C, MPIEXEC_EXECUTABLE (Debian: Open MPI)
endif()

# Sanitizers (after find_package, whose test compiles must not see them). UBSan stops at the
# first report, so undefined behaviour fails a test instead of printing a line.
if(RECUR3D_FUZZ AND NOT RECUR3D_SANITIZE)
    set(RECUR3D_SANITIZE "address,undefined")
endif()
if(RECUR3D_SANITIZE)
    add_compile_options(-fsanitize=${RECUR3D_SANITIZE} -fno-omit-frame-pointer -g)
    add_link_options(-fsanitize=${RECUR3D_SANITIZE})
    if(RECUR3D_SANITIZE MATCHES "undefined")
        add_compile_options(-fno-sanitize-recover=undefined)
    endif()
endif()
if(RECUR3D_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
        message(FATAL_ERROR "RECUR3D_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
    endif()
    # Coverage instrumentation everywhere; only the fuzz targets link libFuzzer's main.
    add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# One place for the warning flags of our own targets.
function(recur3d_set_target_properties target)
    target_compile_features(${target} PUBLIC cxx_std_20)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wconversion -Wshadow)
    if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
        # GCC's -Wconversion leaves signedness alone in C++, clang's includes -Wsign-conversion:
        # the sanitizer builds (clang) keep the warning set the Release build (GCC) enforces.
        target_compile_options(${target} PRIVATE -Wno-sign-conversion)
    endif()
    # No fused multiply-add contraction: decoded points must be the same bits on every machine
    # (x86-64 without -march has no FMA, so this changes nothing there).
    target_compile_options(${target} PRIVATE -ffp-contract=off)
    if(RECUR3D_WERROR)
        target_compile_options(${target} PRIVATE -Werror)
    endif()
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
    # One version for every library that writes it into a file (HDF5 created_by, .r3d writer).
    target_compile_definitions(${target} PRIVATE RECUR3D_VERSION_STRING="${PROJECT_VERSION}")
endfunction()

add_subdirectory(stages)
add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(codec)
add_subdirectory(io)
add_subdirectory(web)
add_subdirectory(pipeline)

if(BUILD_TESTING)
    add_subdirectory(tests)
endif()
