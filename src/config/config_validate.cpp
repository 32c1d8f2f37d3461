// Validation, one function per section: first the sizes of its vectors and matrices (from the
// key list, config_visit.hpp, against the model's n and p), then its ranges and consistency.
// Each error is a ConfigError naming the key; the reader prefixes where the value came from.

#include "config/config_validate.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>

#include "cadapt/config/factory.hpp"
#include "cadapt/control/swapping_filter.hpp"
#include "cadapt/control/trajectory.hpp"
#include "cadapt/model/urdf.hpp"
#include "config/config_bounds.hpp"

namespace cadapt {
namespace detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

// --- checks of one value ---------------------------------------------------------------------

void positive(double v, const std::string& key) {
  if (!(v > 0.0))
    throw ConfigError(key, fmt::format("{}: expected a number > 0, found {}", key, v));
}
void nonnegative(double v, const std::string& key) {
  if (!(v >= 0.0))
    throw ConfigError(key, fmt::format("{}: expected a number >= 0, found {}", key, v));
}
void all_positive(const Vec& v, const std::string& key) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!(v[i] > 0.0)) {
      throw ConfigError(key, fmt::format("{}[{}]: expected a number > 0, found {}", key, i, v[i]));
    }
  }
}
void all_nonnegative(const Vec& v, const std::string& key) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!(v[i] >= 0.0)) {
      throw ConfigError(key, fmt::format("{}[{}]: expected a number >= 0, found {}", key, i, v[i]));
    }
  }
}
void int_in(int v, int lo, int hi, const char* key) {
  if (v < lo || v > hi) {
    throw ConfigError(key,
                      fmt::format("{}: expected an integer in [{}, {}], found {}", key, lo, hi, v));
  }
}
void int_at_least_one(int v, const char* key) {
  if (v < 1) throw ConfigError(key, fmt::format("{}: expected an integer >= 1, found {}", key, v));
}
// Upper bounds `hi` (named by `key`) against their lower bounds `lo` (same size): hi >= lo, or
// hi > lo if `strict`.
void ordered(const Vec& lo, const Vec& hi, const std::string& key, bool strict) {
  for (Eigen::Index i = 0; i < lo.size(); ++i) {
    if (!(strict ? hi[i] > lo[i] : hi[i] >= lo[i])) {
      throw ConfigError(key, fmt::format("{}[{}]: expected a bound {} the lower bound {}, found {}",
                                         key, i, strict ? ">" : ">=", lo[i], hi[i]));
    }
  }
}
// A square matrix (its size already checked) that is symmetric positive definite.
void spd(const Mat& m, const std::string& key) {
  const auto show = [&m] {
    std::string s = "[";
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      s += i ? ", [" : "[";
      for (Eigen::Index j = 0; j < m.cols(); ++j)
        s += fmt::format("{}{:g}", j ? ", " : "", m(i, j));
      s += "]";
    }
    return s + "]";
  };
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    throw ConfigError(key, fmt::format("{}: expected a symmetric matrix, found {}", key, show()));
  }
  Eigen::LLT<Mat> llt(m);
  if (llt.info() != Eigen::Success) {
    const double lo =
        Eigen::SelfAdjointEigenSolver<Mat>(m, Eigen::EigenvaluesOnly).eigenvalues()[0];
    throw ConfigError(key, fmt::format("{}: expected a positive definite matrix, found {} "
                                       "(smallest eigenvalue {:g})",
                                       key, show(), lo));
  }
}

// "one per joint: a, b, c" (the joints' names), or "one per parameter".
std::string one_per(Size size, const Dims& d) {
  if (size == Size::kParameters || d.joints.empty()) {
    return size == Size::kJoints ? "one per joint" : "one per parameter";
  }
  std::string s = "one per joint: ";
  for (std::size_t i = 0; i < d.joints.size(); ++i) s += (i ? ", " : "") + d.joints[i];
  return s;
}

