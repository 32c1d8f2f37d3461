#pragma once
// The parts of the module, one function per file (module.cpp calls them in order).

#include <pybind11/pybind11.h>

namespace cadapt::python {

void bind_models(pybind11::module_& m);  // models.cpp: RobotModel, TwoLinkArm, UrdfArm, friction
void bind_friction_models(pybind11::module_& m);  // friction.cpp: Stribeck, LuGre, sigmoid
void bind_control(pybind11::module_& m);          // control.cpp: trajectories, sensors, controllers
void bind_plants(pybind11::module_& m);           // plants.cpp: the simulated plant
void bind_runs(pybind11::module_& m);    // runs.cpp: configurations, scenarios, simulate, compare
void bind_ident(pybind11::module_& m);   // ident.cpp: identify
void bind_excite(pybind11::module_& m);  // excite.cpp: excite
void bind_sweep(pybind11::module_& m);   // sweep.cpp: sweep

}  // namespace cadapt::python
