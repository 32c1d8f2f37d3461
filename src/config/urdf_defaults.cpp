// The defaults of a URDF arm (docs/theory.md §10.9): every per-joint and per-parameter key
// derived from the arm's limits, its inertia at home and its regressor along the trajectory.

#include "config/urdf_defaults.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "cadapt/control/trajectory.hpp"
#include "cadapt/model/friction.hpp"
#include "config/urdf_startup.hpp"

namespace cadapt::detail {
namespace {

using std::numbers::pi;

constexpr double kMargin = 0.8;  // the defaults use 80 % of every URDF limit
// The trajectory's peak speed: at most 60 % of each velocity limit (80 % stopped 21 of 200
// random arms on the velocity limit, 60 % 12, 50 % 13; docs/arms.md).
constexpr double kSpeedShare = 0.6;
// ω_D = 0.2 / T_s [1/s] (200/s at 1 kHz; on the Panda 400/s tracks better still, 800/s
// diverges) -- raised, up to 0.4 / T_s, where the start-up needs it: the fall must stay within
// half of joint i's velocity limit, or the supervisor trips on it in the first milliseconds.
double damping_rate(double sample_time, const Vec& fall_unit, const Vec& velocity) {
  const double needed = 2.0 * (fall_unit.array() / velocity.array()).maxCoeff();
  return std::clamp(needed, 0.2 / sample_time, 0.4 / sample_time);
}
// Λ = kLambdaShare · 0.2 / T_s (20/s at 1 kHz): the position loop's corner a tenth of the
// damping's, so that a disturbance d leaves e ≈ d / (ω_D Λ M) (docs/theory.md §10.9).
constexpr double kLambdaShare = 0.1;
// The largest ω_D, 0.4 / T_s: the rate at which the Panda still tracked at home (800/s diverges).
constexpr double kRateCap = 0.4;
// The fastest mode K_D = ω_D M̄ may have along the trajectory, 0.7 / T_s: the Panda tracks with
// its modes up to 692/s, and a cap of 0.4 / T_s shrank its K_D (3 % worse on joints 1, 3, 5);
// scaling the whole K_D to 0.8 / T_s let 125 Hz oscillations stop random arms 9, 61 and 148 on
// the velocity limit after 2.5-9 s, shrinking M̄ to 0.7 / T_s does not (docs/arms.md).
constexpr double kModeCap = 0.7;
// The safety damping's largest T_s eig(D^½ M(q)⁻¹ D^½) over the poses: half the validator's 1.
constexpr double kDampingStep = 0.5;
constexpr double kHomeLoad = 0.8;    // = kMargin: the trajectory needs at most 80 % of an effort
constexpr double kFallMargin = 1.5;  // safety.velocity_max ≥ 1.5 × the start-up fall
// The start-up run's work bound (periods × RK4 substeps; the default 1 kHz with 10 substeps is
// 3000): beyond it the run is skipped and the bound-based thresholds stand, so that deriving the
// defaults never takes long whatever the configuration asks (validation judges the settings).
constexpr double kStartUpWorkMax = 1e6;
constexpr double kCoulombShare = 0.03;  // friction truth: F_C = 3 % of the effort limit
constexpr double kViscousShare = 0.01;  // F_v = 1 % of it per rad/s [s/rad]
constexpr int kSamples = 2000;          // trajectory samples for the effort check and Γ1
constexpr int kPathSamples = 200;       // trajectory samples for K_D's modes and the damping

// What the defaults need of one joint.
struct JointInfo {
  double home = 0.0;   // mid-range (0 without position limits)
  double lower = 0.0;  // position range the defaults keep to
  double upper = 0.0;
  double velocity = 0.0;   // the URDF's speed limit, or the fallback
  double effort = 0.0;     // the URDF's effort limit, or the fallback
  bool rotational = true;  // revolute or continuous
};

// What moving home did: gravity's largest share of an effort limit at the middle of the ranges
// and at the home chosen.
struct HomeLoad {
  double middle = 0.0, chosen = 0.0;            // gravity's share of an effort
  double need_middle = 0.0, need_chosen = 0.0;  // ω_D the start-up fall asks for there [1/s]
  bool moved = false;
};

std::vector<JointInfo> joint_info(const ChainArm& arm, double sample_time, std::vector<Vec>& poses,
                                  HomeLoad& load) {
  const ChainModel& chain = arm.chain();
  const int n = chain.num_joints();
  std::vector<JointInfo> out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const ChainJoint& j = chain.joint(i);
    JointInfo& o = out[static_cast<std::size_t>(i)];
    o.rotational = j.type != JointType::prismatic;
    if (j.limits.has_position) {
      o.lower = j.limits.lower;
      o.upper = j.limits.upper;
    } else {  // continuous joint (or an unlimited slide): a range of ±2π (±1 m) around 0
      o.lower = o.rotational ? -2.0 * pi : -1.0;
      o.upper = -o.lower;
    }
    o.home = j.limits.has_position ? 0.5 * (o.lower + o.upper) : 0.0;
    o.velocity = j.limits.has_velocity ? j.limits.velocity : (o.rotational ? 2.0 : 0.5);
    o.effort = j.limits.has_effort ? j.limits.effort : 0.0;
  }
  // Effort limits the URDF lacks: twice the largest gravity torque over seeded random poses
  // within the limits, plus M_ii(home) times 10 rad/s², at least 1 N m.
  Vec home(n);
  for (int i = 0; i < n; ++i) home[i] = out[static_cast<std::size_t>(i)].home;
  const Mat M = mass_matrix(arm, home);
  Vec gmax = Vec::Zero(n);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto uniform = [&state] {  // splitmix64: the same poses on every platform
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  for (int k = 0; k < 64; ++k) {
    Vec q(n);
    for (int i = 0; i < n; ++i) {
      const auto& o = out[static_cast<std::size_t>(i)];
      q[i] = o.lower + (o.upper - o.lower) * uniform();
    }
    gmax = gmax.cwiseMax(gravity(arm, q).cwiseAbs());
    poses.push_back(q);
  }
  for (int i = 0; i < n; ++i) {
    auto& o = out[static_cast<std::size_t>(i)];
    if (o.effort <= 0.0) o.effort = std::max(1.0, 2.0 * gmax[i] + 10.0 * M(i, i));
  }
  // Home where gravity leaves the effort limits room and the damping can hold the start-up
  // fall: the middle of the ranges, unless holding the arm there takes more than kHomeLoad of
  // some joint's effort, or the fall there needs ω_D above kRateCap / T_s (with K_D = ω_D M(q),
  // fall_per_rate); then, of 64 seeded poses within the middle half of the ranges (a quarter of
  // each range stays on either side for the trajectory) and the poses a descent of the potential
  // energy from the best of them passes (q ← q − h M(q)⁻¹ g(q) within that box: towards where
  // the arm hangs), the one whose larger ratio to its bound is the least.
  Vec effort(n), velocity(n), static_level(n), lo(n), hi(n);
  for (int i = 0; i < n; ++i) {
    const auto& o = out[static_cast<std::size_t>(i)];
    effort[i] = o.effort;
    velocity[i] = o.velocity;
    static_level[i] = 1.4 * 1.08 * kCoulombShare * o.effort;  // F_S+ of friction_defaults
    lo[i] = o.home - 0.25 * (o.upper - o.lower);
    hi[i] = o.home + 0.25 * (o.upper - o.lower);
  }
  const double cap = kRateCap / sample_time;
  struct Score {
    double share, need, worst;
  };
  const auto score = [&](const Vec& q) {
    const Vec g = gravity(arm, q);
    const Vec fall = fall_per_rate(mass_matrix(arm, q), g, static_level);
    const double share = (g.cwiseAbs().array() / effort.array()).maxCoeff();
    const double need = 2.0 * (fall.array() / velocity.array()).maxCoeff();
    return Score{share, need, std::max(share / kHomeLoad, need / cap)};
  };
  const Score middle = score(home);
  load.middle = load.chosen = middle.share;
  load.need_middle = load.need_chosen = middle.need;
  if (middle.worst > 1.0) {
    Vec best = home;
    Score top = middle;
    const auto consider = [&](const Vec& q) {
      const Score sc = score(q);
      if (sc.worst < top.worst) {
        top = sc;
        best = q;
      }
    };
    for (int k = 0; k < 64; ++k) {
      Vec q(n);
      for (int i = 0; i < n; ++i) q[i] = lo[i] + (hi[i] - lo[i]) * uniform();
      consider(q);
    }
    Vec q = best;
    for (int k = 0; k < 200; ++k) {
      const Vec step = mass_matrix(arm, q).ldlt().solve(gravity(arm, q));
      const double h = 0.02 / std::max(step.cwiseAbs().maxCoeff(), 1e-12);  // ≤ 0.02 rad a step
      q = (q - h * step).cwiseMax(lo).cwiseMin(hi);
      consider(q);
    }
    load.chosen = top.share;
    load.need_chosen = top.need;
    load.moved = true;
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)].home = best[i];
  }
  return out;
}

