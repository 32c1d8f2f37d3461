# Tests of a configuration run into a results folder and of compare (src/experiment/): one line
# per test (tests/CMakeLists.txt defines cadapt_test).
cadapt_test(run_folder_test)
cadapt_test(compare_test)
cadapt_test(urdf_run_test)
cadapt_test(excitation_test)
