// The physically consistent fit (docs/theory.md §11.6): log-Cholesky bodies, non-negative
// armatures and friction on the weighted stack of the least-squares fit: the standard map.

#include "cadapt/ident/feasible.hpp"

#include <fmt/format.h>

#include <Eigen/QR>
#include <cmath>
#include <random>
#include <stdexcept>

#include "cadapt/model/chain_arm.hpp"
#include "cadapt/model/two_link_arm.hpp"
#include "cadapt/model/two_link_urdf.hpp"
#include "cadapt/model/urdf.hpp"
#include "ident/feasible_problem.hpp"

namespace cadapt {
namespace {

using spatial::Params10;

// G with Y_model G = Y_std at seeded random states, column by column; a standard parameter whose
// column the model cannot represent (the twin's in-plane offsets perpendicular to the links, joint
// 2's armature: zero in its model) gets a zero column — it does not enter θ.
Mat fitted_map(const RobotModel& model, const ChainModel& chain) {
  const int n = model.num_joints(), p = model.num_parameters(), ps = chain.num_parameters();
  const int K = 4 * ps / n + 10;
  std::mt19937_64 rng(20250237u);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto data = model.make_data();
  ChainData cd(chain);
  Mat Ym(static_cast<Eigen::Index>(K) * n, p), Ys(static_cast<Eigen::Index>(K) * n, ps);
  Mat Y(n, p);
  Vec q(n), dq(n), v(n), a(n);
  for (int k = 0; k < K; ++k) {
    for (int i = 0; i < n; ++i) {
      q[i] = M_PI * unit(rng);
      dq[i] = unit(rng);
      v[i] = unit(rng);
      a[i] = unit(rng);
    }
    model.regressor(*data, q, dq, v, a, Y);
    Ym.middleRows(static_cast<Eigen::Index>(k) * n, n) = Y;
    Ys.middleRows(static_cast<Eigen::Index>(k) * n, n) =
        slotine_li_regressor(chain, cd, q, dq, v, a);
  }
  const Eigen::ColPivHouseholderQR<Mat> qr(Ym);
  if (qr.rank() < p) {
    throw std::invalid_argument(fmt::format("standard map: the regressor of {} has rank {} < {}",
                                            model.name(), qr.rank(), p));
  }
  Mat G = qr.solve(Ys);
  for (int j = 0; j < ps; ++j) {
    const double scale = Ys.col(j).norm();
    if (scale > 0.0 && (Ym * G.col(j) - Ys.col(j)).norm() > 1e-9 * scale) G.col(j).setZero();
    if (scale == 0.0) G.col(j).setZero();
  }
  G = G.unaryExpr([](double g) { return std::abs(g) < 1e-12 ? 0.0 : g; });
  return G;
}

}  // namespace

StandardMap standard_map(const RobotModel& robot) {
  StandardMap m;
  if (const auto* arm = dynamic_cast<const ChainArm*>(&robot)) {
    m.chain = std::make_shared<const ChainModel>(arm->chain());
    m.G = arm->base().T;
  } else if (const auto* twin = dynamic_cast<const TwoLinkArm*>(&robot)) {
    const TwoLinkParameters& tp = twin->physical();
    if (!(std::isfinite(tp.m1) && std::isfinite(tp.m2) && std::isfinite(tp.I1) &&
          std::isfinite(tp.I2) && std::isfinite(tp.lc1) && std::isfinite(tp.lc2))) {
      throw std::invalid_argument("standard map: the two-link model's inertias are unknown (NaN)");
    }
    UrdfOptions o;
    o.gravity = spatial::Vector3(0.0, 0.0, -tp.gravity);
    m.chain = std::make_shared<const ChainModel>(load_urdf_string(urdf_two_link(tp), o));
    m.G = fitted_map(robot, *m.chain);
  } else {
    throw std::invalid_argument(fmt::format(
        "standard map: model {} has no standard parameters (two_link and urdf arms have)",
        robot.name()));
  }
  m.nominal = m.chain->parameters();
  if (!m.nominal.allFinite()) {
    throw std::invalid_argument("standard map: the robot's standard parameters are not finite");
  }
  return m;
}

bool feasible_available() { return detail::ipopt_available(); }

}  // namespace cadapt