// Every vector and matrix of `section` has the size the model gives its key.
template <class S>
void check_sizes(const S& section, const Dims& d) {
  for (const auto& k : sized_keys(section)) {
    const long want = d.of(k.size);
    if (k.vec && k.vec->size() != want) {
      throw ConfigError(k.path, fmt::format("{}: expected {} values ({}), found {}", k.path, want,
                                            one_per(k.size, d), k.vec->size()));
    }
    if (k.mat && (k.mat->rows() != want || k.mat->cols() != want)) {
      throw ConfigError(k.path, fmt::format("{}: expected a {}x{} matrix (or {} diagonal values, "
                                            "{}), found {}x{}",
                                            k.path, want, want, want, one_per(k.size, d),
                                            k.mat->rows(), k.mat->cols()));
    }
  }
}

// --- one function per section ----------------------------------------------------------------

void validate(const Config::Simulation& s) {
  positive(s.duration, "simulation.duration");
  positive(s.sample_time, "simulation.sample_time");
  positive(s.pe_window, "simulation.pe_window");
  int_at_least_one(s.substeps, "simulation.substeps");
  if (s.sample_time > s.duration) {
    throw ConfigError("simulation.sample_time",
                      fmt::format("simulation.sample_time: expected at most simulation.duration "
                                  "({} s), found {} s",
                                  s.duration, s.sample_time));
  }
}

void validate(const Config::Robot& r, const Dims& d) {
  validate_robot_parameters(r);
  check_sizes(r, d);
  all_positive(r.torque_limits, "robot.torque_limits");
}

void validate(const Config::Plant::Friction& f) {
  all_nonnegative(f.coulomb_pos, "plant.friction.coulomb_pos");
  all_nonnegative(f.coulomb_neg, "plant.friction.coulomb_neg");
  all_nonnegative(f.viscous, "plant.friction.viscous");
  positive(f.tanh_slope, "plant.friction.tanh_slope");
  all_nonnegative(f.static_level, "plant.friction.static_level");
  all_positive(f.stribeck_velocity, "plant.friction.stribeck_velocity");
  positive(f.stribeck_exponent, "plant.friction.stribeck_exponent");
  all_positive(f.lugre_sigma0, "plant.friction.lugre_sigma0");
  all_nonnegative(f.lugre_sigma1, "plant.friction.lugre_sigma1");
  all_nonnegative(f.sigmoid_phi1, "plant.friction.sigmoid_phi1");
  all_positive(f.sigmoid_phi2, "plant.friction.sigmoid_phi2");
  if (!(f.variation.factor >= 0.0)) {
    throw ConfigError("plant.friction.variation.factor",
                      fmt::format("plant.friction.variation.factor: expected a number >= 0, "
                                  "found {}",
                                  f.variation.factor));
  }
}

void validate(const Config::Plant& p, const Config::Robot& robot, const Dims& d) {
  check_sizes(p, d);
  const bool mujoco = p.backend == Config::Plant::Backend::kMujoco;
  const std::string found = fmt::format(" (found backend '{}')", to_string(p.backend));
  if (p.mujoco_integrator != Config::Plant::Integrator::kRK4 && !mujoco) {
    throw ConfigError("plant.mujoco_integrator",
                      "plant.mujoco_integrator: only used with plant.backend: mujoco" + found);
  }
  if (!p.model_file.empty() && !mujoco) {
    throw ConfigError("plant.model_file",
                      "plant.model_file: only used with plant.backend: mujoco" + found);
  }
  if (!(p.payload.mass >= 0.0) || !(robot.m2 + p.payload.mass > 0.0)) {
    throw ConfigError(
        "plant.payload.mass",
        fmt::format("plant.payload.mass: expected a number >= 0, found {}", p.payload.mass));
  }
  if (!std::isfinite(p.payload.at)) {
    throw ConfigError("plant.payload.at", "plant.payload.at: expected a finite number");
  }
  validate(p.friction);
}

