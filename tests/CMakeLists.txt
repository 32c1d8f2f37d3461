find_package(GTest REQUIRED)
include(GoogleTest)

# Shared test helpers (seeded random states, tolerances).
add_library(cadapt_test_support INTERFACE)
target_include_directories(cadapt_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

# Adding a test is one line in its folder's CMakeLists.txt: cadapt_test(<name> [CLI]) builds
# <name>.cpp of that folder; CLI: the test runs the command line (built first).
function(cadapt_test name)
  cmake_parse_arguments(ARG "CLI" "" "" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cadapt cadapt_test_support GTest::gtest GTest::gtest_main
                        fmt::fmt yaml-cpp cadapt_warnings)
  target_compile_definitions(${name} PRIVATE CADAPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(CADAPT_SANITIZE)  # the sanitizers own malloc: tests/alloc_counter.hpp stands down
    target_compile_definitions(${name} PRIVATE CADAPT_SANITIZED=1)
  endif()
  if(ARG_CLI)
    # Only these see the build folder's path (so the other tests compile alike in any build
    # folder, and ccache shares them between .ci/run's stages).
    target_compile_definitions(${name} PRIVATE CADAPT_CLI="$<TARGET_FILE:cadapt_cli>")
    add_dependencies(${name} cadapt_cli)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# Tests mirror the library's folders (src/<layer>/ ↔ tests/<layer>/); tests/cli/ runs the
# command line.
foreach(layer model control safety sim io rt config experiment ident cli)
  add_subdirectory(${layer})
endforeach()

# The Python module (pytest).
if(CADAPT_HAS_PYTHON)
  add_subdirectory(python)
endif()

# report.html in a real browser (headless Chromium; tests/browser/report_browser_test.py): in
# the main build only — the sanitized and the stub builds write the same pages, and a browser
# run is the slowest test per page (about 20 s on a loaded 2-core machine). Skipped (exit 77)
# without chromium; .ci/run installs it (scripts/install-deps.sh).
if(NOT CADAPT_SANITIZE AND CADAPT_WITH_MUJOCO)
  find_program(CADAPT_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(CADAPT_PYTHON3)
    add_test(NAME report_browser
             COMMAND ${CADAPT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_browser_test.py
                     $<TARGET_FILE:cadapt_cli> ${PROJECT_SOURCE_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/browser)
    set_tests_properties(report_browser PROPERTIES TIMEOUT 1500 SKIP_RETURN_CODE 77)
  endif()
endif()