// The multisine within kMargin of the position range and kSpeedShare of the speed limits
// (b = q0 = home): amplitudes c_i
// from the range and the speed, base frequencies 1.5 · 1.5^(−i/(n−1)) rad/s (distinct, their
// ratios below 5/3 so that no harmonic ω, 3ω, 5ω of one joint meets another's).
SmoothMultisineParameters default_trajectory(const std::vector<JointInfo>& info, bool sine) {
  const auto n = static_cast<Eigen::Index>(info.size());
  SmoothMultisineParameters t;
  t.b = t.start = Vec(n);
  t.c = Vec::Ones(n);
  t.d = Vec::Constant(n, 0.3);
  t.omega = Vec(n);
  t.single_sine = sine;
  for (Eigen::Index i = 0; i < n; ++i) {
    t.b[i] = t.start[i] = info[static_cast<std::size_t>(i)].home;
    t.omega[i] =
        n > 1 ? 1.5 * std::pow(1.5, -static_cast<double>(i) / static_cast<double>(n - 1)) : 1.0;
  }
  const TrajectoryBounds unit = trajectory_bounds(t);  // c = 1: the bounds per unit amplitude
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& o = info[static_cast<std::size_t>(i)];
    const double room = std::min(o.upper - o.home, o.home - o.lower);
    t.c[i] = std::min(kMargin * room / (unit.q_max[i] - t.b[i]),
                      kSpeedShare * o.velocity / unit.dq_max[i]);
  }
  return t;
}

