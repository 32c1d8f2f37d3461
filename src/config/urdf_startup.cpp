// The damping of a URDF arm's defaults and its start-up (docs/theory.md §10.9): the bound of the
// start-up fall that sets ω_D, K_D's inertia M̄ along the trajectory, and the start-up itself,
// run before the safety thresholds are set ("Limits"). With θ̂(0) = 0 the arm first falls under
// gravity; the bound of the damping rule (urdf_defaults.cpp, fall_per_rate) predicts that fall from
// K_D alone, but not what the adaptation does meanwhile: driven by a heavy joint's large s, the
// estimates of the parameters it shares with a light joint grow far beyond their truth within
// milliseconds and kick the light joint (random arm 286: joint 2 reached 0.37 rad/s, its own fall
// bound 0.14). So the thresholds are checked against the start-up itself, which this runs.

#include "config/urdf_startup.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>

#include "cadapt/config/factory.hpp"
#include "cadapt/sim/plant.hpp"
#include "config/config_visit.hpp"

namespace cadapt::detail {

// The start-up fall per unit of ω_D [rad/s²]: with θ̂(0) = 0 the arm first falls under gravity
// until the damping K_D = ω_D M̄ holds it, at s ≈ −K_D⁻¹ (g(home) − f), f the friction's reaction:
// anywhere within ±min(F_S, |g|) on each joint (stiction holds at most F_S, and at most what
// gravity pushes with; a heavy joint held by it leaves its neighbours to fall as if it were
// locked): |M̄⁻¹ g|_i + Σ_j |M̄⁻¹|_ij min(F_S,j, |g_j|) bounds ω_D |s_i| (docs/theory.md §10.9).
//
// And the adaptation learns some joints' gravity before others': where it has, s_j → 0 as if the
// joint were held, and the rest must hold themselves with their own inertia (random arm 130's
// light wrist fell 0.35 → 0.71 rad/s within 40 ms of the start while its heavy neighbour's s
// went to 0). So the bound is the largest over the sets S of joints still falling, the others
// held: ω_D |s_i| ≤ |M̄_SS⁻¹ g_S|_i + Σ_j |M̄_SS⁻¹|_ij min(F_S,j, |g_j|) for i ∈ S — every S up to
// 12 joints (4095 sets), beyond that the single joints, the whole arm and its base-to-tip runs.
Vec fall_per_rate(const Mat& m_bar, const Vec& g_home, const Vec& static_level) {
  const auto n = m_bar.rows();
  const Vec f = static_level.cwiseMin(g_home.cwiseAbs());
  Vec top = Vec::Zero(n);
  std::vector<Eigen::Index> idx;
  const auto take = [&](const std::vector<Eigen::Index>& set) {
    const auto k = static_cast<Eigen::Index>(set.size());
    Mat A(k, k);
    Vec g(k), fs(k);
    for (Eigen::Index a = 0; a < k; ++a) {
      g[a] = g_home[set[static_cast<std::size_t>(a)]];
      fs[a] = f[set[static_cast<std::size_t>(a)]];
      for (Eigen::Index b = 0; b < k; ++b) {
        A(a, b) = m_bar(set[static_cast<std::size_t>(a)], set[static_cast<std::size_t>(b)]);
      }
    }
    const Mat inv = A.ldlt().solve(Mat::Identity(k, k));
    const Vec v = (inv * g).cwiseAbs() + inv.cwiseAbs() * fs;
    for (Eigen::Index a = 0; a < k; ++a) {
      const auto i = set[static_cast<std::size_t>(a)];
      top[i] = std::max(top[i], v[a]);
    }
  };
  if (n <= 12) {
    for (unsigned mask = 1; mask < (1u << n); ++mask) {
      idx.clear();
      for (Eigen::Index i = 0; i < n; ++i) {
        if (mask & (1u << i)) idx.push_back(i);
      }
      take(idx);
    }
  } else {
    for (Eigen::Index i = 0; i < n; ++i) take({i});
    for (Eigen::Index a = 0; a < n; ++a) {
      for (Eigen::Index b = a + 1; b < n; ++b) {  // the runs a..b
        idx.clear();
        for (Eigen::Index i = a; i <= b; ++i) idx.push_back(i);
        take(idx);
      }
    }
  }
  return top;
}
// The largest matrix below ratio · M(q) at every pose, M(q_home) where no pose is that light:
// starting from M̄ = M(q_home), at each pose with M̄ = L Lᵀ and L⁻¹ ratio M(q) L⁻ᵀ = V diag(μ) Vᵀ,
// M̄ ← L V diag(min(μ, 1)) Vᵀ Lᵀ — only the directions in which M(q) is that much lighter shrink,
// and M̄ ≼ ratio · M(q) at every pose seen (each step keeps M̄ below the earlier ones). K_D = ω_D M̄
// with ratio = (the cap) / ω_D then keeps every mode of M(q)⁻¹ K_D within the cap
// along the trajectory (docs/theory.md §10.9).
Mat lower_inertia(const ChainArm& arm, const Mat& m_home, const std::vector<Vec>& poses,
                  double ratio) {
  Mat bar = m_home;
  for (const Vec& q : poses) {
    const Mat L = Eigen::LLT<Mat>(bar).matrixL();
    const Mat B = L.triangularView<Eigen::Lower>().solve(
        L.triangularView<Eigen::Lower>().solve(ratio * mass_matrix(arm, q)).transpose());
    const Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (B + B.transpose()));
    if (es.eigenvalues().minCoeff() >= 1.0) continue;
    const Vec mu = es.eigenvalues().cwiseMin(1.0);
    const Mat LV = L * es.eigenvectors();
    bar = LV * mu.asDiagonal() * LV.transpose();
    bar = 0.5 * (bar + bar.transpose());
  }
  return bar;
}

