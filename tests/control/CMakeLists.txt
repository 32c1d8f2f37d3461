# Tests of the control layer (src/control/): one line per test (tests/CMakeLists.txt defines cadapt_test).
cadapt_test(trajectory_test)
cadapt_test(sensors_test)
cadapt_test(swapping_filter_test)
cadapt_test(controller_test)
cadapt_test(dead_zone_test)
cadapt_test(lyapunov_test)
cadapt_test(baselines_test)
cadapt_test(adaptation_laws_test)