// The trajectory's keys the configuration sets (with the right size) replace the defaults'.
void take_set_keys(const Config& config, SmoothMultisineParameters& t) {
  const auto n = t.b.size();
  const auto take = [n](const Vec& from, Vec& to) {
    if (from.size() == n) to = from;
  };
  take(config.trajectory.b, t.b);
  take(config.trajectory.c, t.c);
  take(config.trajectory.d, t.d);
  take(config.trajectory.omega, t.omega);
  take(config.plant.initial_q, t.start);
}

// Along `traj` (kSamples points over the first clamp(duration, 20 s, 60 s): a shorter run has the
// gains of a 20 s one, whose trajectory has left its smooth start): the largest |τ_i| of the rigid
// body plus the friction levels `fc`, `fv`, and the mean over the samples of Σ_i Y_ik² / M_ii(home)
// for every column k of the regressor Y_SL(q_d, q̇_d, q̇_d, q̈_d).
struct Along {
  Vec tau_max;
  Vec column_energy;
};
Along along(const ChainArm& arm, const SmoothMultisineParameters& traj, double duration,
            const Vec& fc, const Vec& fv, const Vec& m_home) {
  const int n = arm.num_joints();
  const SmoothMultisineTrajectory trajectory(traj);
  TrajectoryPoint pt(n);
  const Vec beta = arm.parameters();
  Along a{Vec::Zero(n), Vec::Zero(arm.num_parameters())};
  const double span = std::clamp(duration, 20.0, 60.0);  // a short run keeps a 20 s run's gains
  for (int k = 0; k < kSamples; ++k) {
    trajectory.evaluate(span * (k + 0.5) / kSamples, pt);
    const Mat Y = regressor(arm, pt.q, pt.dq, pt.dq, pt.ddq);
    const Vec tau = (Y * beta).cwiseAbs() + fc + fv.cwiseProduct(pt.dq.cwiseAbs());
    a.tau_max = a.tau_max.cwiseMax(tau);
    a.column_energy +=
        (m_home.cwiseInverse().asDiagonal() * Y.cwiseAbs2()).colwise().sum().transpose() / kSamples;
  }
  return a;
}

void friction_defaults(Config& d, const Vec& effort, const Vec& m_home) {
  auto& f = d.plant.friction;
  const Vec fc = kCoulombShare * effort;
  f.coulomb_pos = 1.08 * fc;  // the twin's anisotropy, F_C+ / F_C− ≈ 7 / 6
  f.coulomb_neg = 0.92 * fc;
  f.viscous = kViscousShare * effort;
  f.static_level = 1.4 * fc;
  f.stribeck_velocity = Vec::Constant(effort.size(), 0.05);
  f.lugre_sigma0 = f.static_level / 1e-3;  // pre-sliding deflection F_S / σ0 = 1 mrad
  // Bristle damping ratio σ1 / (2 √(σ0 M_ii)) = 0.5.
  f.lugre_sigma1 = (f.lugre_sigma0.cwiseProduct(m_home)).cwiseSqrt();
  sigmoid_defaults(f);
}

