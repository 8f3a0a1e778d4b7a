# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# The page template of `recur3d view` (web/README.md): web/build.mjs bundles three.js (from
# web/node_modules, installed from package-lock.json by `npm ci`, which scripts/setup.sh runs)
# with src/viewer.js into viewer_template.html, and embed.cmake turns that into a C++ source of
# recur3d_web, so the binary carries the template. Rebuilt when a file of web/src changes.
# Without node or web/node_modules the template is empty and `recur3d view` says how to build it.
find_program(RECUR3D_NODE NAMES node nodejs)
set(template_html ${CMAKE_CURRENT_BINARY_DIR}/viewer_template.html)
set(template_cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_template.cpp)
set(node_modules ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)
if(RECUR3D_NODE AND EXISTS ${node_modules}/three/package.json
        AND EXISTS ${node_modules}/esbuild/package.json)
    file(GLOB web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
    add_custom_command(OUTPUT ${template_html}
        COMMAND ${RECUR3D_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs --out ${template_html}
        WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
        DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${web_sources}
            ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
        COMMENT "Building the page template of recur3d view (web/build.mjs)"
        VERBATIM)
    set(template_input ${template_html})
    set(RECUR3D_VIEWER_TEMPLATE ON PARENT_SCOPE)
else()
    message(WARNING "recur3d view: node or web/node_modules not found, so the page template "
        "is not built and `recur3d view` will refuse to run. Install Node.js, run "
        "`npm ci --prefix web` (scripts/setup.sh does both) and configure again.")
    set(template_input "")
    set(RECUR3D_VIEWER_TEMPLATE OFF PARENT_SCOPE)
endif()
add_custom_command(OUTPUT ${template_cpp}
    COMMAND ${CMAKE_COMMAND} -DIN=${template_input} -DOUT=${template_cpp}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
    DEPENDS ${template_input} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
    COMMENT "Embedding the page template of recur3d view"
    VERBATIM)
add_library(recur3d_web STATIC ${template_cpp})
recur3d_set_target_properties(recur3d_web)

# The browser test (web/test/view_test.mjs): playwright-core from web/node_modules driving
# Debian's chromium; it skips (exit 77) where chromium or playwright-core is absent.
if(BUILD_TESTING)
    if(RECUR3D_NODE)
        add_test(NAME view_browser_test
            COMMAND ${RECUR3D_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/test/view_test.mjs
                --recur3d $<TARGET_FILE:recur3d>
                --work ${PROJECT_BINARY_DIR}/test-work/view
                --artifacts ${PROJECT_BINARY_DIR}/test-artifacts)
    else()
        add_test(NAME view_browser_test
            COMMAND sh -c "echo 'SKIPPED: node not found; the browser tests of recur3d view need Node.js (scripts/setup.sh installs it)'; exit 77")
    endif()
    set_tests_properties(view_browser_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
