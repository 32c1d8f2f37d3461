#include "cadapt/plant.hpp"

#include <stdexcept>
#include <string>

namespace cadapt {

SimulatedPlant::SimulatedPlant(std::shared_ptr<const RobotModel> model,
                               std::shared_ptr<const FrictionModel> friction, Vec torque_limits)
    : model_(std::move(model)), friction_(std::move(friction)), limits_(std::move(torque_limits)) {
  const int n = model_->num_joints();
  if (friction_->num_joints() != n) {
    throw std::invalid_argument("plant: friction model has " +
                                std::to_string(friction_->num_joints()) + " joints, robot has " +
                                std::to_string(n));
  }
  if (limits_.size() != n) {
    throw std::invalid_argument("plant: torque_limits needs " + std::to_string(n) + " values");
  }
  q_ = dq_ = tau_applied_ = g_ = f_ = rhs_ = Vec::Zero(n);
  k1q_ = k1v_ = k2q_ = k2v_ = k3q_ = k3v_ = k4q_ = k4v_ = qs_ = vs_ = Vec::Zero(n);
  M_ = C_ = Mat::Zero(n, n);
  llt_ = Eigen::LLT<Mat>(n);
}

void SimulatedPlant::reset(const VecCRef& q0, const VecCRef& dq0, double t0) {
  q_ = q0;
  dq_ = dq0;
  t_ = t0;
  tau_applied_.setZero();
}

void SimulatedPlant::acceleration(double t, const VecCRef& q, const VecCRef& dq,
                                  const VecCRef& tau, VecRef ddq) {
  model_->mass_matrix(q, M_);
  model_->coriolis_matrix(q, dq, C_);
  model_->gravity(q, g_);
  friction_->torque(t, dq, f_);
  // q̈ = M⁻¹ (τ − C q̇ − g − f), M is symmetric positive definite.
  rhs_.noalias() = tau - g_ - f_;
  rhs_.noalias() -= C_ * dq;
  llt_.compute(M_);
  ddq = rhs_;
  llt_.solveInPlace(ddq);
}

void SimulatedPlant::step(const VecCRef& tau, double dt, int substeps) {
  // Actuator saturation: what really reaches the joints.
  tau_applied_ = tau.cwiseMax(-limits_).cwiseMin(limits_);
  const double h = dt / substeps;
  for (int i = 0; i < substeps; ++i) {
    // Classical RK4 on x = (q, q̇), ẋ = (q̇, q̈).
    k1q_ = dq_;
    acceleration(t_, q_, dq_, tau_applied_, k1v_);
    qs_ = q_ + 0.5 * h * k1q_;
    vs_ = dq_ + 0.5 * h * k1v_;
    k2q_ = vs_;
    acceleration(t_ + 0.5 * h, qs_, vs_, tau_applied_, k2v_);
    qs_ = q_ + 0.5 * h * k2q_;
    vs_ = dq_ + 0.5 * h * k2v_;
    k3q_ = vs_;
    acceleration(t_ + 0.5 * h, qs_, vs_, tau_applied_, k3v_);
    qs_ = q_ + h * k3q_;
    vs_ = dq_ + h * k3v_;
    k4q_ = vs_;
    acceleration(t_ + h, qs_, vs_, tau_applied_, k4v_);
    q_ += (h / 6.0) * (k1q_ + 2.0 * k2q_ + 2.0 * k3q_ + k4q_);
    dq_ += (h / 6.0) * (k1v_ + 2.0 * k2v_ + 2.0 * k3v_ + k4v_);
    t_ += h;
  }
}

}  // namespace cadapt
