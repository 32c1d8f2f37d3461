#include "cadapt/friction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fast_tanh.hpp"

namespace cadapt {

double FrictionVariation::scale(double t) const {
  switch (type) {
    case Type::kNone:
      return 1.0;
    case Type::kDrift:
      return std::max(0.0, 1.0 + rate * t);
    case Type::kStep:
      return t < at ? 1.0 : std::max(0.0, factor);
  }
  return 1.0;
}

PaperFriction::PaperFriction(PaperFrictionParameters params) : p_(std::move(params)) {
  const auto n = p_.viscous.size();
  if (n == 0 || p_.coulomb_pos.size() != n || p_.coulomb_neg.size() != n) {
    throw std::invalid_argument(
        "friction: coulomb_pos, coulomb_neg and viscous must have one common, non-zero size");
  }
  if (!(p_.tanh_slope > 0.0)) {
    throw std::invalid_argument("friction: tanh_slope must be > 0");
  }
}

void PaperFriction::torque(double t, const VecCRef& dq, VecRef f) const {
  const double scale = p_.variation.scale(t);
  for (Eigen::Index i = 0; i < dq.size(); ++i) {
    // (47): the Coulomb level depends on the direction of motion; tanh keeps f continuous at 0.
    const double fc = dq[i] >= 0.0 ? p_.coulomb_pos[i] : p_.coulomb_neg[i];
    f[i] = scale * (fc * detail::saturating_tanh(p_.tanh_slope * dq[i]) + p_.viscous[i] * dq[i]);
  }
}

void PaperFriction::equivalent_coefficients(double t, VecRef fc, VecRef fv) const {
  const double scale = p_.variation.scale(t);
  fc = scale * 0.5 * (p_.coulomb_pos + p_.coulomb_neg);
  fv = scale * p_.viscous;
}

PaperFrictionParameters paper_friction_parameters() {
  PaperFrictionParameters p;
  p.coulomb_pos = Vec(2);
  p.coulomb_pos << 7.0, 1.7;
  p.coulomb_neg = Vec(2);
  p.coulomb_neg << 6.0, 1.4;
  p.viscous = Vec(2);
  p.viscous << 2.3, 0.18;
  p.tanh_slope = 100.0;
  return p;
}

}  // namespace cadapt
