#include "cadapt/plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "cadapt/two_link_arm.hpp"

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
  llt_.compute(Mat::Identity(n, n));  // sizes the factor once (and sets its status)
  two_link_ = dynamic_cast<const TwoLinkArm*>(model_.get());
}

void SimulatedPlant::set_model(std::shared_ptr<const RobotModel> model) {
  if (!model || model->num_joints() != model_->num_joints()) {
    throw std::invalid_argument("plant: set_model needs a model with the same number of joints");
  }
  model_ = std::move(model);
  two_link_ = dynamic_cast<const TwoLinkArm*>(model_.get());
}

void SimulatedPlant::reset(const VecCRef& q0, const VecCRef& dq0, double t0) {
  q_ = q0;
  dq_ = dq0;
  t_ = t0;
  tau_applied_.setZero();
  friction_->reset();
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

void SimulatedPlant::step_two_link(double dt, int substeps) {
  const TwoLinkArm& arm = *two_link_;
  const FrictionModel& friction = *friction_;
  const double u1 = tau_applied_[0], u2 = tau_applied_[1];
  Eigen::Vector2d v, f;
  // q̈ = M⁻¹ (τ − C q̇ − g − f) at one RK4 stage, as `acceleration` computes it: the right-hand
  // side (τ − g − f) − C q̇, then M = L Lᵀ (Cholesky) and the two triangular solves.
  auto accel = [&](double t, double x1, double x2, double v1, double v2, double& a1, double& a2) {
    const TwoLinkTerms m = arm.terms(TwoLinkArm::trig(x1, x2), v1, v2);
    v[0] = v1;
    v[1] = v2;
    friction.torque(t, v, f);
    const double r1 = ((u1 - m.g1) - f[0]) - (m.c11 * v1 + m.c12 * v2);
    const double r2 = ((u2 - m.g2) - f[1]) - (m.c21 * v1 + 0.0 * v2);
    const double l11 = std::sqrt(m.m11);
    const double l21 = m.m12 / l11;
    const double l22 = std::sqrt(m.m22 - l21 * l21);
    const double y1 = r1 / l11;
    const double y2 = (r2 - l21 * y1) / l22;
    a2 = y2 / l22;
    a1 = (y1 - l21 * a2) / l11;
  };
  const double h = dt / substeps;
  double q1 = q_[0], q2 = q_[1], w1 = dq_[0], w2 = dq_[1], t = t_;
  for (int i = 0; i < substeps; ++i) {
    // Classical RK4 on x = (q, q̇), ẋ = (q̇, q̈), as the generic path below.
    double k1v1, k1v2, k2v1, k2v2, k3v1, k3v2, k4v1, k4v2;
    const double k1q1 = w1, k1q2 = w2;
    accel(t, q1, q2, w1, w2, k1v1, k1v2);
    const double k2q1 = w1 + 0.5 * h * k1v1, k2q2 = w2 + 0.5 * h * k1v2;
    accel(t + 0.5 * h, q1 + 0.5 * h * k1q1, q2 + 0.5 * h * k1q2, k2q1, k2q2, k2v1, k2v2);
    const double k3q1 = w1 + 0.5 * h * k2v1, k3q2 = w2 + 0.5 * h * k2v2;
    accel(t + 0.5 * h, q1 + 0.5 * h * k2q1, q2 + 0.5 * h * k2q2, k3q1, k3q2, k3v1, k3v2);
    const double k4q1 = w1 + h * k3v1, k4q2 = w2 + h * k3v2;
    accel(t + h, q1 + h * k3q1, q2 + h * k3q2, k4q1, k4q2, k4v1, k4v2);
    q1 += (h / 6.0) * (k1q1 + 2.0 * k2q1 + 2.0 * k3q1 + k4q1);
    q2 += (h / 6.0) * (k1q2 + 2.0 * k2q2 + 2.0 * k3q2 + k4q2);
    w1 += (h / 6.0) * (k1v1 + 2.0 * k2v1 + 2.0 * k3v1 + k4v1);
    w2 += (h / 6.0) * (k1v2 + 2.0 * k2v2 + 2.0 * k3v2 + k4v2);
    // Friction state (LuGre) over the substep at the new velocity; a no-op for static models.
    v[0] = w1;
    v[1] = w2;
    friction.advance(t, v, h);
    t += h;
  }
  q_[0] = q1;
  q_[1] = q2;
  dq_[0] = w1;
  dq_[1] = w2;
  t_ = t;
}

void SimulatedPlant::step(const VecCRef& tau, double dt, int substeps) {
  // Actuator saturation: what really reaches the joints.
  tau_applied_ = tau.cwiseMax(-limits_).cwiseMin(limits_);
  if (two_link_) {
    step_two_link(dt, substeps);
    return;
  }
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
    friction_->advance(t_, dq_, h);  // friction state (LuGre); a no-op for static models
    t_ += h;
  }
}

}  // namespace cadapt