// The Panda of models/panda.urdf: seven joints panda_joint1 … panda_joint7.
bool is_panda(const ChainModel& chain) {
  if (chain.num_joints() != 7) return false;
  for (int i = 0; i < 7; ++i) {
    if (chain.joint(i).name != "panda_joint" + std::to_string(i + 1)) return false;
  }
  return true;
}

// The loop's rates, relative to M(q_home) (docs/theory.md §10.9): K_D = ω_D M̄ (given) gives
// every mode the bandwidth ω_D at home however the joints are coupled (the Panda's joints 1 and 3
// are coaxial there) and at most kModeCap / T_s along the trajectory; the integral actions of the
// estimators (Γ1 Yᵀ s, Γ2 Y_Cᵀ s, Γ3 Y_vᵀ s) stay below ω_D²/16 per unit of inertia, a quarter of
// the critical value.
void gain_defaults(Config& d, const Vec& effort, const Mat& m_home, const Vec& energy,
                   const Mat& K_D) {
  auto& g = d.controller.gains;
  const auto n = effort.size();
  // The adaptation keeps the base rate 0.2 / T_s when the damping is raised for the start-up
  // (raising both stopped 10 of 200 random arms that had completed, docs/arms.md).
  const double rate = 0.2 / d.simulation.sample_time;
  const double integral = rate * rate / 16.0;  // [1/s²]
  g.Lambda = Vec::Constant(n, kLambdaShare * rate).asDiagonal();
  g.K_D = K_D;
  // Γ1 = 1 / (T_a E_k), E_k the mean over the trajectory of Σ_i Y_ik² / M_ii(home) (floored at
  // 10⁻⁶ of the largest), T_a = r / (n ω_D²/16): the mean of Σ_k Γ_kk Y_ik² / M_ii over the joints
  // is then ω_D²/16.
  const double r = static_cast<double>(energy.size());
  const double adapt_time = r / (static_cast<double>(n) * integral);
  const Vec e = energy.cwiseMax(1e-6 * energy.maxCoeff());
  g.Gamma1 = (1.0 / adapt_time) * e.cwiseInverse().asDiagonal();
  // κ = k M_ii(home)⁻¹: the prediction-error term Γ1 Wᵀ κ W then has the same mean rate on every
  // joint, k ω_D²/16, and k = 0.8 / (T_s ω_D²) keeps it at T_s · rate = 0.05, far within the
  // forward-Euler update's limit of 2 (docs/theory.md §6.5; the implicit update has none).
  const double k = 0.8 / (d.simulation.sample_time * rate * rate);
  g.kappa = (k * m_home.diagonal().cwiseInverse()).asDiagonal();
  const Vec cap = integral * m_home.diagonal();
  g.Gamma2 = (0.25 * effort).cwiseMin(cap).asDiagonal();  // the twin's Γ2 / τ_max on joint 1
  g.Gamma3 = (0.2 * effort).cwiseMin(cap).asDiagonal();   // and Γ3 / τ_max
  g.Kp = 400.0 * m_home;                                  // pd_gravity: ω = 20/s at home
  g.Kv = g.K_D;
  g.Lambda_ct = Vec::Constant(n, 20.0).asDiagonal();
}

// The start-up (θ̂(0) = 0, no gravity model yet): the arm falls under g(q_home) until the damping
// holds it, at most about fall_per_rate / ω_D [rad/s], and settles e_i ≈ that / Λ_i from q_d.
struct StartUp {
  Vec fall;   // peak speed [rad/s]
  Vec error;  // peak tracking error [rad]
  // And the start-up run (urdf_startup.cpp): its peak measured speed and error (empty: not run).
  Vec run_speed, run_error;
};

