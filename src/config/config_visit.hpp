#pragma once
// The one list of configuration keys, one `visit` per section (Drake's per-struct Serialize):
// each names a key's dotted path, its field, its size if it is a vector or matrix (per joint or
// per parameter), its unit and its one-line description. Every visitor walks it: the key lister
// (config --keys), the YAML reader and writer, the size checks of validation and the resolution
// of empty keys from the robot. A visitor has
//   field(path, T& x, unit, doc)          for numbers, integers, booleans, strings, the faults;
//   field(path, Vec& / Mat& x, size, unit, doc)   for per-joint and per-parameter keys;
//   choice(path, E& x, doc)               for an enum E with a table Choices<E>.

#include <memory>
#include <string>
#include <vector>

#include "cadapt/config/config.hpp"
#include "cadapt/model/chain.hpp"
#include "cadapt/model/robot_model.hpp"

namespace cadapt::detail {

/// The size of a vector key (n or p values) or a matrix key (n × n or p × p).
enum class Size { kJoints, kParameters };

/// The sizes the robot's model gives: joints n and inertial parameters p; and what validation
/// checks against: the joints' names and limits.
struct Dims {
  long n = 0;                       ///< Joints.
  long p = 0;                       ///< Parameters of the controller's regressor.
  std::vector<std::string> joints;  ///< Joint names (n), for messages.
  std::vector<JointLimits> limits;  ///< The URDF's limits (n), or none (two_link).
  /// The arm's model (its mass matrix bounds safety.damping); null: that check is skipped.
  std::shared_ptr<const RobotModel> model;
  long of(Size s) const { return s == Size::kJoints ? n : p; }
};

// clang-format off
template <class V>
void visit(Config::Scenario& sc, V& v) {
  v.field("scenario.name", sc.name, "", "Scenario name; the default output folder is out/<name>/<date-time>/ (so one folder name: no '/', not . or .., no control characters, at most 128 characters).");
}

template <class V>
void visit(Config::Simulation& s, V& v) {
  v.field("simulation.duration", s.duration, "s", "Simulated time.");
  v.field("simulation.sample_time", s.sample_time, "s", "Control period T_s (the paper: 1 ms); at least 1e-6 s, and duration / sample_time at most 1e9 periods.");
  v.field("simulation.substeps", s.substeps, "", "RK4 plant steps per control period (10 = 10 kHz physics); 1 to 10000.");
  v.field("simulation.pe_window", s.pe_window, "s", "Sliding window of the persistent-excitation report: smallest eigenvalue of the integral of W^T W over it (log column and metric pe_min_eig); the part of it within the run may keep at most 256 MiB (about 4000 s at 1 kHz for the twin, 100 s for the Panda).");
}

template <class V>
void visit(Config::Robot& r, V& v) {
  v.choice("robot.model", r.model, "Robot model of the plant and the controller: two_link, the paper's twin (robot.l1 ... robot.I2); urdf, the serial arm of robot.urdf (docs/theory.md §10).");
  v.field("robot.urdf", r.urdf, "", "urdf: the arm's URDF file; a relative path is relative to the configuration file that names it (to the working directory for --set).");
  v.field("robot.base_link", r.base_link, "", "urdf: fixed link the chain starts at; empty: the URDF's root.");
  v.field("robot.tip_link", r.tip_link, "", "urdf: link the chain ends at; empty: follow the moving joints from the base while there is exactly one (docs/theory.md §10.6).");
  v.choice("robot.inertia_check", r.inertia_check, "urdf: a link inertia outside the physical set (principal moments breaking the triangle inequality, or negative): repair replaces one within 10 % by the nearest physical inertia and warns (naming the link and the change); strict refuses it. Both refuse a larger one (docs/theory.md §10.6).");
  v.field("robot.l1", r.l1, "m", "Length of link 1 (the only geometry the controller knows).");
  v.field("robot.l2", r.l2, "m", "Length of link 2 (drawing only).");
  v.field("robot.lc1", r.lc1, "m", "Joint 1 to the centre of mass of link 1.");
  v.field("robot.lc2", r.lc2, "m", "Joint 2 to the centre of mass of link 2.");
  v.field("robot.m1", r.m1, "kg", "Mass of link 1.");
  v.field("robot.m2", r.m2, "kg", "Mass of link 2.");
  v.field("robot.I1", r.I1, "kg m^2", "Inertia of link 1 about its centre of mass.");
  v.field("robot.I2", r.I2, "kg m^2", "Inertia of link 2 about its centre of mass.");
  v.field("robot.gravity", r.gravity, "m/s^2", "Gravitational acceleration.");
  v.field("robot.torque_limits", r.torque_limits, Size::kJoints, "N m", "Actuator limits per joint; the controller saturates to them and the plant clips to them.");
  v.field("robot.armature", r.armature, Size::kJoints, "kg m^2", "Rotor inertia reflected to each joint, added to M_ii (urdf; two_link has none: zeros).");
}

template <class V>
void visit(Config::Plant& p, V& v) {
  v.choice("plant.backend", p.backend, "Physics of the simulated plant: our RK4 on the analytic model, or MuJoCo (docs/mujoco.md).");
  v.choice("plant.mujoco_integrator", p.mujoco_integrator, "mujoco: MuJoCo's integrator (opt.integrator, whatever the model file says): classical RK4, semi-implicit Euler, or implicit in velocity; the step is sample_time / substeps.");
  v.field("plant.model_file", p.model_file, "", "mujoco: MJCF file of the plant (n hinge or slide joints); empty: generated from the robot (two_link: models/two_link.xml; urdf: from its chain, docs/mujoco.md).");
  v.field("plant.initial_q", p.initial_q, Size::kJoints, "rad", "Initial joint positions q(0).");
  v.field("plant.initial_dq", p.initial_dq, Size::kJoints, "rad/s", "Initial joint velocities dq(0).");
  v.field("plant.payload.mass", p.payload.mass, "kg", "Payload change: a point mass added to the last link at plant.payload.at (two_link: the plant's m2 becomes m2 + mass; urdf: at the centre of mass of the tip body); the controller is not told. 0 = none.");
  v.field("plant.payload.at", p.payload.at, "s", "Time of the payload change.");
  v.choice("plant.friction.model", p.friction.model, "Friction truth model of the plant (docs/theory.md §7).");
  v.field("plant.friction.coulomb_pos", p.friction.coulomb_pos, Size::kJoints, "N m", "Coulomb level F_C+ for positive velocity.");
  v.field("plant.friction.coulomb_neg", p.friction.coulomb_neg, Size::kJoints, "N m", "Coulomb level F_C- for negative velocity.");
  v.field("plant.friction.viscous", p.friction.viscous, Size::kJoints, "N m s/rad", "Viscous coefficient F_v.");
  v.field("plant.friction.tanh_slope", p.friction.tanh_slope, "s/rad", "Slope k_p of tanh(k_p dq) in the truth model.");
  v.field("plant.friction.static_level", p.friction.static_level, Size::kJoints, "N m", "stribeck, lugre: static (breakaway) level F_S.");
  v.field("plant.friction.stribeck_velocity", p.friction.stribeck_velocity, Size::kJoints, "rad/s", "stribeck, lugre: Stribeck velocity v_s.");
  v.field("plant.friction.stribeck_exponent", p.friction.stribeck_exponent, "", "stribeck: exponent delta of exp(-|dq/v_s|^delta) (lugre uses 2).");
  v.field("plant.friction.lugre_sigma0", p.friction.lugre_sigma0, Size::kJoints, "N m/rad", "lugre: bristle stiffness sigma0 (viscous is sigma2).");
  v.field("plant.friction.lugre_sigma1", p.friction.lugre_sigma1, Size::kJoints, "N m s/rad", "lugre: bristle damping sigma1.");
  v.field("plant.friction.sigmoid_phi1", p.friction.sigmoid_phi1, Size::kJoints, "N m", "sigmoid: height phi1 of phi1/(1 + exp(-phi2 (dq + phi3))) - phi1/(1 + exp(-phi2 phi3)) (docs/theory.md §7.8; the variation scales it).");
  v.field("plant.friction.sigmoid_phi2", p.friction.sigmoid_phi2, Size::kJoints, "s/rad", "sigmoid: slope phi2 (> 0).");
  v.field("plant.friction.sigmoid_phi3", p.friction.sigmoid_phi3, Size::kJoints, "rad/s", "sigmoid: velocity offset phi3.");
  v.choice("plant.friction.variation.type", p.friction.variation.type, "Time variation of all friction coefficients.");
  v.field("plant.friction.variation.rate", p.friction.variation.rate, "1/s", "drift: coefficients scale by 1 + rate t.");
  v.field("plant.friction.variation.at", p.friction.variation.at, "s", "step: time of the step.");
  v.field("plant.friction.variation.factor", p.friction.variation.factor, "", "step: scale of the coefficients after the step.");
}

template <class V>
void visit(Config::Sensors& se, V& v) {
  v.field("sensors.quantize", se.quantize, "", "Quantize joint positions to the encoder resolution.");
  v.field("sensors.encoder_counts", se.encoder_counts, Size::kJoints, "counts/rev", "Encoder resolution per joint.");
  v.choice("sensors.velocity", se.velocity, "filtered: backward difference + first-order low-pass; ideal: true velocity.");
  v.field("sensors.velocity_cutoff", se.velocity_cutoff, "Hz", "Cut-off of the velocity low-pass.");
}

template <class V>
void visit(Config::Controller& c, V& v) {
  v.choice("controller.type", c.type, "composite_friction: the paper's scheme; composite: without friction estimation; slotine_li: kappa = 0, no friction estimation; pd_gravity, computed_torque, composite_friction_lumped: baselines (docs/baselines.md).");
  v.choice("controller.update", c.update, "Discretization of the composite update law (docs/theory.md).");
  v.choice("controller.regressor", c.regressor, "slotine_li: Y(q, dq, dq_r, ddq_r); paper: the literal Y(q, dq_r, ddq_r).");
  v.choice("controller.friction_filter_argument", c.friction_filter_argument, "Velocity fed to the friction swapping filters W_C, W_v.");
  v.field("controller.tanh_slope", c.tanh_slope, "s/rad", "Slope k of the controller's tanh(k x) regressor.");
  v.field("controller.composite_friction_terms", c.composite_friction_terms, "", "composite_friction: add the composite terms -Gamma2 W_C^T kappa e, -Gamma3 W_v^T kappa e to the friction estimators (docs/theory.md §5.3).");
  v.field("controller.dead_zone", c.dead_zone, "rad/s", "Width delta of a dead zone on s in the adaptation laws (docs/theory.md §5.3): the tracking terms use s_i - delta sat(s_i/delta), zero while abs(s_i) <= delta; the control law keeps s. 0 = off.");
  v.choice("controller.adaptation", c.adaptation, "Adaptation law of theta (composite, composite_friction; docs/theory.md §6.8): gradient, the paper's constant gain Gamma1; least_squares, the gain P of dP/dt = lambda(t) P - P W^T kappa W P with bounded-gain forgetting; memory, Gamma1 and a forgetting memory of the filtered regressor (composite learning).");
  v.field("controller.least_squares.forgetting", c.least_squares.forgetting, "1/s", "least_squares: forgetting rate lambda_0 of lambda(t) = lambda_0 max(0, 1 - tr(Gamma1^-1 P) / (p k_0)); 0 = no forgetting; lambda_0 T_s at most 0.1.");
  v.field("controller.least_squares.gain_bound", c.least_squares.gain_bound, "", "least_squares: k_0 > 0, the bound of tr(Gamma1^-1 P) / p at which forgetting stops (the mean gain in units of Gamma1; the largest is below p k_0); at most 1e12.");
  v.field("controller.least_squares.initial_gain", c.least_squares.initial_gain, "", "least_squares: P(0) = initial_gain Gamma1 (> 0, at most 1e12).");
  v.field("controller.least_squares.prediction_weight", c.least_squares.prediction_weight, "", "least_squares: c > 0 (at most 1e6), the law weighs the prediction error with c kappa instead of kappa: the tracking term's bias on the fit shrinks as 1/c.");
  v.field("controller.memory.forgetting", c.memory.forgetting, "1/s", "memory: forgetting rate sigma > 0 of the memory M = sigma int exp(-sigma (t - tau)) W^T kappa W dtau (its time constant 1/sigma); sigma T_s at most 0.1.");
  v.field("controller.memory.weight", c.memory.weight, "", "memory: weight w >= 0 (at most 1e6) of the memory's prediction error M theta + M_C theta_C + M_v theta_v - m_y beside W^T kappa e in the update of theta.");
  v.field("controller.model_error", c.model_error, "", "computed_torque: relative error of its model (masses, inertias and friction scaled by 1 + model_error; 0 = the true model).");
  v.field("controller.gains.Lambda", c.gains.Lambda, Size::kJoints, "1/s", "Sliding-surface slope (n x n SPD; a list is a diagonal).");
  v.field("controller.gains.K_D", c.gains.K_D, Size::kJoints, "N m s/rad", "Damping on s (n x n SPD).");
  v.field("controller.gains.lambda_f", c.gains.lambda_f, "rad/s", "Bandwidth of the swapping filter lambda_f/(s + lambda_f).");
  v.field("controller.gains.Gamma1", c.gains.Gamma1, Size::kParameters, "", "Adaptation gain of theta (p x p SPD).");
  v.field("controller.gains.kappa", c.gains.kappa, Size::kJoints, "", "Weight of the prediction error in the composite law (n x n SPD).");
  v.field("controller.gains.Gamma2", c.gains.Gamma2, Size::kJoints, "", "Adaptation gain of the Coulomb estimates (n x n SPD).");
  v.field("controller.gains.Gamma3", c.gains.Gamma3, Size::kJoints, "", "Adaptation gain of the viscous estimates (n x n SPD).");
  v.field("controller.gains.Kp", c.gains.Kp, Size::kJoints, "N m/rad", "pd_gravity: position gain K_p (n x n SPD).");
  v.field("controller.gains.Kv", c.gains.Kv, Size::kJoints, "N m s/rad", "pd_gravity: velocity gain K_v (n x n SPD).");
  v.field("controller.gains.Lambda_ct", c.gains.Lambda_ct, Size::kJoints, "1/s", "computed_torque: error dynamics poles, nu = ddq_d - 2 Lambda_ct de - Lambda_ct^2 e (n x n SPD).");
  v.field("controller.projection.enabled", c.projection.enabled, "", "Project every estimate onto its box after each update (docs/theory.md §5.3).");
  v.field("controller.projection.theta_min", c.projection.theta_min, Size::kParameters, "", "Lower bounds of theta (p); physical: theta > 0.");
  v.field("controller.projection.theta_max", c.projection.theta_max, Size::kParameters, "", "Upper bounds of theta (p).");
  v.field("controller.projection.fc_min", c.projection.fc_min, Size::kJoints, "N m", "Lower bounds of the Coulomb estimates (n).");
  v.field("controller.projection.fc_max", c.projection.fc_max, Size::kJoints, "N m", "Upper bounds of the Coulomb estimates (n).");
  v.field("controller.projection.fv_min", c.projection.fv_min, Size::kJoints, "N m s/rad", "Lower bounds of the viscous estimates (n).");
  v.field("controller.projection.fv_max", c.projection.fv_max, Size::kJoints, "N m s/rad", "Upper bounds of the viscous estimates (n).");
  v.choice("controller.initial.theta_from", c.initial.theta_from, "Initial estimate of theta where controller.initial.theta is []: zero, or nominal, the truth (the URDF's base parameters, the twin's theta*) each times 1 + nominal_error u, u uniform in [-1, 1] (docs/theory.md §10.9).");
  v.field("controller.initial.nominal_error", c.initial.nominal_error, "", "nominal: largest relative error of each parameter (>= 0; 0 = the truth).");
  v.field("controller.initial.nominal_seed", c.initial.nominal_seed, "", "nominal: seed of the perturbation (the same seed, the same estimate on every platform).");
  v.field("controller.initial.theta", c.initial.theta, Size::kParameters, "", "Initial estimate of theta (p); [] = from controller.initial.theta_from.");
  v.field("controller.initial.fc", c.initial.fc, Size::kJoints, "N m", "Initial Coulomb estimates (n).");
  v.field("controller.initial.fv", c.initial.fv, Size::kJoints, "N m s/rad", "Initial viscous estimates (n).");
}

template <class V>
void visit(Config::Trajectory& t, V& v) {
  v.choice("trajectory.type", t.type, "Desired trajectory; smooth_multisine is the paper's (51); sine: the same smooth start with c_i sin(w t) alone (not persistently exciting); multisine: (51) with an amplitude and a phase per harmonic (c, c3, c5; phase1, phase3, phase5), as cadapt excite writes it.");
  v.field("trajectory.b", t.b, Size::kJoints, "rad", "Offset b_i reached after the smooth start.");
  v.field("trajectory.c", t.c, Size::kJoints, "rad", "Amplitude c_i of sin(w t) + cos(3 w t) + sin(5 w t).");
  v.field("trajectory.d", t.d, Size::kJoints, "1/s^3", "Smooth-start rate d_i of 1 - exp(-d t^3).");
  v.field("trajectory.omega", t.omega, Size::kJoints, "rad/s", "Base frequency w_i.");
  v.field("trajectory.c3", t.c3, Size::kJoints, "rad", "multisine: amplitude of sin(3 w t + phase3) (the robot's c by default).");
  v.field("trajectory.c5", t.c5, Size::kJoints, "rad", "multisine: amplitude of sin(5 w t + phase5) (the robot's c by default).");
  v.field("trajectory.phase1", t.phase1, Size::kJoints, "rad", "multisine: phase of c sin(w t + phase1).");
  v.field("trajectory.phase3", t.phase3, Size::kJoints, "rad", "multisine: phase of the 3 w harmonic (pi/2: the cos 3 w t of (51)).");
  v.field("trajectory.phase5", t.phase5, Size::kJoints, "rad", "multisine: phase of the 5 w harmonic.");
}

template <class V>
void visit(Config::Log& l, V& v) {
  v.field("log.decimation", l.decimation, "", "Keep every N-th control period in log.csv (metrics use every period).");
}

template <class V>
void visit(Config::Safety& sf, V& v) {
  v.field("safety.enabled", sf.enabled, "", "Run the safety supervisor between controller and actuators (docs/safety.md).");
  v.field("safety.position_min", sf.position_min, Size::kJoints, "rad", "Lower joint position limits.");
  v.field("safety.position_max", sf.position_max, Size::kJoints, "rad", "Upper joint position limits.");
  v.field("safety.velocity_max", sf.velocity_max, Size::kJoints, "rad/s", "Joint speed limits |dq|.");
  v.field("safety.max_position_step", sf.max_position_step, Size::kJoints, "rad", "Largest plausible encoder change in one period.");
  v.field("safety.max_tracking_error", sf.max_tracking_error, Size::kJoints, "rad", "Largest tolerated |q - q_d|.");
  v.field("safety.theta_min", sf.theta_min, Size::kParameters, "", "Lower bounds of theta-hat (p) before the supervisor trips.");
  v.field("safety.theta_max", sf.theta_max, Size::kParameters, "", "Upper bounds of theta-hat (p).");
  v.field("safety.fc_min", sf.fc_min, Size::kJoints, "N m", "Lower bounds of the Coulomb estimates.");
  v.field("safety.fc_max", sf.fc_max, Size::kJoints, "N m", "Upper bounds of the Coulomb estimates.");
  v.field("safety.fv_min", sf.fv_min, Size::kJoints, "N m s/rad", "Lower bounds of the viscous estimates.");
  v.field("safety.fv_max", sf.fv_max, Size::kJoints, "N m s/rad", "Upper bounds of the viscous estimates.");
  v.field("safety.max_saturation_time", sf.max_saturation_time, "s", "Longest time a joint may sit at its torque limit; <= 0 disables.");
  v.choice("safety.action", sf.action, "Safe action after a fault: tau = -damping dq on joints with a plausible reading (0 on the others), or tau = 0.");
  v.field("safety.damping", sf.damping, Size::kJoints, "N m s/rad", "Damping gains of the damping action.");
  v.field("safety.hold_time", sf.hold_time, "s", "Simulation: how long the safe action runs after a fault before the run ends.");
}

template <class V>
void visit(Config::Realtime& rt, V& v) {
  v.field("realtime.period", rt.period, "s", "Period of the real-time loop of cadapt run (must equal simulation.sample_time).");
  v.field("realtime.priority", rt.priority, "", "SCHED_FIFO priority of the loop thread (1..99); 0 keeps the default scheduler.");
  v.field("realtime.lock_memory", rt.lock_memory, "", "mlockall the process before the loop (needs CAP_IPC_LOCK or a memlock limit).");
  v.field("realtime.cpu", rt.cpu, "", "CPU to pin the loop thread to; -1 does not pin.");
  v.field("realtime.log_ring", rt.log_ring, "rows", "Capacity of the ring carrying log rows from the loop to the writer thread (at most 256 MiB of rows: about 10^6).");
}

template <class V>
void visit(Config::Hardware& h, V& v) {
  v.field("hardware.udp.host", h.udp.host, "", "IPv4 address of the robot or simulator (udp hardware): a unicast address in dotted decimal; names such as localhost are not resolved.");
  v.field("hardware.udp.port", h.udp.port, "", "Its UDP port (cadapt run --port overrides).");
  v.field("hardware.udp.timeout", h.udp.timeout, "s", "Longest wait for the state reply at the start of a period, at most realtime.period; a missed reply is a fault.");
  v.field("hardware.udp.max_missed", h.udp.max_missed, "", "Consecutive missed replies tolerated (the measurement is held); one more trips the supervisor.");
  v.field("hardware.comedi.device", h.comedi.device, "", "Comedi device file of the DAQ card.");
  v.field("hardware.comedi.ao_subdevice", h.comedi.ao_subdevice, "", "Analog-output sub-device (torque commands), 0..255.");
  v.field("hardware.comedi.ao_range", h.comedi.ao_range, "", "Analog-output range index (comedi_get_range), 0..255.");
  v.field("hardware.comedi.counter_subdevice", h.comedi.counter_subdevice, "", "Encoder-counter sub-device (joint positions), 0..255, not the analog-output one.");
  v.field("hardware.comedi.ao_channels", h.comedi.ao_channels, Size::kJoints, "", "Analog-output channel of each joint.");
  v.field("hardware.comedi.counter_channels", h.comedi.counter_channels, Size::kJoints, "", "Counter channel of each joint.");
  v.field("hardware.comedi.volts_per_nm", h.comedi.volts_per_nm, Size::kJoints, "V/(N m)", "Amplifier scaling: output volts per commanded N m (sign included), non-zero.");
  v.field("hardware.comedi.counts_per_rev", h.comedi.counts_per_rev, Size::kJoints, "counts/rev", "Encoder counts per joint revolution as the counter counts them (after quadrature decoding).");
  v.field("hardware.comedi.encoder_sign", h.comedi.encoder_sign, Size::kJoints, "", "+1 or -1 per joint: direction of the counter relative to q.");
  v.field("hardware.comedi.counter_bits", h.comedi.counter_bits, "bits", "Width of the hardware counters (wrap-around is unwrapped).");
}

/// Every key of the configuration, in file order (the writer needs each section's keys together).
template <class V>
void visit(Config& c, V& v) {
  visit(c.scenario, v);
  visit(c.simulation, v);
  visit(c.robot, v);
  visit(c.plant, v);
  visit(c.sensors, v);
  visit(c.controller, v);
  visit(c.trajectory, v);
  visit(c.log, v);
  visit(c.safety, v);
  v.field("faults", c.faults, "", "Injected faults, e.g. [{type: nan, joint: 1, at: 2.0}] (docs/safety.md).");
  visit(c.realtime, v);
  visit(c.hardware, v);
}
// clang-format on

/// A dotted path split at its dots.
inline std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::string seg;
  for (const char ch : path) {
    if (ch == '.') {
      out.push_back(seg);
      seg.clear();
    } else {
      seg += ch;
    }
  }
  out.push_back(seg);
  return out;
}

