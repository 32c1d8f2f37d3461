find_package(GTest REQUIRED)
include(GoogleTest)

# Shared test helpers (seeded random states, tolerances).
add_library(cadapt_test_support INTERFACE)
target_include_directories(cadapt_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

# Adding a test is one line: cadapt_test(<name>) builds tests/<name>.cpp.
function(cadapt_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cadapt cadapt_test_support GTest::gtest GTest::gtest_main
                        fmt::fmt yaml-cpp cadapt_warnings)
  target_compile_definitions(${name} PRIVATE
    CADAPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CADAPT_CLI="$<TARGET_FILE:cadapt_cli>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

cadapt_test(two_link_arm_test)
cadapt_test(trajectory_test)
cadapt_test(friction_test)
cadapt_test(sensors_test)
cadapt_test(plant_test)
cadapt_test(swapping_filter_test)
cadapt_test(controller_test)
cadapt_test(lyapunov_test)
cadapt_test(simulation_test)
cadapt_test(realtime_test)
cadapt_test(config_test)
cadapt_test(cli_test)
add_dependencies(cli_test cadapt_cli)
cadapt_test(bench_cli_test)
add_dependencies(bench_cli_test cadapt_cli)
cadapt_test(fuzz_corpus_test)
cadapt_test(baselines_test)
cadapt_test(lugre_test)
cadapt_test(compare_cli_test)
add_dependencies(compare_cli_test cadapt_cli)