void safety_defaults(Config& d, const std::vector<JointInfo>& info, const StartUp& start,
                     double sample_time) {
  const auto n = static_cast<Eigen::Index>(info.size());
  auto& sf = d.safety;
  sf.position_min = sf.position_max = sf.velocity_max = Vec(n);
  sf.max_tracking_error = Vec(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& o = info[static_cast<std::size_t>(i)];
    sf.position_min[i] = o.lower;
    sf.position_max[i] = o.upper;
    // The URDF's limit, or 1.5 times the start-up fall where the damping cannot hold that
    // within the limit (ω_D at its cap): the supervisor must not trip on the transient that
    // the default controller itself causes before it has learnt gravity.
    // And 1.5 times the speed the start-up run reaches where that is more than the limit: the
    // bound misses what the adaptation does meanwhile (urdf_startup.cpp).
    const double run_speed = start.run_speed.size() ? start.run_speed[i] : 0.0;
    const double run_error = start.run_error.size() ? start.run_error[i] : 0.0;
    sf.velocity_max[i] = std::max(o.velocity, kFallMargin * std::max(start.fall[i], run_speed));
    // min(0.5, a quarter of the range), but at least twice the start-up error (the bound's and
    // the run's; and at most the range): a limit the start-up transient crosses would stop
    // every run.
    sf.max_tracking_error[i] =
        std::min(o.upper - o.lower, std::max(std::min(0.5, 0.25 * (o.upper - o.lower)),
                                             2.0 * std::max(start.error[i], run_error)));
  }
  sf.max_position_step = 5.0 * sample_time * sf.velocity_max;  // the twin: 5 · 10 rad/s · 1 ms
}

// How long the start-up run lasts: the fall settles over a few 1/Λ (50 ms at 1 kHz).
constexpr double kStartUpSpan = 0.3;  // [s]