void validate(const Config::Sensors& s, const Dims& d) {
  check_sizes(s, d);
  all_positive(s.encoder_counts, "sensors.encoder_counts");
  positive(s.velocity_cutoff, "sensors.velocity_cutoff");
}

// λ_f within what the filter's discretization represents at the control period (and so at every
// log of it identify reads; swapping_filter.hpp): λ_f T_s in [kFilterRateMin, kFilterRateMax].
void filter_bandwidth(double lambda_f, double sample_time) {
  const char* key = "controller.gains.lambda_f";
  positive(lambda_f, key);
  // A sample time below limits::kSampleTimeMin is refused by name (validate_bounds), not here.
  if (sample_time < limits::kSampleTimeMin) return;
  const double lo = kFilterRateMin / sample_time, hi = kFilterRateMax / sample_time;
  if (!(lambda_f >= lo && lambda_f <= hi)) {
    throw ConfigError(
        key, fmt::format("{}: expected a bandwidth in [{:.4g}, {:.4g}] rad/s at "
                         "simulation.sample_time {:g} s (lambda_f T_s from {:g} to "
                         "{:g}: the range the discrete filter represents), found "
                         "{:g}",
                         key, lo, hi, sample_time, kFilterRateMin, kFilterRateMax, lambda_f));
  }
}

// A number in [lo, hi] (open at lo if `open_lo`), finite.
void within(double v, double lo, double hi, bool open_lo, const std::string& key,
            const std::string& what = "") {
  if (std::isfinite(v) && v <= hi && (open_lo ? v > lo : v >= lo)) return;
  throw ConfigError(key, fmt::format("{}: expected a number {} {:g} and <= {:g}{}, found {}", key,
                                     open_lo ? ">" : ">=", lo, hi, what, v));
}

// controller.adaptation and its keys (docs/theory.md §6.8), checked whatever the law.
void adaptation(const Config::Controller& c, double sample_time) {
  using Type = Config::Controller::Type;
  const auto& ls = c.least_squares;
  const auto& mem = c.memory;
  const double ts = sample_time > 0.0 ? sample_time : 1.0;
  const std::string per_period = fmt::format(" (0.1 / simulation.sample_time)");
  within(ls.forgetting, 0.0, 0.1 / ts, false, "controller.least_squares.forgetting", per_period);
  within(ls.gain_bound, 0.0, 1e12, true, "controller.least_squares.gain_bound");
  within(ls.initial_gain, 0.0, 1e12, true, "controller.least_squares.initial_gain");
  within(ls.prediction_weight, 0.0, 1e6, true, "controller.least_squares.prediction_weight");
  within(mem.forgetting, 0.0, 0.1 / ts, true, "controller.memory.forgetting", per_period);
  within(mem.weight, 0.0, 1e6, false, "controller.memory.weight");
  const bool composite = c.type == Type::kCompositeFriction || c.type == Type::kComposite;
  if (composite && c.adaptation != Config::Controller::Adaptation::kGradient &&
      c.update == Config::Controller::Update::kEuler) {
    throw ConfigError("controller.update",
                      fmt::format("controller.update: euler applies to controller.adaptation "
                                  "gradient only (found controller.adaptation {}; its "
                                  "discretization is its own, docs/theory.md §6.8)",
                                  to_string(c.adaptation)));
  }
}

