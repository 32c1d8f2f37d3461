# Tests of a configuration run into a results folder and of compare (src/experiment/): one line
# per test (tests/CMakeLists.txt defines cadapt_test).
cadapt_test(run_folder_test)
cadapt_test(compare_test)
cadapt_test(urdf_run_test)
cadapt_test(excitation_test)
cadapt_test(random_arm_run_test)  # tools/random_arm.hpp; a few seeded 20 s runs (docs/arms.md)
target_include_directories(random_arm_run_test PRIVATE ${PROJECT_SOURCE_DIR}/tools)
cadapt_test(sweep_test)
