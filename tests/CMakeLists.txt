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
  if(CADAPT_SANITIZE)  # the sanitizers own malloc: tests/alloc_counter.hpp stands down
    target_compile_definitions(${name} PRIVATE CADAPT_SANITIZED=1)
  endif()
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
cadapt_test(safety_test)
cadapt_test(mujoco_test)
add_dependencies(mujoco_test cadapt_cli)
if(CADAPT_HAS_MUJOCO)  # the frame-convention test reads MuJoCo's kinematics directly
  target_link_libraries(mujoco_test PRIVATE mujoco::mujoco)
  target_compile_definitions(mujoco_test PRIVATE CADAPT_TEST_HAS_MUJOCO=1)
endif()
cadapt_test(udp_protocol_test)
cadapt_test(realtime_loop_test)
cadapt_test(comedi_test)
cadapt_test(hil_test)
add_dependencies(hil_test cadapt_cli)
cadapt_test(hardware_run_test)
cadapt_test(baselines_test)
cadapt_test(lugre_test)
cadapt_test(compare_cli_test)
add_dependencies(compare_cli_test cadapt_cli)
