// The physically consistent fit (docs/theory.md §11.6): the log-Cholesky map against its
// definition and finite differences; the standard map against the models' own parameters; the
// feasible fit against the least-squares one — equal on data of a feasible truth, constrained
// (feasible, higher residual) on data of an infeasible one — on the twin and the Panda.

#include "cadapt/ident/feasible.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "cadapt/ident/urdf_out.hpp"
#include "cadapt/model/chain_arm.hpp"
#include "cadapt/model/urdf.hpp"
#include "ident_support.hpp"
#include "model/random_urdf.hpp"
#include "test_support.hpp"

namespace cadapt::test {
namespace {

using spatial::Params10;

// A random realizable body: mass in [0.5, 5] kg, centre of mass in [−0.3, 0.3]³ m, principal
// moments that satisfy the triangle inequality, a random orientation.
Params10 random_body(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double m = 0.5 + 4.5 * u(rng);
  const Vec c = uniform(rng, 3, -0.3, 0.3);
  const Eigen::Vector3d d(0.02 + 0.1 * u(rng), 0.02 + 0.1 * u(rng), 0.02 + 0.1 * u(rng));
  const Eigen::Vector3d moments(d[1] + d[2], d[0] + d[2], d[0] + d[1]);  // of a box-like body
  const Eigen::Matrix3d R = Eigen::Quaterniond(Eigen::Vector4d(uniform(rng, 4, -1.0, 1.0)))
                                .normalized()
                                .toRotationMatrix();
  return spatial::inertia_parameters(m, c, R * moments.asDiagonal() * R.transpose());
}

TEST(LogCholesky, RoundTripsRealizableBodies) {
  std::mt19937_64 rng(seed());
  for (int c = 0; c < 200; ++c) {
    const Params10 pi = random_body(rng);
    EXPECT_GT(min_pseudo_inertia_eigenvalue(pi), 0.0);
    EXPECT_LT((standard_from_pseudo_inertia(pseudo_inertia(pi)) - pi).norm(), 1e-14 * pi.norm());
    const LogCholesky phi = log_cholesky(pi);
    EXPECT_LT((standard_from_log_cholesky(phi) - pi).norm(), 1e-12 * pi.norm());
    EXPECT_NEAR(std::exp(2.0 * phi[0]), pi[0], 1e-12 * pi[0]);  // m = e^{2α}
  }
}

TEST(LogCholesky, EveryCoordinateGivesAPositiveDefinitePseudoInertia) {
  std::mt19937_64 rng(seed());
  for (int c = 0; c < 200; ++c) {
    const LogCholesky phi = uniform(rng, 10, -2.0, 2.0);
    const Params10 pi = standard_from_log_cholesky(phi);
    EXPECT_GT(min_pseudo_inertia_eigenvalue(pi), 0.0);
    EXPECT_LT((log_cholesky(pi) - phi).norm(), 1e-9);  // and back
  }
}

TEST(LogCholesky, JacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(seed());
  for (int c = 0; c < 50; ++c) {
    const LogCholesky phi = uniform(rng, 10, -1.0, 1.0);
    Eigen::Matrix<double, 10, 10> J;
    standard_from_log_cholesky(phi, &J);
    for (int k = 0; k < 10; ++k) {
      const double h = 1e-6;
      LogCholesky a = phi, b = phi;
      a[k] += h;
      b[k] -= h;
      const Params10 fd =
          (standard_from_log_cholesky(a) - standard_from_log_cholesky(b)) / (2.0 * h);
      EXPECT_LT((fd - J.col(k)).norm(), 1e-7 * (1.0 + J.col(k).norm())) << k;
    }
  }
}

TEST(LogCholesky, ClippingMakesABodyRealizableAndKeepsARealizableOne) {
  std::mt19937_64 rng(seed());
  const Params10 good = random_body(rng);
  Params10 bad = good;
  bad[6] = -0.2;  // a negative moment
  EXPECT_LT(min_pseudo_inertia_eigenvalue(bad), 0.0);
  EXPECT_THROW(log_cholesky(bad), std::invalid_argument);
  const Params10 fixed = clip_pseudo_inertia(bad, 1e-4);
  EXPECT_GT(min_pseudo_inertia_eigenvalue(fixed), 0.99e-4);
  const double floor = 0.5 * min_pseudo_inertia_eigenvalue(good);
  EXPECT_LT((clip_pseudo_inertia(good, floor) - good).norm(), 1e-12 * good.norm());
}

// θ = G π for the models' own standard parameters.
TEST(StandardMap, GivesTheModelsBaseParametersFromTheirStandardOnes) {
  const Robot twin = make_robot(Config{});
  const StandardMap t = standard_map(*twin.truth);
  EXPECT_EQ(t.G.rows(), 4);
  EXPECT_EQ(t.G.cols(), 22);
  EXPECT_LT((t.G * t.nominal - twin.truth->parameters()).norm(), 1e-12);
  // docs/theory.md §10.8: θ*₃ = link2.Iyy, θ*₂ = −link2.mz.
  EXPECT_NEAR(t.G(2, 16), 1.0, 1e-12);
  EXPECT_NEAR(t.G(1, 13), -1.0, 1e-12);
  EXPECT_THROW(standard_map(*twin.controller), std::invalid_argument);  // NaN inertias

  const Robot panda =
      make_robot(load_config(std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml"));
  const StandardMap p = standard_map(*panda.truth);
  EXPECT_EQ(p.G.rows(), 48);
  EXPECT_LT((p.G * p.nominal - panda.truth->parameters()).norm(),
            1e-12 * panda.truth->parameters().norm());
}

class FeasibleFitTest : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    if (!feasible_available()) GTEST_SKIP() << "built without Ipopt";
  }
  static IdentifyOptions asymmetric() {
    IdentifyOptions o;
    o.asymmetric_coulomb = true;
    return o;
  }
  const Robot twin_ = make_robot(Config{});
};

// A constrained fit never fits better — in the weighted cost both minimize, Σ_i SSR_i/σ_i² (a
// single joint's residual may drop) — and every body it gives is realizable.
void expect_constrained(const FeasibleResult& f, const IdentificationResult& ls) {
  EXPECT_TRUE(f.converged) << f.stop_reason;
  EXPECT_GT(f.iterations, 0);
  // Strictly feasible: every body's smallest eigenvalue at least its margin (rounding aside).
  ASSERT_EQ(f.margin.size(), f.min_eigenvalue.size());
  for (Eigen::Index b = 0; b < f.margin.size(); ++b) {
    EXPECT_GT(f.margin[b], 0.0);
    EXPECT_GT(f.min_eigenvalue[b], 0.999 * f.margin[b]) << f.bodies[static_cast<std::size_t>(b)];
  }
  EXPECT_GE(f.x.tail(f.x.size() - f.theta.size()).minCoeff(), 0.0);  // friction ≥ 0
  EXPECT_GE(f.standard.tail(f.margin.size()).minCoeff(), 0.0);       // armatures ≥ 0
  EXPECT_GE(f.chi2_increase, -1e-9);
  const Vec w = ls.joint_sigma.cwiseAbs2().cwiseInverse();
  const double cost = w.dot(f.residual_rms.cwiseAbs2()),
               cost_ls = w.dot(f.ls_residual_rms.cwiseAbs2());
  EXPECT_GE(cost, cost_ls * (1.0 - 1e-12));
  // chi2_increase is the same difference, computed without the cancellation.
  EXPECT_NEAR(f.chi2_increase, static_cast<double>(ls.samples) * (cost - cost_ls),
              1e-6 * (1.0 + f.chi2_increase) + 1e-9 * static_cast<double>(ls.samples) * cost_ls);
}

TEST_F(FeasibleFitTest, EqualsTheLeastSquaresFitOnDataOfTheFeasibleTwin) {
  synthetic_log(dir_ / "log.csv", 20.0, 1e-3, 0.6);
  const IdentificationResult ls =
      identify(read_log(dir_ / "log.csv", 2, 4), *twin_.controller, asymmetric());
  const FeasibleResult f = feasible_fit(ls, standard_map(*twin_.truth));
  EXPECT_TRUE(f.ls_feasible);
  expect_constrained(f, ls);
  const Vec truth = twin_theta();
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(f.theta[j], ls.theta[j], 1e-7 * std::abs(ls.theta[j])) << j;
    EXPECT_NEAR(f.theta[j], truth[j], 3e-4 * std::abs(truth[j])) << j;
  }
  EXPECT_LT((f.residual_rms - f.ls_residual_rms).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((f.residual_rms - ls.residual_rms).cwiseAbs().maxCoeff(), 1e-9);  // same factors
}

// A log of an arm whose link 2 has a negative inertia about its joint (θ₃ < 0): the least-
// squares fit reproduces it; the feasible fit cannot, fits worse, and every body is realizable.
TEST_F(FeasibleFitTest, ConstrainsAnInfeasibleLeastSquaresFit) {
  Vec theta = twin_theta();
  theta[2] = -0.02;
  synthetic_log(dir_ / "log.csv", 10.0, 1e-3, 0.6, theta);
  const IdentificationResult ls =
      identify(read_log(dir_ / "log.csv", 2, 4), *twin_.controller, asymmetric());
  ASSERT_NEAR(ls.theta[2], -0.02, 1e-4);
  const FeasibleResult f = feasible_fit(ls, standard_map(*twin_.truth));
  EXPECT_FALSE(f.ls_feasible);
  EXPECT_LT(f.ls_min_eigenvalue.minCoeff(), 0.0);
  expect_constrained(f, ls);
  EXPECT_GT(f.theta[2], 0.0);  // link 2's inertia about its joint is positive
  EXPECT_GT(f.chi2_increase, 1.0);
  EXPECT_GT(f.residual_rms.maxCoeff(), 1.5 * f.ls_residual_rms.maxCoeff());
  const StandardMap map = standard_map(*twin_.truth);
  EXPECT_LT((map.G * f.standard - f.theta).norm(), 1e-12);  // θ is what the bodies give
}

// The Panda (48 base parameters, 7 bodies) from a simulated run with ideal sensors: the
// feasible fit's bodies are realizable and it fits (almost) as well as least squares.
TEST_F(FeasibleFitTest, PandaFitIsRealizableAndCloseToLeastSquares) {
  const Config cfg = load_config(std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml",
                                 {"simulation.duration=10", "plant.friction.model=paper",
                                  "sensors.quantize=false", "sensors.velocity=ideal"});
  simulate_log(cfg, dir_ / "log.csv");
  const Robot robot = make_robot(cfg);
  const RobotModel& m = *robot.controller;
  const LogData log = read_log(dir_ / "log.csv", m.num_joints(), m.num_parameters());
  IdentifyOptions o = asymmetric();
  o.lambda_f = cfg.controller.gains.lambda_f;
  const IdentificationResult ls = identify(log, m, o);
  const FeasibleResult f = feasible_fit(ls, standard_map(*robot.truth));
  EXPECT_TRUE(f.ls_feasible);  // ideal sensors: the least-squares fit is realizable too
  expect_constrained(f, ls);
  EXPECT_EQ(f.min_eigenvalue.size(), 7);
  // Close to least squares: the RMS residual within 1 % per joint.
  for (int i = 0; i < 7; ++i) EXPECT_LT(f.residual_rms[i], 1.01 * f.ls_residual_rms[i]) << i;
  // The well-determined base parameters agree with the truth.
  const Vec truth = robot.truth->parameters();
  for (int j = 0; j < m.num_parameters(); ++j) {
    const ParameterEstimate& p = ls.parameters[static_cast<std::size_t>(j)];
    if (p.excited && p.rel_std < 0.01) {
      EXPECT_NEAR(f.theta[j], truth[j], 0.02 * std::abs(truth[j])) << p.name;
    }
  }
}

// The Panda from 10 s of its default run (quantized encoders, sigmoid friction the fit does not
// model): the least-squares bodies of the poorly excited links are not realizable; the feasible
// fit's are, at a higher weighted cost, and the well-determined base parameters barely move.
TEST_F(FeasibleFitTest, PandaFitRepairsAnInfeasibleLeastSquaresFit) {
  const Config cfg = load_config(std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml",
                                 {"simulation.duration=10"});
  simulate_log(cfg, dir_ / "log.csv");
  const Robot robot = make_robot(cfg);
  const RobotModel& m = *robot.controller;
  LogData log = read_log(dir_ / "log.csv", m.num_joints(), m.num_parameters());
  differentiate_positions(log, 100.0);
  IdentifyOptions o;
  o.lambda_f = cfg.controller.gains.lambda_f;
  const IdentificationResult ls = identify(log, m, o);
  const FeasibleResult f = feasible_fit(ls, standard_map(*robot.truth));
  ASSERT_FALSE(f.ls_feasible);
  EXPECT_FALSE(f.ls_violations.empty());
  // --urdf-out: the URDF with these bodies, loaded back by cadapt's loader (with the fitted
  // armatures, which URDF has no field for), has the fit's θ and is strictly feasible.
  const StandardMap map = standard_map(*robot.truth);
  const std::string xml = identified_urdf(read_urdf_file(cfg.robot.urdf), map, f);
  EXPECT_NE(xml.find("keeps this URDF's values"), std::string::npos);
  EXPECT_NE(xml.find("<dynamics damping="), std::string::npos);
  UrdfOptions uo;
  uo.base_link = cfg.robot.base_link;
  uo.tip_link = cfg.robot.tip_link;
  const Vec arm = f.standard.tail(7);
  uo.armature.assign(arm.data(), arm.data() + 7);
  uo.inertia_check = InertiaCheck::strict;
  const ChainModel back = load_urdf_string(xml, uo);
  const Vec theta_back = map.G * back.parameters();
  EXPECT_LT((theta_back - f.theta).norm(), 1e-12 * f.theta.norm());
  for (int b = 0; b < 7; ++b) {
    EXPECT_GT(min_pseudo_inertia_eigenvalue(back.parameters().segment<10>(10 * b)),
              0.999 * f.margin[b])
        << b;
  }
  EXPECT_THROW(identified_urdf("<robot name='x'/>", map, f), std::invalid_argument);
  EXPECT_LT(f.ls_min_eigenvalue.minCoeff(), 0.0);
  expect_constrained(f, ls);
  EXPECT_GT(f.chi2_increase, 1.0);
  for (int j = 0; j < m.num_parameters(); ++j) {
    const ParameterEstimate& p = ls.parameters[static_cast<std::size_t>(j)];
    if (p.excited && p.rel_std < 0.01) {
      EXPECT_NEAR(f.theta[j], p.value, 5.0 * p.std) << p.name;
    }
  }
}

// A log of a random arm's inverse dynamics along a seeded multisine per joint, with the twin's
// tanh friction (levels 0.5–2 N m, viscous 0.1–0.5 N m s) and white torque noise of `noise` N m.
LogData random_arm_log(const Robot& robot, const std::filesystem::path& path, double noise,
                       std::mt19937_64& rng) {
  const RobotModel& m = *robot.truth;
  const int n = m.num_joints();
  auto data = m.make_data();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> white(0.0, noise);
  Mat amp(n, 3), freq(n, 3), phase(n, 3);
  Vec fc(n), fv(n);
  for (int i = 0; i < n; ++i) {
    for (int h = 0; h < 3; ++h) {
      amp(i, h) = 0.2 + 0.3 * u(rng);
      freq(i, h) = 0.5 + 2.0 * u(rng);
      phase(i, h) = 2.0 * M_PI * u(rng);
    }
    fc[i] = 0.5 + 1.5 * u(rng);
    fv[i] = 0.1 + 0.4 * u(rng);
  }
  Vec q(n), dq(n), ddq(n);
  Mat Y(n, m.num_parameters());
  std::string s = "t";
  for (const char* g : {"q", "dq", "tau"}) {
    for (int i = 1; i <= n; ++i) s += fmt::format(",{}{}", g, i);
  }
  s += "\n";
  const double dt = 1e-3;
  for (long k = 0; k <= 8000; ++k) {
    const double t = static_cast<double>(k) * dt;
    Vec tau = Vec::Zero(n);
    // τ's mean over [t, t + dt] (Simpson), as a held torque.
    for (const auto& [w, c] : {std::pair{1.0, 0.0}, std::pair{4.0, 0.5}, std::pair{1.0, 1.0}}) {
      const double tc = t + c * dt;
      for (int i = 0; i < n; ++i) {
        q[i] = dq[i] = ddq[i] = 0.0;
        for (int h = 0; h < 3; ++h) {
          const double w_ = 2.0 * M_PI * freq(i, h), x = w_ * tc + phase(i, h);
          q[i] += amp(i, h) * std::sin(x);
          dq[i] += amp(i, h) * w_ * std::cos(x);
          ddq[i] -= amp(i, h) * w_ * w_ * std::sin(x);
        }
      }
      m.regressor(*data, q, dq, dq, ddq, Y);
      Vec f = Y * m.parameters();
      for (int i = 0; i < n; ++i) f[i] += fc[i] * std::tanh(100.0 * dq[i]) + fv[i] * dq[i];
      tau += w / 6.0 * f;
    }
    for (int i = 0; i < n; ++i) {
      q[i] = dq[i] = 0.0;
      for (int h = 0; h < 3; ++h) {
        const double w_ = 2.0 * M_PI * freq(i, h), x = w_ * t + phase(i, h);
        q[i] += amp(i, h) * std::sin(x);
        dq[i] += amp(i, h) * w_ * std::cos(x);
      }
    }
    s += fmt::format("{}", t);
    for (int i = 0; i < n; ++i) s += fmt::format(",{:.17g}", q[i]);
    for (int i = 0; i < n; ++i) s += fmt::format(",{:.17g}", dq[i]);
    for (int i = 0; i < n; ++i) s += fmt::format(",{:.17g}", tau[i] + white(rng));
    s += "\n";
  }
  write_text(path, s);
  return read_log(path, n, robot.controller->num_parameters());
}

// Random arms (4 joints, seeded): with little torque noise (0.01 N m) the least squares is
// close to the (feasible) truth, and where it is feasible the feasible fit returns the same θ;
// with much more (5 N m) the poorly excited directions make the least squares infeasible, and the
// feasible fit's weighted cost and every joint's residual stay within 10 % of the least squares'.
// Strictly feasible and converged in every case.
TEST_F(FeasibleFitTest, RandomArmsTheSameThetaWhenFeasibleWithinTenPercentWhenNot) {
  std::mt19937_64 rng(seed());
  int infeasible = 0, arms = 0;
  for (int c = 0; c < 8 && arms < 4; ++c) {
    const RandomUrdf arm = random_urdf(rng, 4, /*branches=*/false);
    const std::filesystem::path urdf = dir_ / fmt::format("arm{}.urdf", c);
    write_text(urdf, arm.xml);
    const Robot robot =
        make_robot(load_config("", {"robot.model=urdf", "robot.urdf=" + urdf.string()}));
    const StandardMap map = standard_map(*robot.truth);
    // random_urdf's inertias are positive definite, not always realizable (the triangle
    // inequality): such an arm's truth is outside the feasible set; it is not a case here.
    bool realizable = true;
    for (int b = 0; b < 4; ++b) {
      realizable = realizable && min_pseudo_inertia_eigenvalue(map.nominal.segment<10>(10 * b)) > 0;
    }
    if (!realizable) continue;
    ++arms;
    for (const double noise : {0.01, 0.5, 5.0}) {
      const LogData log = random_arm_log(robot, dir_ / "log.csv", noise, rng);
      const IdentificationResult ls = identify(log, *robot.controller);
      const FeasibleResult f = feasible_fit(ls, map);
      SCOPED_TRACE(fmt::format("arm {} noise {}: {}", c, noise, f.stop_reason));
      expect_constrained(f, ls);
      if (f.ls_feasible) {
        const double tol = 1e-3;  // of a standard deviation
        for (int j = 0; j < ls.base_parameters; ++j) {
          const ParameterEstimate& p = ls.parameters[static_cast<std::size_t>(j)];
          if (std::isfinite(p.std) && p.std > 0.0) {
            EXPECT_NEAR(f.theta[j], ls.theta[j], tol * p.std + 1e-9 * std::abs(ls.theta[j]))
                << p.name;
          }
        }
      } else {
        ++infeasible;
        for (int i = 0; i < 4; ++i) EXPECT_LT(f.residual_rms[i], 1.1 * f.ls_residual_rms[i]) << i;
      }
      if (noise < 0.1) {  // the truth
        EXPECT_LT((f.theta - robot.truth->parameters()).norm(),
                  3e-3 * robot.truth->parameters().norm());
      }
    }
  }
  EXPECT_EQ(arms, 4);
  EXPECT_GT(infeasible, 0);  // the noisy logs exercise the constrained case
}

}  // namespace
}  // namespace cadapt::test
