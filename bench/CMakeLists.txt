# Google-Benchmark suite: `cadapt_bench` (Release build; medians of repetitions).
# `cadapt_bench --smoke` runs every benchmark once, briefly, and fails on a harness error.
add_executable(cadapt_bench cadapt_bench.cpp)
target_link_libraries(cadapt_bench PRIVATE cadapt benchmark::benchmark cadapt_warnings)
if(CADAPT_BUILD_TESTS)
  add_test(NAME bench_smoke COMMAND cadapt_bench --smoke --benchmark_min_time=0.001)
  set_tests_properties(bench_smoke PROPERTIES TIMEOUT 300)
endif()