void validate(const Config::Controller& c, const Dims& d, double sample_time) {
  check_sizes(c, d);
  const auto& g = c.gains;
  positive(c.tanh_slope, "controller.tanh_slope");
  filter_bandwidth(g.lambda_f, sample_time);
  for (const auto& [m, key] : {std::pair{&g.Lambda, "controller.gains.Lambda"},
                               {&g.K_D, "controller.gains.K_D"},
                               {&g.Gamma1, "controller.gains.Gamma1"},
                               {&g.kappa, "controller.gains.kappa"},
                               {&g.Gamma2, "controller.gains.Gamma2"},
                               {&g.Gamma3, "controller.gains.Gamma3"},
                               {&g.Kp, "controller.gains.Kp"},
                               {&g.Kv, "controller.gains.Kv"},
                               {&g.Lambda_ct, "controller.gains.Lambda_ct"}}) {
    spd(*m, key);
  }
  nonnegative(c.dead_zone, "controller.dead_zone");
  adaptation(c, sample_time);
  if (!(c.model_error > -1.0)) {
    throw ConfigError(
        "controller.model_error",
        fmt::format("controller.model_error: expected a number > -1, found {}", c.model_error));
  }
  nonnegative(c.initial.nominal_error, "controller.initial.nominal_error");
  const auto& pr = c.projection;
  ordered(pr.theta_min, pr.theta_max, "controller.projection.theta_max", false);
  ordered(pr.fc_min, pr.fc_max, "controller.projection.fc_max", false);
  ordered(pr.fv_min, pr.fv_max, "controller.projection.fv_max", false);
}

// The trajectory within the joints' URDF limits (docs/theory.md §7.1: the multisine's bounds over
// all t, so that no run can cross them, whatever its duration).
void within_limits(const Config::Trajectory& t, const Vec& q0, const Dims& d) {
  if (d.limits.empty()) return;
  const TrajectoryBounds b = trajectory_bounds(trajectory_parameters(t, q0));
  for (std::size_t i = 0; i < d.limits.size(); ++i) {
    const JointLimits& l = d.limits[i];
    const auto k = static_cast<Eigen::Index>(i);
    const std::string& joint = d.joints[i];
    const auto crossed = [&](const char* key, const std::string& what) {
      throw ConfigError(key, fmt::format("{}: the trajectory of joint {} ({}) {} (from "
                                         "trajectory.b, c, d, omega, the multisine's "
                                         "c3, c5 and plant.initial_q; "
                                         "docs/theory.md §7.1)",
                                         key, i + 1, joint, what));
    };
    if (l.has_position && b.q_min[k] < l.lower) {
      crossed("trajectory.c",
              fmt::format("reaches {:.6g}, below its lower limit {:.6g}", b.q_min[k], l.lower));
    }
    if (l.has_position && b.q_max[k] > l.upper) {
      crossed("trajectory.c",
              fmt::format("reaches {:.6g}, above its upper limit {:.6g}", b.q_max[k], l.upper));
    }
    if (l.has_velocity && b.dq_max[k] > l.velocity) {
      crossed("trajectory.omega", fmt::format("may reach the speed {:.6g}, above its velocity "
                                              "limit {:.6g}",
                                              b.dq_max[k], l.velocity));
    }
  }
}

void validate(const Config::Trajectory& t, const Vec& q0, const Dims& d) {
  check_sizes(t, d);
  all_nonnegative(t.d, "trajectory.d");
  within_limits(t, q0, d);
}

// The damping action's loop, per period: τ = −D q̇_k held over T_s on q̈ = M(q)⁻¹ τ gives
// q̇_{k+1} = (I − T_s M⁻¹ D) q̇_k, stable while the eigenvalues of T_s M⁻¹ D (real, ≥ 0: it is
// similar to T_s D^½ M⁻¹ D^½) stay below 2. At most kDampingRate keeps half of that for the lag
// of the velocity estimate and for what the poses tried miss: every mode's speed then decays
// without reversing within a period (docs/safety.md, "How much damping"). Checked at the start
// q0 and at seeded random poses within the safety position range, where the supervisor lets
// the arm be (a revolute joint's inertia repeats every 2π: wider ranges are sampled over 2π).
constexpr double kDampingRate = 1.0;
constexpr int kDampingPoses = 64;

