# Tests of the configuration (src/config/): one line per test (tests/CMakeLists.txt defines cadapt_test).
cadapt_test(config_test)
cadapt_test(fuzz_corpus_test)
cadapt_test(robot_test)
cadapt_test(choices_test)
cadapt_test(urdf_robot_test)
cadapt_test(random_arm_test)  # tools/random_arm.hpp
target_include_directories(random_arm_test PRIVATE ${PROJECT_SOURCE_DIR}/tools)
