# Plants, fault injection, the closed loop and its monitors (docs/theory.md §6.2, §8); MuJoCo as
# a second plant when it is found, otherwise a stub that says so.
if(CADAPT_HAS_MUJOCO)
  set(_mujoco_sources mujoco_plant.cpp)
  set(_mujoco_deps mujoco::mujoco)
else()
  set(_mujoco_sources mujoco_plant_stub.cpp)
  set(_mujoco_deps "")
endif()
cadapt_library(sim plant.cpp faults.cpp closed_loop.cpp excitation_report.cpp log_sink.cpp run_metrics.cpp mjcf.cpp
               ${_mujoco_sources}
               DEPS cadapt_control cadapt_safety PRIVATE_DEPS cadapt_input fmt::fmt ${_mujoco_deps})
