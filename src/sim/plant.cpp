#include "cadapt/sim/plant.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace cadapt {

void check_torque_limits(const Vec& limits, int n) {
  if (limits.size() != n) {
    throw std::invalid_argument("plant: torque_limits needs " + std::to_string(n) +
                                " values, found " + std::to_string(limits.size()));
  }
  for (int i = 0; i < n; ++i) {
    if (!(limits[i] > 0.0) || !std::isfinite(limits[i])) {
      std::ostringstream found;
      found << limits[i];
      throw std::invalid_argument("plant: torque_limits[" + std::to_string(i) +
                                  "]: expected a finite number > 0 [N m] (the actuator clips "
                                  "the command to +/- the limit), found " +
                                  found.str());
    }
  }
}

SimulatedPlant::SimulatedPlant(std::shared_ptr<const RobotModel> model,
                               std::shared_ptr<const FrictionModel> friction, Vec torque_limits)
    : model_(std::move(model)), friction_(std::move(friction)), limits_(std::move(torque_limits)) {
  const int n = model_->num_joints();
  if (friction_->num_joints() != n) {
    throw std::invalid_argument("plant: friction model has " +
                                std::to_string(friction_->num_joints()) + " joints, robot has " +
                                std::to_string(n));
  }
  check_torque_limits(limits_, n);
  data_ = model_->make_data();
  q_ = dq_ = tau_applied_ = f_ = Vec::Zero(n);
  k1v_ = k2v_ = k3v_ = k4v_ = k2q_ = k3q_ = qs_ = vs_ = Vec::Zero(n);
  views_ = std::make_unique<Views>(Views{q_, dq_, qs_, vs_, tau_applied_, f_});
  step_fn_ = n == 2 ? &SimulatedPlant::step_sized<2> : &SimulatedPlant::step_sized<Eigen::Dynamic>;
}

void SimulatedPlant::set_model(std::shared_ptr<const RobotModel> model) {
  if (!model || model->num_joints() != model_->num_joints()) {
    throw std::invalid_argument("plant: set_model needs a model with the same number of joints");
  }
  model_ = std::move(model);
  data_ = model_->make_data();
}

void SimulatedPlant::reset(const VecCRef& q0, const VecCRef& dq0, double t0) {
  if (q0.size() != q_.size() || dq0.size() != dq_.size()) {
    throw std::invalid_argument("plant: reset needs " + std::to_string(q_.size()) +
                                " positions and velocities");
  }
  q_ = q0;
  dq_ = dq0;
  t_ = t0;
  tau_applied_.setZero();
  friction_->reset();
}

void SimulatedPlant::acceleration(double t, const VecCRef& q, const VecCRef& dq, const VecCRef& tau,
                                  VecRef ddq) {
  // q̈ = M⁻¹ (τ − g − f − C q̇).
  friction_->torque(t, dq, f_);
  model_->forward_dynamics(*data_, q, dq, tau, f_, ddq);
}

// One RK4 stage: q̈ at (t, q, q̇) under the held torque, friction from the truth model.
void SimulatedPlant::stage(double t, const VecCRef& q, const VecCRef& dq, Vec& ddq) {
  friction_->torque(t, dq, f_);
  model_->forward_dynamics(*data_, q, dq, views_->tau, views_->f, ddq);
}

// Classical RK4 on x = (q, q̇), ẋ = (q̇, q̈), for N joints (Eigen::Dynamic: run-time size); every
// vector is a view of storage sized in the constructor.
template <int N>
void SimulatedPlant::step_sized(double dt, int substeps) {
  using VecN = Eigen::Matrix<double, N, 1>;
  const Eigen::Index n = q_.size();
  auto q = Eigen::Map<VecN>(q_.data(), n), dq = Eigen::Map<VecN>(dq_.data(), n);
  auto k1 = Eigen::Map<VecN>(k1v_.data(), n), k2 = Eigen::Map<VecN>(k2v_.data(), n);
  auto k3 = Eigen::Map<VecN>(k3v_.data(), n), k4 = Eigen::Map<VecN>(k4v_.data(), n);
  auto qs = Eigen::Map<VecN>(qs_.data(), n), vs = Eigen::Map<VecN>(vs_.data(), n);
  auto k2q = Eigen::Map<VecN>(k2q_.data(), n), k3q = Eigen::Map<VecN>(k3q_.data(), n);
  const double h = dt / substeps;
  for (int i = 0; i < substeps; ++i) {
    // Stages: k_q = q̇ at the stage, k_v = q̈ there; the stage velocities are kept in vs.
    const Views& v = *views_;
    stage(t_, v.q, v.dq, k1v_);
    qs = q + (0.5 * h) * dq;
    vs = dq + (0.5 * h) * k1;
    stage(t_ + 0.5 * h, v.qs, v.vs, k2v_);
    k2q = vs;
    qs = q + (0.5 * h) * vs;
    vs = dq + (0.5 * h) * k2;
    stage(t_ + 0.5 * h, v.qs, v.vs, k3v_);
    k3q = vs;
    qs = q + h * vs;
    vs = dq + h * k3;
    stage(t_ + h, v.qs, v.vs, k4v_);
    q += (h / 6.0) * (dq + 2.0 * k2q + 2.0 * k3q + vs);
    dq += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    friction_->advance(t_, v.dq, h);  // friction state (LuGre); a no-op for static models
    t_ += h;
  }
}

void SimulatedPlant::step(const VecCRef& tau, double dt, int substeps) {
  // Actuator saturation: what really reaches the joints.
  tau_applied_ = tau.cwiseMax(-limits_).cwiseMin(limits_);
  (this->*step_fn_)(dt, substeps);
}

}  // namespace cadapt
