#pragma once
/// @file friction.hpp
/// Friction "truth" models of the simulated plant (SPEC §8) — the controller never sees these —
/// and the time variation of their coefficients.

#include <memory>
#include <string>

#include "cadapt/types.hpp"

namespace cadapt {

/// How friction coefficients change over a run (applies to every coefficient alike).
struct FrictionVariation {
  /// Kind of variation.
  enum class Type {
    kNone,   ///< Constant coefficients.
    kDrift,  ///< Linear drift: scale(t) = 1 + rate · t.
    kStep,   ///< Step: scale(t) = 1 for t < at, `factor` afterwards.
  };
  Type type = Type::kNone;  ///< Kind of variation.
  double rate = 0.0;        ///< Relative drift rate for kDrift [1/s] (e.g. 0.005 = +0.5 %/s).
  double at = 0.0;          ///< Time of the step for kStep [s].
  double factor = 1.0;      ///< Scale after the step for kStep [-].

  /// Multiplier applied to every coefficient at time t [-]. Never negative.
  double scale(double t) const;
};

/// A friction torque model f(q̇, t) for the plant (n joints).
class FrictionModel {
 public:
  virtual ~FrictionModel() = default;
  /// Number of joints n.
  virtual int num_joints() const = 0;
  /// Model name as used in the configuration (`plant.friction.model`).
  virtual std::string name() const = 0;
  /// Friction torque f (n) [N·m] at time t [s] and joint velocity dq (n) [rad/s], opposing motion
  /// for positive coefficients. Real-time safe.
  virtual void torque(double t, const VecCRef& dq, VecRef f) const = 0;
  /// Truth values of the coefficients the paper's estimators identify, at time t: the Coulomb
  /// level θ_C (n) [N·m] (for an anisotropic model, the mean of the two directions) and the viscous
  /// coefficient θ_v (n) [N·m·s/rad]. Real-time safe.
  virtual void equivalent_coefficients(double t, VecRef fc, VecRef fv) const = 0;
};

/// No friction: f ≡ 0.
class NoFriction final : public FrictionModel {
 public:
  explicit NoFriction(int n) : n_(n) {}
  int num_joints() const override { return n_; }
  std::string name() const override { return "none"; }
  void torque(double, const VecCRef&, VecRef f) const override { f.setZero(); }
  void equivalent_coefficients(double, VecRef fc, VecRef fv) const override {
    fc.setZero();
    fv.setZero();
  }

 private:
  int n_;
};

/// Coefficients of the paper's friction model (2), (47), one entry per joint.
struct PaperFrictionParameters {
  Vec coulomb_pos;           ///< Coulomb level for q̇ > 0, F_C+ [N·m] (≥ 0).
  Vec coulomb_neg;           ///< Coulomb level for q̇ < 0, F_C− [N·m] (≥ 0).
  Vec viscous;               ///< Viscous coefficient F_v [N·m·s/rad] (≥ 0).
  double tanh_slope = 100.0; ///< Slope k_p of the tanh [s/rad] (> 0).
  FrictionVariation variation;  ///< Time variation of all three coefficients.
};

/// The paper's friction (2), (47): f_i = F_Ci(sgn q̇_i) tanh(k_p q̇_i) + F_vi q̇_i, with an
/// anisotropic Coulomb level (F_C+ for q̇ > 0, F_C− for q̇ < 0) and optionally time-varying
/// coefficients.
class PaperFriction final : public FrictionModel {
 public:
  /// Throws std::invalid_argument on inconsistent sizes or a non-positive slope.
  explicit PaperFriction(PaperFrictionParameters params);
  int num_joints() const override { return static_cast<int>(p_.viscous.size()); }
  std::string name() const override { return "paper"; }
  void torque(double t, const VecCRef& dq, VecRef f) const override;
  void equivalent_coefficients(double t, VecRef fc, VecRef fv) const override;
  /// The parameters this model was built from.
  const PaperFrictionParameters& parameters() const { return p_; }

 private:
  PaperFrictionParameters p_;
};

/// SPEC §9 truth: F_C+ = (7.0, 1.7), F_C− = (6.0, 1.4) N·m, F_v = (2.3, 0.18) N·m·s/rad, k_p = 100.
PaperFrictionParameters paper_friction_parameters();

}  // namespace cadapt