/// Collects the per-joint and per-parameter keys of a configuration or a section, in file order.
struct SizedKeys {
  struct Key {
    std::string path;
    Size size;
    Vec* vec = nullptr;  ///< The field, if a vector.
    Mat* mat = nullptr;  ///< The field, if a matrix.
    /// Left empty (derived from the robot): no values at all; a matrix of 1 x 0 is a wrong size.
    bool empty() const { return vec ? vec->size() == 0 : mat->rows() == 0 && mat->cols() == 0; }
  };
  std::vector<Key> keys;

  template <class T>
  void field(const std::string&, T&, const char*, const char*) {}
  void field(const std::string& p, Vec& x, Size s, const char*, const char*) {
    keys.push_back({p, s, &x, nullptr});
  }
  void field(const std::string& p, Mat& x, Size s, const char*, const char*) {
    keys.push_back({p, s, nullptr, &x});
  }
  template <class E>
  void choice(const std::string&, E&, const char*) {}
};

/// The per-joint and per-parameter keys of `section` (a Config or one of its sections). The
/// pointers write into `section`; a caller with a const section only reads through them (as
/// Drake's YAML writer visits a const struct).
template <class S>
std::vector<SizedKeys::Key> sized_keys(const S& section) {
  SizedKeys k;
  visit(const_cast<S&>(section), k);
  return k.keys;
}

}  // namespace cadapt::detail
