#pragma once
// Internal to the library: what `simulate` and `run_on_hardware` both observe per control period
// and report at the end — the metrics of docs/theory.md §8.1 and the rows of log.csv. One
// implementation, so that a simulated run and a run on hardware are measured the same way.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "cadapt/control/controller.hpp"
#include "cadapt/control/trajectory.hpp"
#include "cadapt/model/friction.hpp"
#include "cadapt/sim/metrics.hpp"
#include "cadapt/types.hpp"

namespace cadapt::detail {

/// The columns of log.csv for n joints and p parameters (`simulate` appends `pe_min_eig`).
std::vector<std::string> log_columns(int n, int p);

/// One period's values, in the order of log_columns(); references, nothing is copied.
struct LogRowValues {
  double t;
  const Vec& q;                    ///< Joint positions of the arm (the truth in simulation).
  const TrajectoryPoint& ref;      ///< Desired motion at t.
  const Vec& dq;                   ///< Joint velocities of the arm (the truth in simulation).
  const Vec& q_m;                  ///< Measured positions.
  const Vec& dq_m;                 ///< Measured (estimated) velocities.
  const Vec& tau;                  ///< Torque that reached the joints.
  const Vec& theta;                ///< θ̂_k (may be empty).
  const Vec& fc;                   ///< θ̂_C,k (may be empty).
  const Vec& fv;                   ///< θ̂_v,k (may be empty).
  const ControllerDiagnostics& d;  ///< s and e.
  double V;                        ///< Lyapunov function (NaN where it does not apply).
  const Vec& fc_true;
  const Vec& fv_true;
  double theta_err_norm;
};

/// Writes one row into `row` (sized for log_columns(n, p) or more); returns the number of
/// columns written. Does not allocate.
std::size_t fill_log_row(const LogRowValues& v, int n, int p, double* row);

/// The per-period sums and maxima behind Metrics. Sized in the constructor; add() and
/// add_lyapunov() do not allocate.
class MetricsAccumulator {
 public:
  /// n joints, torque limits (for the saturation time), control period Ts, start of the tail.
  MetricsAccumulator(int n, const Vec& torque_limits, double Ts, double tail_start);

  /// Period k at time t: tracking error q̃, torque that reached the joints, joint velocity.
  void add(long k, double t, const Vec& err, const Vec& tau, const Vec& dq);
  /// V_k of period k (k = 0 first): initial value, last value, largest one-period increase.
  void add_lyapunov(long k, double V);
  /// Periods counted by add().
  long steps() const { return steps_; }

  /// Fills steps, tail_start, the error, torque, saturation, energy, settle-time and V fields of
  /// m. `stopped`: the run ended early (no settle time).
  void finish(bool stopped, Metrics& m) const;

 private:
  int n_;
  Vec limits_;
  double Ts_, tail_start_;
  Vec sum_e2_, max_e_, sum_e2_tail_, max_e_tail_, sum_tau2_, max_tau_, sat_, energy_;
  std::vector<long> last_out_;  // last period with |q̃_i| >= 1 mrad (−1: never)
  long count_tail_ = 0, steps_ = 0;
  double V_initial_ = 0.0, V_prev_ = 0.0, V_ = 0.0, V_max_inc_ = 0.0;
};

/// Fills theta_final, theta_true, theta_rel_error, theta_error_norm_final and the friction fields
/// of m from the final estimates (any may be empty: not estimated) and the truth.
void fill_estimate_metrics(const Vec& theta, const Vec& theta_true, const Vec& fc, const Vec& fv,
                           const Vec& fc_true, const Vec& fv_true, Metrics& m);

/// The monitor of one run, simulated or on hardware: what both loops observe each period around
/// the controller's update — the estimates in force, the tracking error, the Lyapunov function of
/// a controller that has one (from the arm's state and the reference model's M), the metrics —
/// and the log row. Sized in the constructor; nothing in `observe`, `record` or `fill_row`
/// allocates.
class RunMonitor {
 public:
  /// `ctrl` the controller observed, `model` the arm's rigid-body model (the plant's truth in
  /// simulation), `friction` the friction truth, torque limits (n) [N·m], period Ts [s], start of
  /// the tail window [s].
  RunMonitor(const Controller& ctrl, std::shared_ptr<const RobotModel> model,
             std::shared_ptr<const FrictionModel> friction, const Vec& torque_limits, double Ts,
             double tail_start);

  /// From now on the arm is `model` (the payload change); θ* of V and of the metrics follows.
  void set_model(std::shared_ptr<const RobotModel> model);

  /// Period k at t, before the controller's update: the estimates θ̂_k that produce τ_k, the
  /// tracking error q̃ = q − q_d, s = q̃̇ + Λ q̃ and V_k (43) from the arm's state (q, q̇).
  void observe(long k, double t, const Vec& q, const Vec& dq, const TrajectoryPoint& ref);
  /// The period's metrics: the torque that reached the joints and the joint velocity.
  void record(long k, double t, const Vec& tau, const Vec& dq) { acc_.add(k, t, err_, tau, dq); }
  /// The log row of the period (log_columns order) into `row`; returns the columns written.
  std::size_t fill_row(double t, const Vec& q, const TrajectoryPoint& ref, const Vec& dq,
                       const Vec& q_m, const Vec& dq_m, const Vec& tau, double* row) const;
  /// The summary of the run: error, torque, V and estimate metrics at `t_end` [s].
  void finish(bool stopped, double t_end, Metrics& m) const;

 private:
  const Controller& ctrl_;
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<ModelData> data_;
  std::shared_ptr<const FrictionModel> friction_;
  int n_, p_;
  MetricsAccumulator acc_;
  Vec theta_true_, theta_k_, fc_k_, fv_k_, err_, s_, fc_true_, fv_true_;
  Mat M_;
  double V_;
  double theta_err_ = 0.0;
  // Measured learning: the last period with ‖θ̃‖/‖θ*‖ ≥ 10 % and ≥ 5 % (−1: none yet), the
  // periods observed, the period.
  long last_above_10_ = -1, last_above_5_ = -1, observed_ = 0;
  double Ts_ = 0.0, theta_true_norm_ = 0.0;
};

}  // namespace cadapt::detail
