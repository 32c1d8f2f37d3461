# Tests of offline identification (src/ident/): one line per test (tests/CMakeLists.txt defines
# cadapt_test).
cadapt_test(log_data_test)
cadapt_test(identify_test)
cadapt_test(excite_test)
cadapt_test(feasible_test)
cadapt_test(identify_cli_test CLI)
cadapt_test(stop_request_test)