// Runs the start-up (urdf_startup.cpp) of `config` with the defaults `d` where it leaves a key
// empty, and keeps its peaks in `start`. False if it could not run (a key the configuration sets
// with a wrong size: validation names it later) or diverged.
bool startup_run(const ChainArm& arm, const Config& config, const Config& d,
                 const SmoothMultisineParameters& traj, StartUp& start) {
  const double Ts = config.simulation.sample_time;
  const double span = std::min(kStartUpSpan, config.simulation.duration);
  if (!(Ts >= limits::kSampleTimeMin) || !(span > 0.0) || config.simulation.substeps < 1 ||
      !(span / Ts * config.simulation.substeps <= kStartUpWorkMax)) {
    return false;
  }
  try {
    const StartUpPeaks peaks = startup_peaks(arm, config, d, traj, span);
    if (!peaks.finite) return false;
    start.run_speed = peaks.speed;
    start.run_error = peaks.error;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// The damping action −D q̇ (diagonal): D_ii = 0.2 ω_D / (M⁻¹)_ii(q_home), the inertia joint i
// moves when the others are free (the twin's D is K_D / 5), then scaled down until
// T_s eig(D^½ M(q)⁻¹ D^½) ≤ kDampingStep at every pose of `poses`: the held action must decay
// every mode within a period wherever the supervisor lets the arm be (config validation checks
// the same at its own poses, at most 1). Returns the scale.
double damping_defaults(Config& d, const ChainArm& arm, const Mat& m_home,
                        const std::vector<Vec>& poses, double sample_time, double rate) {
  const Vec D = 0.2 * rate * m_home.inverse().diagonal().cwiseInverse();
  const Vec root = D.cwiseSqrt();
  double top = 0.0;
  for (const Vec& q : poses) {
    const Eigen::LLT<Mat> llt(mass_matrix(arm, q));
    if (llt.info() != Eigen::Success) continue;
    const Mat Minv = llt.solve(Mat::Identity(q.size(), q.size()));
    const Mat S = sample_time * root.asDiagonal() * Minv * root.asDiagonal();
    top = std::max(
        top,
        Eigen::SelfAdjointEigenSolver<Mat>(S, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff());
  }
  const double scale = top > kDampingStep ? kDampingStep / top : 1.0;
  d.safety.damping = scale * D;
  return scale;
}

// A few numbers of a vector, for the notes.
std::string list(const Vec& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{:.3g}", i ? ", " : "", v[i]);
  return s + "]";
}

// What the rules came to, for the notes.
struct Derived {
  double rate;     // ω_D [1/s]
  double needed;   // what the start-up fall asks of it [1/s]
  double shrink;   // the smallest eigenvalue of M(q_home)⁻¹ M̄
  double d_scale;  // safety.damping's scale for the poses
  int shrunk;      // times the amplitudes were scaled by 0.8 for the effort limits
  double Ts;
  HomeLoad load;
};

// Robot::derivations: per derived key, the rule (docs/theory.md §10.9) and its numbers.
void explain(std::map<std::string, std::string>& why, const Config& d,
             const std::vector<JointInfo>& info, const StartUp& start, const Derived& r) {
  const double base = 0.2 / r.Ts;
  const auto n = static_cast<Eigen::Index>(info.size());
  std::string raised;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& o = info[static_cast<std::size_t>(i)];
    if (d.safety.velocity_max[i] > o.velocity) {
      const double run = start.run_speed.size() ? start.run_speed[i] : 0.0;
      raised += fmt::format("{}{} (fall {:.3g} rad/s{}, limit {:.3g})", raised.empty() ? "" : ", ",
                            i + 1, start.fall[i],
                            run > start.fall[i] ? fmt::format(", start-up run {:.3g}", run) : "",
                            o.velocity);
    }
  }
  why["controller.gains.K_D"] = fmt::format(
      "omega_D M_bar, omega_D = {:.4g}/s: 0.2/T_s = {:.4g}/s, raised (up to 0.4/T_s) until the "
      "start-up fall (the largest over the sets S of joints still falling, the others held, of "
      "|M_bar_SS^-1 g_S| + |M_bar_SS^-1| min(F_S, |g|)) / omega_D is within half of every "
      "velocity limit{}; M_bar = M(q_home){}, so that every mode of M(q)^-1 K_D along the "
      "trajectory is at most 0.7/T_s = {:.4g}/s",
      r.rate, base, r.rate > base ? fmt::format(" (needs {:.4g}/s)", r.needed) : "",
      r.shrink < 1.0
          ? fmt::format(" shrunk in the directions in which M(q) is lighter than (omega_D T_s/0.7) "
                        "M(q_home) somewhere along the trajectory (smallest eigenvalue of "
                        "M(q_home)^-1 M_bar {:.3g})",
                        r.shrink)
          : " (no pose of the trajectory is that much lighter)",
      kModeCap / r.Ts);
  why["controller.gains.Lambda"] = fmt::format(
      "{:.4g}/s on every joint: a tenth of 0.2/T_s, the position loop's corner (tail error ~ "
      "disturbance / (omega_D Lambda M))",
      d.controller.gains.Lambda(0, 0));
  why["controller.gains.Gamma1"] =
      "1/(T_a E_k), E_k = the trajectory's mean of sum_i Y_ik^2/M_ii(q_home), T_a = 16 r/(n "
      "(0.2/T_s)^2): every base parameter adapts at a quarter of the critical integral action";
  why["controller.gains.Gamma2"] = "min(0.25 effort, (0.2/T_s)^2 M_ii(q_home)/16) per joint";
  why["controller.gains.Gamma3"] = "min(0.2 effort, (0.2/T_s)^2 M_ii(q_home)/16) per joint";
  why["controller.gains.kappa"] = fmt::format(
      "k/M_ii(q_home), k = 0.8/(T_s (0.2/T_s)^2) = {:.4g}: the prediction-error rate 0.05/T_s",
      0.8 / (r.Ts * base * base));
  why["controller.gains.Kp"] = "400 M(q_home) (pd_gravity: 20/s at home)";
  why["controller.gains.Kv"] = "K_D";
  why["controller.gains.Lambda_ct"] = "20 on every joint (the twin's)";
  const std::string home =
      r.load.moved
          ? fmt::format(
                "q_home: at the middle of the URDF ranges holding the arm takes {:.3g} of an "
                "effort limit (at most 0.8) and the start-up fall needs omega_D = {:.4g}/s (at "
                "most 0.4/T_s = {:.4g}/s); of 64 poses within the middle half of the ranges and "
                "a descent of the potential energy from the best of them, the one with the "
                "least larger ratio to its bound: {:.3g} of an effort, {:.4g}/s",
                r.load.middle, r.load.need_middle, 0.4 / r.Ts, r.load.chosen, r.load.need_chosen)
          : fmt::format(
                "q_home: the middle of each joint's URDF range (0 without one); holding the arm "
                "there takes {:.3g} of an effort limit at most (<= 0.8), the start-up fall needs "
                "omega_D = {:.4g}/s (<= 0.4/T_s)",
                r.load.middle, r.load.need_middle);
  why["plant.initial_q"] = home;
  why["trajectory.b"] = home;
  const std::string amp = fmt::format(
      "the largest amplitude within 80 % of the range and 60 % of the velocity limit{}",
      r.shrunk ? fmt::format(", then x 0.8^{} for the torque to stay within 80 % of the efforts",
                             r.shrunk)
               : " (the torque it needs is within 80 % of the efforts)");
  why["trajectory.c"] = why["trajectory.c3"] = why["trajectory.c5"] = amp;
  why["trajectory.omega"] = "1.5 * 1.5^(-(i-1)/(n-1)) rad/s: distinct, ratios below 5/3";
  why["trajectory.d"] = "0.3 (the twin's smooth start)";
  why["robot.torque_limits"] = "the URDF's efforts (without one: 2 max|g| + 10 M_ii, >= 1 N m)";
  why["safety.position_min"] = why["safety.position_max"] =
      "the URDF's limits (continuous: +-2 pi around 0)";
  why["safety.velocity_max"] =
      raised.empty()
          ? std::string("the URDF's velocity limits")
          : "the URDF's velocity limits, raised to 1.5 x the start-up fall (the damping "
            "rule's bound or the speed a run of the first 0.3 s reaches, the larger) on joint " +
                raised +
                ": the default controller's start-up transient (theta(0) = 0) crosses the limit";
  why["safety.max_tracking_error"] = fmt::format(
      "min(0.5, range/4), at least twice the start-up error: (the fall)/Lambda = {} "
      "rad, in a run of the first 0.3 s {} rad",
      list(start.error), start.run_error.size() ? list(start.run_error) : "-");
  why["safety.max_position_step"] = "5 T_s velocity_max";
  why["safety.damping"] = fmt::format(
      "0.2 omega_D/(M^-1)_ii(q_home){}: T_s eig(D^1/2 M(q)^-1 D^1/2) <= 0.5 at 64 poses, along "
      "the trajectory and at configuration validation's 64 poses",
      r.d_scale < 1.0 ? fmt::format(" x {:.3g}", r.d_scale) : "");
  const std::string box = "+-max(1e3, 10 |beta_k|): base parameters have either sign";
  why["controller.projection.theta_min"] = why["controller.projection.theta_max"] = box;
  why["safety.theta_min"] = why["safety.theta_max"] = box;
  why["plant.friction.coulomb_pos"] = "1.08 x 3 % of the effort (the twin's F_C+/F_C-)";
  why["plant.friction.coulomb_neg"] = "0.92 x 3 % of the effort";
  why["plant.friction.viscous"] = "1 % of the effort per rad/s";
  why["plant.friction.static_level"] = "1.4 F_C";
  why["plant.friction.lugre_sigma0"] = "F_S / 1 mrad";
  why["plant.friction.lugre_sigma1"] = "sqrt(sigma0 M_ii(q_home)): bristle damping ratio 0.5";
  why["sensors.encoder_counts"] = why["hardware.comedi.counts_per_rev"] = "2^20 per revolution";
  why["hardware.comedi.volts_per_nm"] = "10 V at the effort limit";
}

}  // namespace

Config urdf_defaults(const ChainArm& arm, const Config& config,
                     std::map<std::string, std::string>* why) {
  const int n = arm.num_joints();
  const int p = arm.num_parameters();
  const double Ts = config.simulation.sample_time;
  Config d;
  d.simulation.sample_time = Ts;  // read by gain_defaults
  size_only_defaults(d, n, p);
  std::vector<Vec> poses;  // seeded poses within the limits (the workspace)
  HomeLoad load;
  const std::vector<JointInfo> info = joint_info(arm, Ts, poses, load);
  Vec effort(n), home(n), velocity(n);
  for (int i = 0; i < n; ++i) {
    effort[i] = info[static_cast<std::size_t>(i)].effort;
    home[i] = info[static_cast<std::size_t>(i)].home;
    velocity[i] = info[static_cast<std::size_t>(i)].velocity;
  }
  const Mat M_home = mass_matrix(arm, home);
  const Vec m_home = M_home.diagonal();
  d.robot.torque_limits = effort;
  d.robot.armature = arm.chain().armature();
  friction_defaults(d, effort, m_home);
  if (is_panda(arm.chain())) {  // Gaz et al.'s identified sigmoid (docs/theory.md §7.8)
    const SigmoidFrictionParameters gaz = panda_sigmoid_friction_parameters();
    d.plant.friction.sigmoid_phi1 = gaz.phi1;
    d.plant.friction.sigmoid_phi2 = gaz.phi2;
    d.plant.friction.sigmoid_phi3 = gaz.phi3;
  }
  d.sensors.encoder_counts = Vec::Constant(n, 1048576.0);  // 2^20 counts per revolution

  // The trajectory, its amplitudes scaled down (by 0.8 at a time) until the torque it needs is
  // within kMargin of the effort limits.
  SmoothMultisineParameters traj =
      default_trajectory(info, config.trajectory.type == Config::Trajectory::Type::kSine);
  const Vec fc = kCoulombShare * effort, fv = kViscousShare * effort;
  Along a = along(arm, traj, config.simulation.duration, fc, fv, m_home);
  int shrunk = 0;
  for (; shrunk < 10 && (a.tau_max.array() > kMargin * effort.array()).any(); ++shrunk) {
    traj.c *= 0.8;
    a = along(arm, traj, config.simulation.duration, fc, fv, m_home);
  }
  auto& t = d.trajectory;
  t.b = traj.b;
  t.c = traj.c;
  t.c3 = t.c5 = traj.c;  // multisine: the amplitudes of (51)
  t.d = traj.d;
  t.omega = traj.omega;
  d.plant.initial_q = traj.start;
  // The gains along the trajectory that will run (the keys the configuration sets included).
  take_set_keys(config, traj);
  a = along(arm, traj, config.simulation.duration, fc, fv, m_home);
  const Vec g_home = gravity(arm, home);
  // K_D's modes along the trajectory: at most ω_D where M(q) is lighter than at home.
  std::vector<Vec> path;
  {
    const SmoothMultisineTrajectory trajectory(traj);
    TrajectoryPoint pt(n);
    const double span = std::clamp(config.simulation.duration, 20.0, 60.0);
    for (int k = 0; k < kPathSamples; ++k) {
      trajectory.evaluate(span * (k + 0.5) / kPathSamples, pt);
      path.push_back(pt.q);
    }
  }
  // ω_D from the fall with K_D's modes at most kModeCap / T_s for the base rate, then M̄ again for
  // the ω_D chosen (the fall quoted is that of the final K_D).
  const Vec& f_s = d.plant.friction.static_level;
  const double base = 0.2 / Ts;
  Mat M_bar = lower_inertia(arm, M_home, path, kModeCap / (Ts * base));
  Vec fall_unit = fall_per_rate(M_bar, g_home, f_s);
  const double needed = 2.0 * (fall_unit.array() / velocity.array()).maxCoeff();
  const double rate = damping_rate(Ts, fall_unit, velocity);
  if (rate > base) {
    M_bar = lower_inertia(arm, M_home, path, kModeCap / (Ts * rate));
    fall_unit = fall_per_rate(M_bar, g_home, f_s);
  }
  gain_defaults(d, effort, M_home, a.column_energy, rate * M_bar);
  StartUp start;
  start.fall = fall_unit / rate;
  start.error = start.fall / (kLambdaShare * 0.2 / Ts);
  safety_defaults(d, info, start, Ts);
  // The start-up run with these defaults (and the keys the configuration sets): the thresholds
  // again, where it reaches more than the bound predicts.
  if (startup_run(arm, config, d, traj, start)) safety_defaults(d, info, start, Ts);
  poses.push_back(home);
  poses.insert(poses.end(), path.begin(), path.end());
  // And the poses configuration validation checks the damping at (config_validate.cpp): its
  // std::mt19937 (seed 20251222, the standard's outputs) over the safety position range, a
  // range wider than 2π sampled over 2π around its middle.
  {
    std::mt19937 rng(20251222u);
    const auto unit = [&rng] { return static_cast<double>(rng()) / 4294967296.0; };
    for (int k = 0; k < 64; ++k) {
      Vec q(n);
      for (int i = 0; i < n; ++i) {
        const auto& o = info[static_cast<std::size_t>(i)];
        double lo = o.lower, width = o.upper - o.lower;
        if (!(width <= 2.0 * pi)) {
          lo = std::isfinite(lo + width) ? lo + 0.5 * width - pi : -pi;
          width = 2.0 * pi;
        }
        q[i] = lo + width * unit();
      }
      poses.push_back(q);
    }
  }
  const double d_scale = damping_defaults(d, arm, M_home, poses, Ts, rate);

  // Base parameters have either sign: boxes symmetric about 0, wide enough for the truth.
  const Vec beta = arm.parameters().cwiseAbs();
  const Vec box = (10.0 * beta).cwiseMax(1e3);
  d.controller.projection.theta_min = -box;
  d.controller.projection.theta_max = box;
  d.safety.theta_min = -box;
  d.safety.theta_max = box;
  auto& cm = d.hardware.comedi;
  cm.volts_per_nm = 10.0 * effort.cwiseInverse();  // ±10 V at the effort limit
  cm.counts_per_rev = d.sensors.encoder_counts;
  if (why) {
    explain(*why, d, info, start,
            {rate, needed, shrink_of(M_home, M_bar), d_scale, shrunk, Ts, load});
  }
  return d;
}

}  // namespace cadapt::detail
