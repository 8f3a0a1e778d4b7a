# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# libFuzzer targets (RECUR3D_FUZZ=ON, clang): every tests/fuzz/<name>_fuzz.cpp is an executable
# <name>_fuzz with its seed corpus in tests/data/fuzz_corpus/<name>/. scripts/fuzz.sh runs them; ctest replays
# each target's seeds (and the crashes found so far, kept there) under ASan and UBSan.
file(GLOB RECUR3D_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(source ${RECUR3D_FUZZ_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    string(REGEX REPLACE "_fuzz$" "" corpus ${name})
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE recur3d_pipeline)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    recur3d_set_target_properties(${name})
    add_test(NAME ${name}_corpus
             COMMAND ${name} -runs=0 -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10
                     ${PROJECT_SOURCE_DIR}/tests/data/fuzz_corpus/${corpus})
    set_tests_properties(${name}_corpus PROPERTIES TIMEOUT 300)
endforeach()
# The two targets that use a library directly: HDF5 to build files, zlib to fix CRCs.
target_link_libraries(h5_struct_fuzz PRIVATE hdf5::hdf5)
target_link_libraries(r3d_fuzz PRIVATE ZLIB::ZLIB)
