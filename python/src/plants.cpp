// The simulated arm: the Plant interface, the analytic RK4 plant and MuJoCo; the friction of
// either as a FrictionModel or by its `plant.friction.model` name.

#include <fmt/format.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/sim/mujoco_plant.hpp"
#include "cadapt/sim/plant.hpp"

namespace cadapt::python {
namespace {

// A plant's friction argument: a FrictionModel, None (frictionless), or a plant.friction.model
// name built from the built-in configuration's coefficients (the twin's: n must be 2).
std::shared_ptr<const FrictionModel> friction_arg(const py::object& friction, int n) {
  if (friction.is_none()) return std::make_shared<NoFriction>(n);
  if (!py::isinstance<py::str>(friction)) {
    auto f = py::cast<std::shared_ptr<FrictionModel>>(friction);
    if (f->num_joints() != n) {
      throw py::value_error(
          fmt::format("friction: expected a model of {} joints, got {}", n, f->num_joints()));
    }
    return f;
  }
  const std::string name = py::cast<std::string>(friction);
  for (const ConfigKey& k : config_keys()) {
    if (k.path != "plant.friction.model") continue;
    const std::string bar = " " + k.choices + " ";
    if (name.empty() || name.find_first_of(" |") != std::string::npos ||
        bar.find(" " + name + " ") == std::string::npos) {
      throw py::value_error(fmt::format("friction: expected one of {} or a FrictionModel, got '{}'",
                                        k.choices, name));
    }
  }
  std::shared_ptr<const FrictionModel> f =
      build_scenario(load_config("", {"plant.friction.model=" + name})).friction;
  if (f->num_joints() != n) {
    throw py::value_error(fmt::format(
        "friction: '{}' by name has the built-in configuration's coefficients, for {} joints; "
        "the plant has {}: pass a model (cadapt.make_friction(name, config))",
        name, f->num_joints(), n));
  }
  return f;
}

MujocoIntegrator integrator_arg(const std::string& name) {
  if (name == "rk4") return MujocoIntegrator::kRK4;
  if (name == "euler") return MujocoIntegrator::kEuler;
  if (name == "implicit") return MujocoIntegrator::kImplicit;
  throw py::value_error(
      fmt::format("integrator: expected one of rk4 | euler | implicit, got '{}'", name));
}

std::shared_ptr<MujocoPlant> make_mujoco(py::object mjcf, py::object file, py::object friction,
                                         py::object limits, const std::string& integrator) {
  if (!mjcf.is_none() && !file.is_none()) {
    throw py::value_error("mjcf, file: expected one of them, got both");
  }
  Vec tau_max;
  std::string xml;
  if (mjcf.is_none() && file.is_none()) {  // the twin, as plant.backend: mujoco builds it
    const Config c = load_config("", {});
    xml = make_robot(c).mjcf;
    tau_max = c.robot.torque_limits;
  } else if (!mjcf.is_none()) {
    xml = py::cast<std::string>(mjcf);
  }
  if (!limits.is_none()) tau_max = to_vec(limits, "torque_limits", -1);
  if (tau_max.size() == 0) {
    throw py::value_error("torque_limits: expected an array of shape (n,), one per joint");
  }
  const int n = static_cast<int>(tau_max.size());
  auto f = friction_arg(friction, n);
  std::shared_ptr<MujocoPlant> p;
  if (file.is_none()) {
    p = std::make_shared<MujocoPlant>(xml, f, tau_max,
                                      mjcf.is_none() ? "the generated two-link model" : "mjcf");
  } else {
    p = MujocoPlant::from_file(py::cast<std::string>(py::str(file)), f, tau_max);
  }
  p->set_integrator(integrator_arg(integrator));
  return p;
}

}  // namespace

void bind_plants(py::module_& m) {
  py::class_<Plant, std::shared_ptr<Plant>>(
      m, "Plant",
      "A simulated arm: torque in, true state out. reset(q0, dq0, t0=0), then\n"
      "step(tau, dt, substeps) with tau held over dt (zero-order hold).")
      .def(
          "reset",
          [](Plant& p, py::object q0, py::object dq0, double t0) {
            const int n = p.num_joints();
            p.reset(view(vector_arg(q0, "q0", n)), view(vector_arg(dq0, "dq0", n)), t0);
          },
          py::arg("q0"), py::arg("dq0"), py::arg("t0") = 0.0,
          "Sets the state q0, dq0 (n,) [rad, rad/s] at time t0 [s].")
      .def(
          "step",
          [](Plant& p, py::object tau, double dt, int substeps) {
            if (!(dt > 0.0) || !std::isfinite(dt)) {
              throw py::value_error(
                  fmt::format("dt: expected a finite number > 0 [s], got {}", dt));
            }
            if (substeps < 1) {
              throw py::value_error(fmt::format("substeps: expected >= 1, got {}", substeps));
            }
            p.step(view(vector_arg(tau, "tau", p.num_joints())), dt, substeps);
          },
          py::arg("tau"), py::arg("dt"), py::arg("substeps") = 1,
          "Applies tau (n,) [N m] (clipped to the limits) for dt [s] in substeps physics steps.")
      .def_property_readonly(
          "q", [](const Plant& p) { return to_numpy(p.q()); }, "Joint positions (n,) [rad].")
      .def_property_readonly(
          "dq", [](const Plant& p) { return to_numpy(p.dq()); }, "Joint velocities (n,) [rad/s].")
      .def_property_readonly("time", &Plant::time, "Current time [s].")
      .def_property_readonly(
          "applied_torque", [](const Plant& p) { return to_numpy(p.applied_torque()); },
          "Torque of the last step after clipping (n,) [N m].")
      .def_property_readonly(
          "torque_limits", [](const Plant& p) { return to_numpy(p.torque_limits()); },
          "Actuator limits (n,) [N m].")
      .def_property_readonly("num_joints", &Plant::num_joints, "n.")
      .def_property_readonly("name", &Plant::name, "Backend: 'analytic' or 'mujoco'.");
  py::class_<SimulatedPlant, Plant, std::shared_ptr<SimulatedPlant>>(
      m, "SimulatedPlant",
      "M q'' + C q' + g + f(q', t) = sat(tau), integrated by fixed-step RK4 (the analytic plant).")
      .def(py::init([](std::shared_ptr<RobotModel> model, py::object friction, py::object limits) {
             const int n = model->num_joints();
             return std::make_shared<SimulatedPlant>(model, friction_arg(friction, n),
                                                     to_vec(limits, "torque_limits", n));
           }),
           py::arg("model"), py::arg("friction"), py::arg("torque_limits"),
           "model: the true arm; friction: a FrictionModel, a plant.friction.model name ('paper',\n"
           "'stribeck', 'lugre', 'sigmoid', 'none': the twin's coefficients) or None\n"
           "(frictionless); torque_limits (n,) [N m], each finite and > 0: the actuators clip\n"
           "the command to +/- the limit (ValueError otherwise).");
  py::class_<MujocoPlant, Plant, std::shared_ptr<MujocoPlant>>(
      m, "MujocoPlant",
      "The arm simulated by MuJoCo (docs/mujoco.md), friction applied as a joint force.\n\n"
      "mjcf: MJCF text, or file: an MJCF file (n hinge or slide joints); neither: the twin's\n"
      "generated model, as plant.backend: mujoco builds it. friction: as SimulatedPlant's.\n"
      "torque_limits (n,) [N m] (the twin's by default); integrator: rk4 | euler | implicit.\n"
      "Raises RuntimeError if this build of cadapt has no MuJoCo (cadapt.mujoco_available()).")
      .def(py::init(&make_mujoco), py::arg("mjcf") = py::none(), py::kw_only(),
           py::arg("file") = py::none(), py::arg("friction") = py::none(),
           py::arg("torque_limits") = py::none(), py::arg("integrator") = "rk4")
      .def(
          "dynamics",
          [](MujocoPlant& p, py::object q, py::object dq) {
            const int n = p.num_joints();
            Mat M(n, n);
            Vec bias(n);
            p.dynamics(view(vector_arg(q, "q", n)), view(vector_arg(dq, "dq", n)), M, bias);
            return py::make_tuple(to_numpy(M), to_numpy(bias));
          },
          py::arg("q"), py::arg("dq"),
          "(M (n, n) [kg m^2], bias = C(q, dq) dq + g(q) (n,) [N m]) from MuJoCo at (q, dq);\n"
          "the plant's state is left unchanged.");
  m.def("mujoco_available", &mujoco_available, "Whether this build of cadapt has MuJoCo.");
}

}  // namespace cadapt::python