void damping_within_the_loop(const Config::Safety& sf, const Dims& d, double sample_time,
                             const Vec& q0) {
  if (!d.model || sf.damping.size() != d.n || sf.damping.isZero(0.0)) return;
  const RobotModel& model = *d.model;
  const Vec root = sf.damping.cwiseSqrt();
  std::mt19937 rng(20251222u);  // its outputs are the standard's: the same poses everywhere
  const auto unit = [&rng] { return static_cast<double>(rng()) / 4294967296.0; };
  Vec q = q0, worst_q = q0;
  double worst = 0.0;
  Vec worst_diag = Vec::Zero(d.n);
  for (int k = 0; k <= kDampingPoses; ++k) {
    if (k > 0) {
      for (long i = 0; i < d.n; ++i) {
        double lo = sf.position_min[i], width = sf.position_max[i] - lo;
        if (!(width <= 2.0 * kPi)) {
          lo = std::isfinite(lo + width) ? lo + 0.5 * width - kPi : -kPi;
          width = 2.0 * kPi;
        }
        q[i] = lo + width * unit();
      }
    }
    const Mat M = mass_matrix(model, q);
    const Eigen::LLT<Mat> llt(M);
    if (llt.info() != Eigen::Success) continue;  // the robot's own checks speak for M
    const Mat Minv = llt.solve(Mat::Identity(d.n, d.n));
    const Mat S = sample_time * root.asDiagonal() * Minv * root.asDiagonal();
    const double top =
        Eigen::SelfAdjointEigenSolver<Mat>(S, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    if (top > worst) {
      worst = top;
      worst_q = q;
      worst_diag = Minv.diagonal();
    }
  }
  if (worst <= kDampingRate) return;
  // The joint that contributes most; alone it may have D_i ≤ kDampingRate / (T_s (M⁻¹)_ii).
  Eigen::Index j = 0;
  (sf.damping.cwiseProduct(worst_diag)).maxCoeff(&j);
  std::string pose, list;
  for (long i = 0; i < d.n; ++i) {
    pose += fmt::format("{}{:.4g}", i ? ", " : "", worst_q[i]);
    list += fmt::format("{}{:g}", i ? ", " : "", sf.damping[i]);
  }
  const std::string joint =
      static_cast<std::size_t>(j) < d.joints.size() ? " (" + d.joints[j] + ")" : "";
  throw ConfigError(
      "safety.damping",
      fmt::format("safety.damping: [{}] N m s/rad: the damping action tau = -D dq, held over "
                  "simulation.sample_time {:g} s, needs the eigenvalues of T_s M(q)^-1 D at most "
                  "{:g} (half the discrete loop's stability limit 2; docs/safety.md); at q = [{}] "
                  "they reach {:.3g}; joint {}{} alone may have at most {:.4g}",
                  list, sample_time, kDampingRate, pose, worst, j + 1, joint,
                  kDampingRate / (sample_time * worst_diag[j])));
}

void validate(const Config::Safety& sf, const Dims& d) {
  check_sizes(sf, d);
  ordered(sf.position_min, sf.position_max, "safety.position_max", true);
  ordered(sf.theta_min, sf.theta_max, "safety.theta_max", false);
  ordered(sf.fc_min, sf.fc_max, "safety.fc_max", false);
  ordered(sf.fv_min, sf.fv_max, "safety.fv_max", false);
  all_positive(sf.velocity_max, "safety.velocity_max");
  all_positive(sf.max_position_step, "safety.max_position_step");
  all_positive(sf.max_tracking_error, "safety.max_tracking_error");
  all_nonnegative(sf.damping, "safety.damping");
  nonnegative(sf.hold_time, "safety.hold_time");
}

void validate(const Config::Safety& sf, const Dims& d, double sample_time, const Vec& q0) {
  validate(sf, d);
  damping_within_the_loop(sf, d, sample_time, q0);
}

void validate(const std::vector<Config::Fault>& faults, const Dims& d) {
  using Type = Config::Fault::Type;
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const auto& f = faults[i];
    const std::string key = fmt::format("faults[{}]", i);
    if (f.joint < 1 || f.joint > d.n) {
      throw ConfigError(key + ".joint", fmt::format("{}.joint: expected a joint 1..{}, found {}",
                                                    key, d.n, f.joint));
    }
    if (!(f.at >= 0.0)) {
      throw ConfigError(key + ".at",
                        fmt::format("{}.at: expected a time >= 0, found {}", key, f.at));
    }
    if (f.type == Type::kNoise && !(f.stddev > 0.0)) {
      throw ConfigError(key + ".std", fmt::format("{}.std: expected a standard deviation > 0 for a "
                                                  "noise fault, found {}",
                                                  key, f.stddev));
    }
    if (f.type == Type::kGlitch && f.magnitude == 0.0) {
      throw ConfigError(
          key + ".magnitude",
          fmt::format("{}.magnitude: expected a non-zero jump [rad] for a glitch", key));
    }
  }
}

