// Robot models (the two-link twin, serial arms from URDF) and the friction truth models.

#include <fmt/format.h>
#include <pybind11/stl.h>

#include <memory>

#include "arrays.hpp"
#include "bindings.hpp"
#include "cadapt/io/input_file.hpp"
#include "cadapt/model/chain_arm.hpp"
#include "cadapt/model/friction.hpp"
#include "cadapt/model/two_link_arm.hpp"
#include "cadapt/model/urdf.hpp"

namespace cadapt::python {
namespace {

using ModelPtr = std::shared_ptr<RobotModel>;

ModelPtr unconst(std::shared_ptr<const RobotModel> p) {
  return std::const_pointer_cast<RobotModel>(p);
}

// TwoLinkArm(**params): each keyword a field of TwoLinkParameters, checked.
std::shared_ptr<TwoLinkArm> make_two_link(const py::kwargs& kwargs) {
  TwoLinkParameters p;
  struct Field {
    const char* name;
    double* value;
    bool positive;  // > 0 (else >= 0); gravity: any finite value
  };
  const Field fields[] = {
      {"l1", &p.l1, true},    {"l2", &p.l2, true},  {"lc1", &p.lc1, false},
      {"lc2", &p.lc2, false}, {"m1", &p.m1, true},  {"m2", &p.m2, true},
      {"I1", &p.I1, false},   {"I2", &p.I2, false}, {"gravity", &p.gravity, false}};
  for (const auto& [key, value] : kwargs) {
    const std::string k = py::str(key);
    const Field* f = nullptr;
    for (const Field& c : fields) {
      if (k == c.name) f = &c;
    }
    if (!f) {
      throw py::type_error(fmt::format(
          "TwoLinkArm: unknown parameter '{}' (expected l1, l2, lc1, lc2, m1, m2, I1, I2, gravity)",
          k));
    }
    double x = 0.0;
    try {
      x = value.cast<double>();
    } catch (const py::cast_error&) {
      throw py::value_error(fmt::format("{}: expected a number", k));
    }
    finite(x, f->name);
    const bool is_gravity = f->value == &p.gravity;
    if (!is_gravity && (f->positive ? !(x > 0.0) : !(x >= 0.0))) {
      throw py::value_error(
          fmt::format("{}: expected a number {} 0, got {}", k, f->positive ? ">" : ">=", x));
    }
    *f->value = x;
  }
  return std::make_shared<TwoLinkArm>(p);
}

// A path argument (str, bytes or os.PathLike) as a string; ValueError naming the argument if it
// has a NUL character (the system would open the name cut short there, another file).
std::string path_argument(const py::object& value, const char* name) {
  const auto path = py::module_::import("os").attr("fsdecode")(value).cast<std::string>();
  if (path.find('\0') != std::string::npos) {
    throw py::value_error(
        fmt::format("{}: '{}' has a NUL character; expected a file name without one", name,
                    printable_name(path)));
  }
  return path;
}

std::shared_ptr<ChainArm> make_urdf_arm(const py::object& path, const py::object& base_link,
                                        const py::object& tip_link) {
  UrdfOptions o;
  if (!base_link.is_none()) o.base_link = base_link.cast<std::string>();
  if (!tip_link.is_none()) o.tip_link = tip_link.cast<std::string>();
  auto chain = std::make_shared<const ChainModel>(load_urdf_file(path_argument(path, "path"), o));
  return std::make_shared<ChainArm>(std::move(chain));
}

constexpr const char* kModelDoc = R"(A rigid-body arm model: n joints, p (base) parameters.

M(q) q'' + C(q, q') q' + g(q) = tau, linear in the parameters theta (p). Every method takes
float64 arrays (lists work too): q, dq, v, a of shape (n,) in rad, rad/s, rad/s^2 (m, m/s,
m/s^2 for prismatic joints). Wrong shapes raise ValueError naming the argument.)";

void bind_model_variants(py::class_<RobotModel, ModelPtr>& cls);

void bind_robot_model(py::module_& m) {
  py::class_<RobotModel, ModelPtr> cls(m, "RobotModel", kModelDoc);
  cls.def_property_readonly("num_joints", &RobotModel::num_joints, "n, the number of joints.")
      .def_property_readonly("num_parameters", &RobotModel::num_parameters,
                             "p, the number of (base) parameters the regressors multiply.")
      .def_property_readonly("name", &RobotModel::name, "Short name, e.g. 'two_link'.")
      .def_property_readonly("joint_names", &RobotModel::joint_names,
                             "Joint names (n), base to tip.")
      .def_property_readonly("parameter_names", &RobotModel::parameter_names,
                             "Parameter names (p).")
      .def(
          "parameters", [](const RobotModel& r) { return to_numpy(r.parameters()); },
          "theta (p,): the parameter values (NaN for a kinematics_only() model).")
      .def(
          "mass_matrix",
          [](const RobotModel& r, py::object q) {
            return to_numpy(mass_matrix(r, view(vector_arg(q, "q", r.num_joints()))));
          },
          py::arg("q"), "M(q) (n, n) [kg m^2], symmetric positive definite.")
      .def(
          "coriolis_matrix",
          [](const RobotModel& r, py::object q, py::object dq) {
            const int n = r.num_joints();
            return to_numpy(
                coriolis_matrix(r, view(vector_arg(q, "q", n)), view(vector_arg(dq, "dq", n))));
          },
          py::arg("q"), py::arg("dq"),
          "C(q, dq) (n, n) [kg m^2/s], Christoffel form (dM/dt - 2C skew-symmetric).")
      .def(
          "gravity",
          [](const RobotModel& r, py::object q) {
            return to_numpy(gravity(r, view(vector_arg(q, "q", r.num_joints()))));
          },
          py::arg("q"), "g(q) (n,) [N m].")
      .def(
          "forward_dynamics",
          [](const RobotModel& r, py::object q, py::object dq, py::object tau) {
            const int n = r.num_joints();
            return to_numpy(forward_dynamics(r, view(vector_arg(q, "q", n)),
                                             view(vector_arg(dq, "dq", n)),
                                             view(vector_arg(tau, "tau", n))));
          },
          py::arg("q"), py::arg("dq"), py::arg("tau"),
          "q'' = M^-1 (tau - C dq - g) (n,) [rad/s^2], without friction; tau (n,) [N m].")
      .def(
          "regressor",
          [](const RobotModel& r, py::object q, py::object dq, py::object v, py::object a) {
            const int n = r.num_joints();
            return to_numpy(regressor(r, view(vector_arg(q, "q", n)), view(vector_arg(dq, "dq", n)),
                                      view(vector_arg(v, "v", n)), view(vector_arg(a, "a", n))));
          },
          py::arg("q"), py::arg("dq"), py::arg("v"), py::arg("a"),
          "Slotine-Li regressor Y_SL(q, dq, v, a) (n, p): Y_SL theta = M(q) a + C(q, dq) v + "
          "g(q).\n"
          "With v = dq, a = q'' it is the paper's Y(q, dq, q'') (11).")
      .def(
          "momentum_regressor",
          [](const RobotModel& r, py::object q, py::object dq) {
            const int n = r.num_joints();
            return to_numpy(
                momentum_regressor(r, view(vector_arg(q, "q", n)), view(vector_arg(dq, "dq", n))));
          },
          py::arg("q"), py::arg("dq"), "Y_p(q, dq) (n, p): Y_p theta = M(q) dq.")
      .def(
          "remainder_regressor",
          [](const RobotModel& r, py::object q, py::object dq) {
            const int n = r.num_joints();
            return to_numpy(
                remainder_regressor(r, view(vector_arg(q, "q", n)), view(vector_arg(dq, "dq", n))));
          },
          py::arg("q"), py::arg("dq"), "Y_h(q, dq) (n, p): Y_h theta = g(q) - C(q, dq)^T dq.");
  bind_model_variants(cls);
}

// The operations returning new models, and the repr.
void bind_model_variants(py::class_<RobotModel, ModelPtr>& cls) {
  cls.def(
         "with_payload",
         [](const RobotModel& r, double mass) {
           if (!(mass > 0.0) || !std::isfinite(mass)) {
             throw py::value_error(
                 fmt::format("mass: expected a finite number > 0 [kg], got {}", mass));
           }
           return unconst(r.with_payload(mass));
         },
         py::arg("mass"), "The same arm with a point mass [kg] at the last body's centre of mass.")
      .def(
          "with_scaled_inertia",
          [](const RobotModel& r, double factor) {
            if (!(factor > 0.0) || !std::isfinite(factor)) {
              throw py::value_error(
                  fmt::format("factor: expected a finite number > 0, got {}", factor));
            }
            return unconst(r.with_scaled_inertia(factor));
          },
          py::arg("factor"), "The same arm with every mass and inertia times factor.")
      .def(
          "kinematics_only", [](const RobotModel& r) { return unconst(r.kinematics_only()); },
          "The same kinematics with unknown (NaN) parameters: what an adaptive law knows.")
      .def("__repr__", [](const RobotModel& r) {
        return fmt::format(
            "<cadapt.{} '{}': {} joints, {} parameters>",
            py::str(py::type::handle_of(py::cast(&r)).attr("__name__")).cast<std::string>(),
            r.name(), r.num_joints(), r.num_parameters());
      });
}

void bind_arms(py::module_& m) {
  py::class_<TwoLinkArm, RobotModel, std::shared_ptr<TwoLinkArm>>(
      m, "TwoLinkArm",
      "The paper's 2-DOF arm in a vertical plane (n = 2, p = 4), angles from the downward "
      "vertical.\n\n"
      "Keyword arguments override the twin's values: l1, l2, lc1, lc2 [m], m1, m2 [kg], I1, I2\n"
      "[kg m^2] (about the centres of mass), gravity [m/s^2].")
      .def(py::init(&make_two_link))
      .def_property_readonly(
          "physical",
          [](const TwoLinkArm& a) {
            const TwoLinkParameters& p = a.physical();
            py::dict d;
            d["l1"] = p.l1;
            d["l2"] = p.l2;
            d["lc1"] = p.lc1;
            d["lc2"] = p.lc2;
            d["m1"] = p.m1;
            d["m2"] = p.m2;
            d["I1"] = p.I1;
            d["I2"] = p.I2;
            d["gravity"] = p.gravity;
            return d;
          },
          "The physical parameters (dict).");
  py::class_<ChainArm, RobotModel, std::shared_ptr<ChainArm>>(
      m, "UrdfArm",
      "A serial arm read from a URDF file: the chain from base_link (default: the root) to\n"
      "tip_link (default: follow the moving joints until they branch or end); p = its base\n"
      "parameters. Raises ValueError naming the file, link or joint for a URDF that is not an arm.")
      .def(py::init(&make_urdf_arm), py::arg("path"), py::arg("base_link") = py::none(),
           py::arg("tip_link") = py::none())
      .def(
          "standard_parameters",
          [](const ChainArm& a) { return to_numpy(a.standard_parameters()); },
          "The standard parameters pi (11 n: m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz per "
          "body,\n"
          "then the armatures).");
}

void bind_friction(py::module_& m) {
  using FrictionPtr = std::shared_ptr<FrictionModel>;
  py::class_<FrictionModel, FrictionPtr>(m, "FrictionModel",
                                         "A friction truth model f(t, dq) (n,) [N m] for a plant.")
      .def_property_readonly("num_joints", &FrictionModel::num_joints)
      .def_property_readonly("name", &FrictionModel::name)
      .def(
          "torque",
          [](const FrictionModel& f, double t, py::object dq) {
            Vec out(f.num_joints());
            f.torque(t, view(vector_arg(dq, "dq", f.num_joints())), out);
            return to_numpy(out);
          },
          py::arg("t"), py::arg("dq"),
          "Friction torque (n,) [N m] at time t [s], velocity dq (n,).")
      .def(
          "equivalent_coefficients",
          [](const FrictionModel& f, double t) {
            Vec fc(f.num_joints()), fv(f.num_joints());
            f.equivalent_coefficients(t, fc, fv);
            return py::make_tuple(to_numpy(fc), to_numpy(fv));
          },
          py::arg("t"),
          "(fc, fv): the Coulomb [N m] and viscous [N m s/rad] levels the estimators target.")
      .def("reset", &FrictionModel::reset,
           "Forgets the internal state (LuGre's bristles; a plant's reset calls it).")
      .def(
          "advance",
          [](const FrictionModel& f, double t, py::object dq, double h) {
            f.advance(t, view(vector_arg(dq, "dq", f.num_joints())), finite(h, "h"));
          },
          py::arg("t"), py::arg("dq"), py::arg("h"),
          "Advances the internal state over [t, t + h] [s] at velocity dq (n,) (LuGre; a no-op\n"
          "for the static models; SimulatedPlant calls it after each RK4 substep).");
  py::class_<NoFriction, FrictionModel, std::shared_ptr<NoFriction>>(m, "NoFriction")
      .def(py::init<int>(), py::arg("n"));
  py::class_<PaperFriction, FrictionModel, std::shared_ptr<PaperFriction>>(
      m, "PaperFriction",
      "The paper's friction (2): f_i = F_C+ or F_C- tanh(k_p dq_i) + F_v dq_i. Defaults: the\n"
      "twin's values (n = 2).")
      .def(py::init([](py::object coulomb_pos, py::object coulomb_neg, py::object viscous,
                       double tanh_slope) {
             PaperFrictionParameters p = paper_friction_parameters();
             if (!coulomb_pos.is_none()) p.coulomb_pos = to_vec(coulomb_pos, "coulomb_pos", -1);
             const Eigen::Index n = p.coulomb_pos.size();
             if (!coulomb_neg.is_none()) p.coulomb_neg = to_vec(coulomb_neg, "coulomb_neg", n);
             if (!viscous.is_none()) p.viscous = to_vec(viscous, "viscous", n);
             if (p.coulomb_neg.size() != n || p.viscous.size() != n) {
               throw py::value_error(fmt::format(
                   "coulomb_neg, viscous: expected arrays of shape ({},) like coulomb_pos", n));
             }
             p.tanh_slope = finite(tanh_slope, "tanh_slope");
             return std::make_shared<PaperFriction>(p);
           }),
           py::arg("coulomb_pos") = py::none(), py::arg("coulomb_neg") = py::none(),
           py::arg("viscous") = py::none(), py::arg("tanh_slope") = 100.0);
}

}  // namespace

void bind_models(py::module_& m) {
  bind_robot_model(m);
  bind_arms(m);
  bind_friction(m);
  bind_friction_models(m);
}

}  // namespace cadapt::python
