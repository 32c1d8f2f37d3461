#include "cadapt/config/factory.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "cadapt/control/baselines.hpp"
#include "cadapt/sim/mujoco_plant.hpp"
#include "config/config_validate.hpp"
#include "config/config_visit.hpp"

namespace cadapt {

namespace {

// `config` itself if no per-joint or per-parameter key is empty, else a resolved copy of it
// kept in `storage`.
const Config& resolved_view(const Config& config, Config& storage) {
  for (const auto& k : detail::sized_keys(config)) {
    if (k.empty()) {
      storage = resolved(config);
      return storage;
    }
  }
  return config;
}

FrictionVariation make_variation(const Config::Plant::Friction::Variation& v) {
  FrictionVariation out;
  using T = Config::Plant::Friction::Variation::Type;
  out.type = v.type == T::kDrift  ? FrictionVariation::Type::kDrift
             : v.type == T::kStep ? FrictionVariation::Type::kStep
                                  : FrictionVariation::Type::kNone;
  out.rate = v.rate;
  out.at = v.at;
  out.factor = v.factor;
  return out;
}

// `static_only`: LuGre is replaced by its steady-state curve (a Stribeck model with δ = 2), for
// a controller that compensates friction with a static map.
std::shared_ptr<const FrictionModel> make_friction(const Config& c, int n,
                                                   bool static_only = false) {
  using Model = Config::Plant::Friction::Model;
  const auto& f = c.plant.friction;
  if (f.model == Model::kNone) return std::make_shared<NoFriction>(n);
  if (f.model == Model::kSigmoid) {
    SigmoidFrictionParameters p;
    p.phi1 = f.sigmoid_phi1;
    p.phi2 = f.sigmoid_phi2;
    p.phi3 = f.sigmoid_phi3;
    p.variation = make_variation(f.variation);
    return std::make_shared<SigmoidFriction>(p);
  }
  if (f.model == Model::kStribeck || f.model == Model::kLugre) {
    StribeckFrictionParameters p;
    p.coulomb_pos = f.coulomb_pos;
    p.coulomb_neg = f.coulomb_neg;
    p.static_level = f.static_level;
    p.stribeck_velocity = f.stribeck_velocity;
    p.viscous = f.viscous;
    p.exponent = f.model == Model::kLugre ? 2.0 : f.stribeck_exponent;
    p.tanh_slope = f.tanh_slope;
    p.sigma0 = f.lugre_sigma0;
    p.sigma1 = f.lugre_sigma1;
    p.variation = make_variation(f.variation);
    if (f.model == Model::kLugre && !static_only) return std::make_shared<LuGreFriction>(p);
    return std::make_shared<StribeckFriction>(p);
  }
  PaperFrictionParameters p;
  p.coulomb_pos = f.coulomb_pos;
  p.coulomb_neg = f.coulomb_neg;
  p.viscous = f.viscous;
  p.tanh_slope = f.tanh_slope;
  p.variation = make_variation(f.variation);
  return std::make_shared<PaperFriction>(p);
}

// controller.adaptation and its keys (docs/theory.md §6.8).
void adaptation_options(const Config::Controller& cc, CompositeOptions& o) {
  using A = Config::Controller::Adaptation;
  o.adaptation = cc.adaptation == A::kLeastSquares ? AdaptationLaw::kLeastSquares
                 : cc.adaptation == A::kMemory     ? AdaptationLaw::kMemory
                                                   : AdaptationLaw::kGradient;
  o.ls_forgetting = cc.least_squares.forgetting;
  o.ls_gain_bound = cc.least_squares.gain_bound;
  o.ls_initial_gain = cc.least_squares.initial_gain;
  o.ls_prediction_weight = cc.least_squares.prediction_weight;
  o.memory_forgetting = cc.memory.forgetting;
  o.memory_weight = cc.memory.weight;
}

// The paper's law and its variants (composite, slotine_li, the lumped-friction baseline).
std::unique_ptr<Controller> make_composite(const Config& c, const RobotModel& model) {
  using Type = Config::Controller::Type;
  const auto& cc = c.controller;
  CompositeGains g;
  g.Lambda = cc.gains.Lambda;
  g.K_D = cc.gains.K_D;
  g.lambda_f = cc.gains.lambda_f;
  g.Gamma1 = cc.gains.Gamma1;
  g.kappa = cc.gains.kappa;
  g.Gamma2 = cc.gains.Gamma2;
  g.Gamma3 = cc.gains.Gamma3;
  g.tanh_slope = cc.tanh_slope;
  CompositeOptions o;
  o.update = cc.update == Config::Controller::Update::kEuler ? UpdateMethod::kEuler
                                                             : UpdateMethod::kImplicit;
  o.regressor = cc.regressor == Config::Controller::Regressor::kPaper ? RegressorForm::kPaper
                                                                      : RegressorForm::kSlotineLi;
  o.friction_filter_argument =
      cc.friction_filter_argument == Config::Controller::FilterArgument::kReference
          ? FrictionFilterArgument::kReference
          : FrictionFilterArgument::kMeasured;
  o.use_prediction_error = cc.type != Type::kSlotineLi;
  o.estimate_friction = cc.type == Type::kCompositeFriction;
  o.sample_time = c.simulation.sample_time;
  o.torque_limits = c.robot.torque_limits;
  o.project = cc.projection.enabled;
  o.theta_min = cc.projection.theta_min;
  o.theta_max = cc.projection.theta_max;
  o.fc_min = cc.projection.fc_min;
  o.fc_max = cc.projection.fc_max;
  o.fv_min = cc.projection.fv_min;
  o.fv_max = cc.projection.fv_max;
  o.dead_zone = cc.dead_zone;
  // Only the composite laws have a prediction error: the other types keep the gradient law.
  if (cc.type == Type::kCompositeFriction || cc.type == Type::kComposite) {
    adaptation_options(cc, o);
  }
  o.theta0 = cc.initial.theta;
  o.fc0 = cc.initial.fc;
  o.fv0 = cc.initial.fv;
  if (cc.type == Type::kCompositeFrictionLumped) {
    return std::make_unique<LumpedCompositeController>(model.kinematics_only(), g, lumped_gain(g),
                                                       o);
  }
  o.composite_friction_terms = cc.composite_friction_terms;
  return std::make_unique<CompositeAdaptiveController>(model.kinematics_only(), g, o);
}

}  // namespace

std::unique_ptr<Controller> make_controller(const Config& config,
                                            std::shared_ptr<const RobotModel> model) {
  Config storage;
  return make_resolved_controller(resolved_view(config, storage), std::move(model));
}

std::unique_ptr<Controller> make_resolved_controller(const Config& c,
                                                     std::shared_ptr<const RobotModel> model) {
  const auto& cc = c.controller;
  // Baselines (docs/baselines.md).
  switch (cc.type) {
    case Config::Controller::Type::kPdGravity:
      return std::make_unique<PdGravityController>(std::move(model), cc.gains.Kp, cc.gains.Kv,
                                                   c.robot.torque_limits);
    case Config::Controller::Type::kComputedTorque: {
      // The true model and friction, or both scaled by 1 + model_error (masses, inertias).
      const double s = 1.0 + cc.model_error;
      std::shared_ptr<const RobotModel> ct_model =
          cc.model_error != 0.0 ? model->with_scaled_inertia(s) : model;
      return std::make_unique<ComputedTorqueController>(
          ct_model, make_friction(c, model->num_joints(), /*static_only=*/true), s,
          cc.gains.Lambda_ct, c.robot.torque_limits);
    }
    default:
      return make_composite(c, *model);
  }
}

std::shared_ptr<const FrictionModel> friction_model(const Config& config, int n) {
  return make_friction(config, n);
}

SafetyLimits safety_limits(const Config& config) {
  Config storage;
  const auto& sf = resolved_view(config, storage).safety;
  SafetyLimits lim;
  lim.enabled = sf.enabled;
  lim.position_min = sf.position_min;
  lim.position_max = sf.position_max;
  lim.velocity_max = sf.velocity_max;
  lim.max_position_step = sf.max_position_step;
  lim.max_tracking_error = sf.max_tracking_error;
  lim.theta_min = sf.theta_min;
  lim.theta_max = sf.theta_max;
  lim.fc_min = sf.fc_min;
  lim.fc_max = sf.fc_max;
  lim.fv_min = sf.fv_min;
  lim.fv_max = sf.fv_max;
  lim.max_saturation_time = sf.max_saturation_time;
  lim.action = sf.action == Config::Safety::Action::kZeroTorque ? SafeAction::kZeroTorque
                                                                : SafeAction::kDamping;
  lim.damping = sf.damping;
  // The velocity estimate v_k = α v_{k−1} + (1 − α) Δq/T_s forgets a glitch as α^k = e^(−2π f_c t):
  // to 0.1 % after ln 1000 / (2π f_c).
  lim.retrust_time = std::log(1000.0) / (2.0 * std::numbers::pi * config.sensors.velocity_cutoff);
  return lim;
}

SmoothMultisineParameters trajectory_parameters(const Config::Trajectory& t, const Vec& start) {
  SmoothMultisineParameters tp;
  tp.b = t.b;
  tp.c = t.c;
  tp.d = t.d;
  tp.omega = t.omega;
  tp.start = start;
  tp.single_sine = t.type == Config::Trajectory::Type::kSine;
  if (t.type == Config::Trajectory::Type::kMultisine) {
    tp.harmonic_amplitude.resize(t.b.size(), 3);
    tp.harmonic_amplitude << t.c, t.c3, t.c5;
    tp.harmonic_phase.resize(t.b.size(), 3);
    tp.harmonic_phase << t.phase1, t.phase3, t.phase5;
  }
  return tp;
}

namespace {
std::unique_ptr<Trajectory> make_trajectory(const Config& config) {
  // q_d(0) = q(0)
  return std::make_unique<SmoothMultisineTrajectory>(
      trajectory_parameters(config.trajectory, config.plant.initial_q));
}

// The plant of `plant.backend`: RK4 on the truth model, or MuJoCo on the robot's MJCF (or the
// user's model file).
std::unique_ptr<Plant> make_plant(const Config& config, const Robot& robot,
                                  std::shared_ptr<const FrictionModel> friction) {
  using Integrator = Config::Plant::Integrator;
  const Vec& limits = config.robot.torque_limits;
  if (config.plant.backend != Config::Plant::Backend::kMujoco) {
    return std::make_unique<SimulatedPlant>(robot.truth, std::move(friction), limits);
  }
  const std::string& file = config.plant.model_file;
  auto mj = file.empty() ? std::make_unique<MujocoPlant>(robot.mjcf, friction, limits)
                         : MujocoPlant::from_file(file, friction, limits);
  const Integrator integ = config.plant.mujoco_integrator;
  mj->set_integrator(integ == Integrator::kEuler      ? MujocoIntegrator::kEuler
                     : integ == Integrator::kImplicit ? MujocoIntegrator::kImplicit
                                                      : MujocoIntegrator::kRK4);
  return mj;
}

std::unique_ptr<JointSensors> make_sensors(const Config& config, int n) {
  SensorOptions so;
  so.quantize = config.sensors.quantize;
  so.encoder_counts = config.sensors.encoder_counts;
  so.velocity = config.sensors.velocity == Config::Sensors::Velocity::kIdeal
                    ? VelocityMode::kIdeal
                    : VelocityMode::kFiltered;
  so.velocity_cutoff = config.sensors.velocity_cutoff;
  so.sample_time = config.simulation.sample_time;
  return std::make_unique<JointSensors>(n, so);
}

FaultType fault_type(Config::Fault::Type t) {
  using T = Config::Fault::Type;
  switch (t) {
    case T::kNan:
      return FaultType::kNan;
    case T::kGlitch:
      return FaultType::kGlitch;
    case T::kDropout:
      return FaultType::kDropout;
    case T::kTorqueLoss:
      return FaultType::kTorqueLoss;
    case T::kNoise:
      return FaultType::kNoise;
  }
  return FaultType::kNoise;
}

std::unique_ptr<FaultInjector> make_faults(const Config& config, int n) {
  std::vector<Fault> faults;
  for (const auto& f : config.faults) {
    Fault x;
    x.type = fault_type(f.type);
    x.joint = f.joint - 1;
    x.at = f.at;
    x.duration = f.duration;
    x.magnitude = f.magnitude;
    x.stddev = f.stddev;
    x.seed = static_cast<unsigned>(f.seed);
    faults.push_back(x);
  }
  return std::make_unique<FaultInjector>(n, faults, config.simulation.sample_time);
}
}  // namespace

std::unique_ptr<JointSensors> joint_sensors(const Config& config, int n) {
  return make_sensors(config, n);
}

RunSettings run_settings(const Config& config) {
  Config storage;
  const Config& c = resolved_view(config, storage);
  RunSettings s;
  s.duration = c.simulation.duration;
  s.sample_time = c.simulation.sample_time;
  s.substeps = c.simulation.substeps;
  s.pe_window = c.simulation.pe_window;
  s.log_decimation = c.log.decimation;
  s.hold_time = c.safety.hold_time;
  s.initial_q = c.plant.initial_q;
  s.initial_dq = c.plant.initial_dq;
  s.torque_limits = c.robot.torque_limits;
  s.payload_at = c.plant.payload.at;
  return s;
}

Scenario build_scenario(const Config& raw) {
  // The robot first, then the keys it sizes (empty ones from its defaults), then every check.
  Config config = raw;
  const Robot robot = make_robot(config);
  resolve(config, robot);
  detail::validate(config, detail::dims_of(robot));
  Scenario sc;
  sc.settings = run_settings(config);
  // The plant runs on the robot's truth; the adaptive controllers get its kinematics only (the
  // parameter values behind M, C, g never reach an adaptive law).
  sc.model = robot.truth;
  const int n = sc.model->num_joints();
  sc.friction = make_friction(config, n);
  sc.trajectory = make_trajectory(config);
  sc.controller = make_controller(config, sc.model);
  sc.plant = make_plant(config, robot, sc.friction);
  if (config.plant.payload.mass > 0.0) {
    if (config.plant.backend != Config::Plant::Backend::kAnalytic) {
      throw ConfigError("plant.payload.mass",
                        fmt::format("plant.payload.mass: a payload change needs plant.backend: "
                                    "analytic (found '{}')",
                                    to_string(config.plant.backend)));
    }
    sc.payload_model = sc.model->with_payload(config.plant.payload.mass);
  }
  sc.sensors = make_sensors(config, n);
  sc.supervisor =
      std::make_unique<SafetySupervisor>(n, sc.model->num_parameters(), safety_limits(config),
                                         config.robot.torque_limits, config.simulation.sample_time);
  sc.faults = make_faults(config, n);
  return sc;
}

ComediOptions comedi_options(const Config& config) {
  Config storage;
  const Config& c = resolved_view(config, storage);
  const auto& h = c.hardware.comedi;
  ComediOptions o;
  o.device = h.device;
  o.ao_subdevice = h.ao_subdevice;
  o.ao_range = h.ao_range;
  o.counter_subdevice = h.counter_subdevice;
  for (double v : h.ao_channels) o.ao_channels.push_back(static_cast<int>(v));
  for (double v : h.counter_channels) o.counter_channels.push_back(static_cast<int>(v));
  o.volts_per_nm = h.volts_per_nm;
  o.counts_per_rev = h.counts_per_rev;
  o.encoder_sign = h.encoder_sign;
  o.counter_bits = h.counter_bits;
  o.q0 = c.plant.initial_q;
  o.torque_limits = c.robot.torque_limits;
  return o;
}

Metrics simulate(const Config& config, LogSink* sink, const ProgressFn& progress,
                 const std::atomic<bool>* stop_request) {
  Scenario sc = build_scenario(config);
  return simulate(sc, sink, progress, stop_request);
}

}  // namespace cadapt