// The smallest eigenvalue of M(q_home)⁻¹ M̄ (1: M̄ = M(q_home)), for the notes.
double shrink_of(const Mat& m_home, const Mat& m_bar) {
  const Eigen::GeneralizedSelfAdjointEigenSolver<Mat> es(m_bar, m_home, Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff();
}

StartUpPeaks startup_peaks(const ChainArm& arm, const Config& config, const Config& defaults,
                           const SmoothMultisineParameters& traj, double span) {
  const int n = arm.num_joints();
  Config resolved = config;  // the keys the configuration leaves empty, from the defaults
  const auto keys = sized_keys(resolved);
  const auto from = sized_keys(defaults);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (!keys[i].empty()) continue;
    if (keys[i].vec) {
      *keys[i].vec = *from[i].vec;
    } else {
      *keys[i].mat = *from[i].mat;
    }
  }
  // The run's objects, for a model that outlives them (aliasing: no ownership).
  const std::shared_ptr<const RobotModel> model(std::shared_ptr<const RobotModel>(), &arm);
  const std::unique_ptr<Controller> controller = make_resolved_controller(resolved, model);
  SimulatedPlant plant(model, friction_model(resolved, n), resolved.robot.torque_limits);
  const std::unique_ptr<JointSensors> sensors = joint_sensors(resolved, n);
  const SmoothMultisineTrajectory trajectory(traj);
  const Vec& q0 = resolved.plant.initial_q;
  const Vec& dq0 = resolved.plant.initial_dq;
  plant.reset(q0, dq0, 0.0);
  sensors->reset(q0, dq0);
  controller->reset(0.0, q0, dq0);
  TrajectoryPoint ref(n);
  Vec q_m(n), dq_m(n), tau(n);
  StartUpPeaks out{Vec::Zero(n), Vec::Zero(n), true};
  const double Ts = resolved.simulation.sample_time;
  const auto steps = static_cast<long>(std::ceil(span / Ts));
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * Ts;
    sensors->measure(plant.q(), plant.dq(), q_m, dq_m);
    trajectory.evaluate(t, ref);
    controller->update(t, q_m, dq_m, ref, tau);
    if (!tau.allFinite() || !plant.dq().allFinite()) {
      out.finite = false;
      break;
    }
    out.speed = out.speed.cwiseMax(dq_m.cwiseAbs());
    out.error = out.error.cwiseMax((q_m - ref.q).cwiseAbs());
    plant.step(tau, Ts, resolved.simulation.substeps);
  }
  return out;
}

}  // namespace cadapt::detail