void validate(const Config::Realtime& rt) {
  positive(rt.period, "realtime.period");
  int_in(rt.priority, 0, 99, "realtime.priority");
  int_in(rt.cpu, -1, 4095, "realtime.cpu");
  int_in(rt.log_ring, 16, 1 << 24, "realtime.log_ring");
}

// hardware.udp.host: a unicast IPv4 address in dotted decimal, checked here so that `config`
// refuses what `run` could not use. No name is resolved: a DNS lookup has no place before a
// real-time run, and its answer could differ between the check and the run.
void ipv4_unicast(const std::string& host, const char* key) {
  in_addr a{};
  const auto bad = [&](const char* why) {
    throw ConfigError(key, fmt::format("{}: expected a unicast IPv4 address in dotted decimal "
                                       "(e.g. 127.0.0.1; names such as localhost are not "
                                       "resolved), found '{}'{}",
                                       key, host, why));
  };
  if (::inet_pton(AF_INET, host.c_str(), &a) != 1) bad("");
  const std::uint32_t first = ntohl(a.s_addr) >> 24;
  if (first == 0) bad(" (0.x.x.x is no host)");
  if (first >= 224) bad(" (multicast, reserved or broadcast)");
}

// Comedi channel numbers (one per joint): integers that CR_PACK's 16 bits hold, each once (two
// joints on one output would add their torques; on one counter, read the same encoder).
void comedi_channels(const Vec& v, const char* key) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!(v[i] >= 0.0 && v[i] <= 65535.0 && v[i] == std::floor(v[i]))) {
      throw ConfigError(key, fmt::format("{}[{}]: expected a channel number, an integer in "
                                         "[0, 65535], found {}",
                                         key, i, v[i]));
    }
    for (Eigen::Index j = 0; j < i; ++j) {
      if (v[j] == v[i]) {
        throw ConfigError(key, fmt::format("{}: channel {} is given to joints {} and {}; expected "
                                           "one channel per joint",
                                           key, v[i], j + 1, i + 1));
      }
    }
  }
}

