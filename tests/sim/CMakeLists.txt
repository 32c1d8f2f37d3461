# Tests of plants and the closed loop (src/sim/): one line per test (tests/CMakeLists.txt defines cadapt_test).
cadapt_test(lugre_test)
cadapt_test(plant_test)
cadapt_test(excitation_report_test)
cadapt_test(simulation_test)
cadapt_test(mujoco_test CLI)
if(CADAPT_HAS_MUJOCO)  # the frame-convention test reads MuJoCo's kinematics directly
  target_link_libraries(mujoco_test PRIVATE mujoco::mujoco)
  target_compile_definitions(mujoco_test PRIVATE CADAPT_TEST_HAS_MUJOCO=1)
endif()
cadapt_test(realtime_test)
cadapt_test(mujoco_chain_test)
