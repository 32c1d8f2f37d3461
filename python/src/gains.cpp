// The gains and options of the paper's controller, the controller and the baselines.

#include <fmt/format.h>
#include <pybind11/stl.h>

#include <memory>

#include "arrays.hpp"
#include "bindings.hpp"
#include "cadapt/control/baselines.hpp"
#include "cadapt/control/controller.hpp"

namespace cadapt::python {
namespace {

using ModelPtr = std::shared_ptr<RobotModel>;

// A read-write property of a Vec (any length) or Mat (any shape) field, converted and named.
template <class C>
void vec_field(py::class_<C>& cls, const char* name, Vec C::*field, const char* doc) {
  cls.def_property(
      name, [field](const C& c) { return to_numpy(c.*field); },
      [field, name](C& c, py::object v) { c.*field = to_vec(v, name, -1); }, doc);
}
template <class C>
void mat_field(py::class_<C>& cls, const char* name, Mat C::*field, const char* doc) {
  cls.def_property(
      name, [field](const C& c) { return to_numpy(c.*field); },
      [field, name](C& c, py::object v) { c.*field = to_mat(v, name, -1, -1); }, doc);
}

template <class E>
void choice_field(py::class_<CompositeOptions>& cls, const char* name, E CompositeOptions::*field,
                  std::vector<std::pair<const char*, E>> names, const char* doc) {
  cls.def_property(
      name,
      [field, names](const CompositeOptions& o) {
        for (const auto& [s, v] : names) {
          if (o.*field == v) return std::string(s);
        }
        return std::string("?");
      },
      [field, names, name](CompositeOptions& o, const std::string& value) {
        std::string list;
        for (const auto& [s, v] : names) {
          if (value == s) {
            o.*field = v;
            return;
          }
          list += (list.empty() ? "" : " | ") + std::string(s);
        }
        throw py::value_error(fmt::format("{}: expected {}, got '{}'", name, list, value));
      },
      doc);
}

void bind_gain_structs(py::module_& m) {
  py::class_<CompositeGains> g(
      m, "CompositeGains",
      "Gains of the paper's controller (docs/theory.md 5.1, 5.7); assign whole arrays.\n"
      "CompositeGains() is empty; cadapt.paper_gains() the twin's values.");
  g.def(py::init<>());
  mat_field(g, "Lambda", &CompositeGains::Lambda, "(n, n) SPD [1/s]: sliding-surface slope.");
  mat_field(g, "K_D", &CompositeGains::K_D, "(n, n) SPD [N m s/rad]: damping on s.");
  mat_field(g, "Gamma1", &CompositeGains::Gamma1, "(p, p) SPD: adaptation gain of theta^.");
  mat_field(g, "kappa", &CompositeGains::kappa, "(n, n) SPD: weight of the prediction error.");
  mat_field(g, "Gamma2", &CompositeGains::Gamma2,
            "(n, n) SPD: adaptation gain of the Coulomb estimates.");
  mat_field(g, "Gamma3", &CompositeGains::Gamma3,
            "(n, n) SPD: adaptation gain of the viscous estimates.");
  g.def_readwrite("lambda_f", &CompositeGains::lambda_f, "Swapping-filter bandwidth [rad/s].");
  g.def_readwrite("tanh_slope", &CompositeGains::tanh_slope, "k of tanh(k x) [s/rad].");
  m.def("paper_gains", &paper_gains, "The gains of docs/theory.md 5.7 for the two-link twin.");

  py::class_<CompositeOptions> o(
      m, "CompositeOptions",
      "Options of the paper's controller (defaults: the paper's scheme). torque_limits\n"
      "(n,), theta0 (p,), fc0 and fv0 (n,) must be set.");
  o.def(py::init<>());
  choice_field(o, "update", &CompositeOptions::update,
               {{"implicit", UpdateMethod::kImplicit}, {"euler", UpdateMethod::kEuler}},
               "Discretization of (37): 'implicit' | 'euler'.");
  choice_field(o, "regressor", &CompositeOptions::regressor,
               {{"slotine_li", RegressorForm::kSlotineLi}, {"paper", RegressorForm::kPaper}},
               "Regressor of the control law: 'slotine_li' | 'paper'.");
  choice_field(o, "friction_filter_argument", &CompositeOptions::friction_filter_argument,
               {{"measured", FrictionFilterArgument::kMeasured},
                {"reference", FrictionFilterArgument::kReference}},
               "Velocity of the friction swapping filters: 'measured' | 'reference'.");
  choice_field(o, "adaptation", &CompositeOptions::adaptation,
               {{"gradient", AdaptationLaw::kGradient},
                {"least_squares", AdaptationLaw::kLeastSquares},
                {"memory", AdaptationLaw::kMemory}},
               "Adaptation law of theta^ (docs/theory.md 6.8): 'gradient' | 'least_squares' | "
               "'memory'.");
  o.def_readwrite("ls_forgetting", &CompositeOptions::ls_forgetting,
                  "least_squares: forgetting rate lambda_0 [1/s].")
      .def_readwrite("ls_gain_bound", &CompositeOptions::ls_gain_bound,
                     "least_squares: k_0, bound of tr(Gamma1^-1 P)/p.")
      .def_readwrite("ls_initial_gain", &CompositeOptions::ls_initial_gain,
                     "least_squares: P(0) = ls_initial_gain Gamma1.")
      .def_readwrite(
          "ls_prediction_weight", &CompositeOptions::ls_prediction_weight,
          "least_squares: the law's prediction-error weight is ls_prediction_weight kappa.")
      .def_readwrite("memory_forgetting", &CompositeOptions::memory_forgetting,
                     "memory: forgetting rate sigma [1/s].")
      .def_readwrite("memory_weight", &CompositeOptions::memory_weight,
                     "memory: weight w of the memory's prediction error.");
  o.def_readwrite("use_prediction_error", &CompositeOptions::use_prediction_error)
      .def_readwrite("estimate_friction", &CompositeOptions::estimate_friction)
      .def_readwrite("composite_friction_terms", &CompositeOptions::composite_friction_terms)
      .def_readwrite("sample_time", &CompositeOptions::sample_time, "T_s [s].")
      .def_readwrite("dead_zone", &CompositeOptions::dead_zone, "Dead zone on s [rad/s] (0: off).")
      .def_readwrite("project", &CompositeOptions::project, "Box projection of the estimates.");
  vec_field(o, "torque_limits", &CompositeOptions::torque_limits, "(n,) [N m].");
  vec_field(o, "theta0", &CompositeOptions::theta0, "Initial theta^ (p,).");
  vec_field(o, "fc0", &CompositeOptions::fc0, "Initial Coulomb estimates (n,) [N m].");
  vec_field(o, "fv0", &CompositeOptions::fv0, "Initial viscous estimates (n,) [N m s/rad].");
  vec_field(o, "theta_min", &CompositeOptions::theta_min, "Projection box (p,).");
  vec_field(o, "theta_max", &CompositeOptions::theta_max, "Projection box (p,).");
  vec_field(o, "fc_min", &CompositeOptions::fc_min, "Projection box (n,) [N m].");
  vec_field(o, "fc_max", &CompositeOptions::fc_max, "Projection box (n,) [N m].");
  vec_field(o, "fv_min", &CompositeOptions::fv_min, "Projection box (n,) [N m s/rad].");
  vec_field(o, "fv_max", &CompositeOptions::fv_max, "Projection box (n,) [N m s/rad].");
}

void bind_controllers(py::module_& m) {
  py::class_<CompositeAdaptiveController, Controller, std::shared_ptr<CompositeAdaptiveController>>(
      m, "CompositeAdaptiveController",
      "The paper's scheme: Slotine-Li law with estimated feed-forward (40), composite update\n"
      "(37) through the swapping filter (12)-(15), friction estimators (41)-(42).\n\n"
      "model: what the controller knows (pass model.kinematics_only(): the law reads the\n"
      "regressors only). Raises ValueError naming a gain or option of the wrong size or not SPD.")
      .def(py::init([](ModelPtr model, const CompositeGains& gains,
                       const CompositeOptions& options) {
             return std::make_shared<CompositeAdaptiveController>(std::move(model), gains, options);
           }),
           py::arg("model"), py::arg("gains"), py::arg("options"))
      .def_property_readonly(
          "W", [](const CompositeAdaptiveController& c) { return to_numpy(c.W()); },
          "Filtered regressor W (n, p) of the last update.")
      .def_property_readonly(
          "gain", [](const CompositeAdaptiveController& c) { return to_numpy(c.gain()); },
          "least_squares: the gain P (p, p) after the last update (empty otherwise).");
  py::class_<PdGravityController, Controller, std::shared_ptr<PdGravityController>>(
      m, "PdGravityController", "tau = g(q) - Kp q~ - Kv dq~, saturated (model: supplies g).")
      .def(py::init([](ModelPtr model, py::object Kp, py::object Kv, py::object limits) {
             const int n = model->num_joints();
             return std::make_shared<PdGravityController>(model, to_mat(Kp, "Kp", n, n),
                                                          to_mat(Kv, "Kv", n, n),
                                                          to_vec(limits, "torque_limits", n));
           }),
           py::arg("model"), py::arg("Kp"), py::arg("Kv"), py::arg("torque_limits"));
  py::class_<ComputedTorqueController, Controller, std::shared_ptr<ComputedTorqueController>>(
      m, "ComputedTorqueController",
      "Computed torque (26) with the given model and friction compensation\n"
      "friction_scale * friction(t, dq) (friction None: none).")
      .def(py::init([](ModelPtr model, py::object Lambda, py::object limits,
                       std::shared_ptr<FrictionModel> friction, double friction_scale) {
             const int n = model->num_joints();
             return std::make_shared<ComputedTorqueController>(
                 model, friction, finite(friction_scale, "friction_scale"),
                 to_mat(Lambda, "Lambda", n, n), to_vec(limits, "torque_limits", n));
           }),
           py::arg("model"), py::arg("Lambda"), py::arg("torque_limits"),
           py::arg("friction") = nullptr, py::arg("friction_scale") = 1.0);
  py::class_<LumpedCompositeController, Controller, std::shared_ptr<LumpedCompositeController>>(
      m, "LumpedCompositeController",
      "The classical composite law with the friction coefficients appended to one regressor;\n"
      "Gamma ((p + 2n), (p + 2n)) SPD (None: blockdiag(Gamma1, Gamma2, Gamma3) of gains).")
      .def(py::init([](ModelPtr model, const CompositeGains& gains, const CompositeOptions& options,
                       py::object Gamma) {
             const Eigen::Index k = model->num_parameters() + 2 * model->num_joints();
             Mat G = Gamma.is_none() ? lumped_gain(gains) : to_mat(Gamma, "Gamma", k, k);
             return std::make_shared<LumpedCompositeController>(std::move(model), gains, G,
                                                                options);
           }),
           py::arg("model"), py::arg("gains"), py::arg("options"), py::arg("Gamma") = py::none());
}

}  // namespace

void bind_gains(py::module_& m) {
  bind_gain_structs(m);
  bind_controllers(m);
}

}  // namespace cadapt::python