void validate(const Config::Hardware& h, const Config::Realtime& rt, const Dims& d) {
  check_sizes(h, d);
  ipv4_unicast(h.udp.host, "hardware.udp.host");
  int_in(h.udp.port, 0, 65535, "hardware.udp.port");
  // The reply to a period's command is due by the next period; waiting longer only delays that
  // period's command (an overrun) and the supervisor's stop, and keeps a signal waiting.
  if (!(h.udp.timeout > 0.0 && h.udp.timeout <= rt.period)) {
    throw ConfigError("hardware.udp.timeout",
                      fmt::format("hardware.udp.timeout: expected a time in (0, realtime.period = "
                                  "{} s] (a reply later than one period is a missed reply), "
                                  "found {}",
                                  rt.period, h.udp.timeout));
  }
  int_in(h.udp.max_missed, 0, 1000000, "hardware.udp.max_missed");
  const auto& c = h.comedi;
  int_in(c.ao_subdevice, 0, 255, "hardware.comedi.ao_subdevice");
  int_in(c.counter_subdevice, 0, 255, "hardware.comedi.counter_subdevice");
  if (c.counter_subdevice == c.ao_subdevice) {
    throw ConfigError("hardware.comedi.counter_subdevice",
                      fmt::format("hardware.comedi.counter_subdevice: expected another sub-device "
                                  "than hardware.comedi.ao_subdevice, found {} for both",
                                  c.ao_subdevice));
  }
  int_in(c.ao_range, 0, 255, "hardware.comedi.ao_range");
  comedi_channels(c.ao_channels, "hardware.comedi.ao_channels");
  comedi_channels(c.counter_channels, "hardware.comedi.counter_channels");
  for (Eigen::Index i = 0; i < c.volts_per_nm.size(); ++i) {
    if (c.volts_per_nm[i] == 0.0) {
      throw ConfigError("hardware.comedi.volts_per_nm",
                        fmt::format("hardware.comedi.volts_per_nm[{}]: expected a non-zero "
                                    "scaling (joint {} could not be driven), found 0",
                                    i, i + 1));
    }
  }
  all_positive(c.counts_per_rev, "hardware.comedi.counts_per_rev");
  for (Eigen::Index i = 0; i < c.encoder_sign.size(); ++i) {
    if (c.encoder_sign[i] != 1.0 && c.encoder_sign[i] != -1.0) {
      throw ConfigError("hardware.comedi.encoder_sign",
                        fmt::format("hardware.comedi.encoder_sign[{}]: expected 1 or -1, found {}",
                                    i, c.encoder_sign[i]));
    }
  }
  int_in(c.counter_bits, 8, 32, "hardware.comedi.counter_bits");
}

}  // namespace

void validate_robot_parameters(const Config::Robot& r) {
  for (const auto& [v, key] : {std::pair{r.l1, "robot.l1"},
                               {r.l2, "robot.l2"},
                               {r.m1, "robot.m1"},
                               {r.m2, "robot.m2"},
                               {r.I1, "robot.I1"},
                               {r.I2, "robot.I2"}}) {
    positive(v, key);
  }
  // The range a URDF link's mass and inertia are held to (urdf.hpp): beyond it M(q) and the
  // gains derived from it leave double precision.
  for (const auto& [v, key] : {std::pair{r.m1, "robot.m1"}, {r.m2, "robot.m2"}}) {
    if (!(v >= kLinkMassMin && v <= kLinkMassMax)) {
      throw ConfigError(key, fmt::format("{}: expected a mass in [{:g}, {:g}] kg, found {:g}", key,
                                         kLinkMassMin, kLinkMassMax, v));
    }
  }
  for (const auto& [v, key] : {std::pair{r.I1, "robot.I1"}, {r.I2, "robot.I2"}}) {
    if (!(v <= kLinkInertiaMax)) {
      throw ConfigError(key, fmt::format("{}: expected an inertia of at most {:g} kg m^2, found "
                                         "{:g}",
                                         key, kLinkInertiaMax, v));
    }
  }
  nonnegative(r.lc1, "robot.lc1");
  nonnegative(r.lc2, "robot.lc2");
  nonnegative(r.gravity, "robot.gravity");
}

void validate(const Config& c, const Dims& d) {
  validate(c.simulation);
  validate(c.robot, d);
  validate(c.plant, c.robot, d);
  validate(c.sensors, d);
  validate(c.controller, d, c.simulation.sample_time);
  validate(c.trajectory, c.plant.initial_q, d);
  int_at_least_one(c.log.decimation, "log.decimation");
  validate(c.safety, d, c.simulation.sample_time, c.plant.initial_q);
  validate(c.faults, d);
  validate(c.realtime);
  validate(c.hardware, c.realtime, d);
  validate_bounds(c, d.n, d.p);
}

}  // namespace detail

void validate(const Config& config) {
  Config c = config;
  const Robot robot = make_robot(c);
  resolve(c, robot);
  detail::validate(c, detail::dims_of(robot));
}

}  // namespace cadapt
