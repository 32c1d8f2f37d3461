# Tests of the command line (apps/cadapt/): one line per test (tests/CMakeLists.txt defines cadapt_test).
cadapt_test(cli_test CLI)
cadapt_test(cli_input_test CLI)
cadapt_test(cli_output_test CLI)
cadapt_test(bench_cli_test CLI)
cadapt_test(compare_cli_test CLI)
cadapt_test(sweep_cli_test CLI)
cadapt_test(joints_cli_test CLI)
cadapt_test(cli_results_test CLI)
# The progress lines of long commands, on a fake clock (the command line's own source file).
cadapt_test(progress_test)
target_sources(progress_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/cadapt/progress.cpp)
target_include_directories(progress_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/cadapt)
