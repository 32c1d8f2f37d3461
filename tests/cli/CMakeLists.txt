# Tests of the command line (apps/cadapt/): one line per test (tests/CMakeLists.txt defines cadapt_test).
cadapt_test(cli_test CLI)
cadapt_test(cli_input_test CLI)
cadapt_test(cli_output_test CLI)
cadapt_test(bench_cli_test CLI)
cadapt_test(compare_cli_test CLI)
cadapt_test(sweep_cli_test CLI)
cadapt_test(joints_cli_test CLI)
cadapt_test(cli_results_test CLI)
