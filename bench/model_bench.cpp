// Google-Benchmark suite of the n-DOF model layer on the Franka Panda (models/panda.urdf, 7
// revolute joints), with KDL's and MuJoCo's inverse dynamics on the same arm in the same binary
// so the ratios are measured side by side (docs/performance.md):
//   Chain/<algorithm>            cadapt's algorithms (src/model/)
//   KDL/ChainIdSolver_RNE        KDL 1.5, chain built from the same ChainModel
//   MuJoCo/rne                   mj_rne(flg_acc = 1) alone, kinematics and velocities done
//   MuJoCo/inverse_dynamics      mj_kinematics + mj_comPos + mj_comVel + mj_rne: q, q̇, q̈ → τ
// Every benchmark cycles through 64 seeded random states. Before timing, KDL's and MuJoCo's
// torques are checked against cadapt's RNEA (exit status 1 if they differ: KDL by more than
// 1e-9, MuJoCo by more than 1e-6, see below).
//
// Run pinned and repeated: taskset -c 0 build/bench/model_bench --benchmark_repetitions=9
//   --benchmark_report_aggregates_only=true
// Another arm: --urdf FILE [--tip LINK] (the chain from the URDF's root to LINK, default the
// loader's rule; MuJoCo loads the same file, its prismatic joints fixed, and is skipped if its
// model then has another number of degrees of freedom than the chain).

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cadapt/control/controller.hpp"
#include "cadapt/model/chain_arm.hpp"
#include "cadapt/model/friction.hpp"
#include "cadapt/model/urdf.hpp"
#include "cadapt/sim/plant.hpp"

#ifdef CADAPT_BENCH_HAS_KDL
#include <kdl/chain.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#endif
#ifdef CADAPT_BENCH_HAS_MUJOCO
#include <mujoco/mujoco.h>
#endif

namespace {

using namespace cadapt;
using Eigen::VectorXd;

constexpr int kStates = 64;

// The arm: --urdf FILE --tip LINK (default: the Panda, the loader's tip rule). The "Panda/"
// benchmarks below run on whichever arm is loaded.
std::string g_urdf = std::string(CADAPT_SOURCE_DIR) + "/models/panda.urdf";
std::string g_tip;

ChainModel load_arm() {
  UrdfOptions o;
  o.tip_link = g_tip;
  return load_urdf_file(g_urdf, o);
}

struct Arm {
  ChainModel model = load_arm();
  std::vector<VectorXd> q, dq, v, a;
  Arm() {
    std::mt19937_64 rng(20250237u);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int s = 0; s < kStates; ++s) {
      VectorXd x[4];
      for (auto& e : x) {
        e.resize(model.num_joints());
        for (int i = 0; i < model.num_joints(); ++i) e[i] = u(rng);
      }
      q.push_back(x[0]);
      dq.push_back(x[1]);
      v.push_back(x[2]);
      a.push_back(3.0 * x[3]);
    }
  }
};

const Arm& arm() {
  static const Arm a;
  return a;
}

// One benchmark per algorithm: `call(model, data, state index)`.
template <class F>
void run(benchmark::State& state, F call) {
  const Arm& A = arm();
  ChainData d(A.model);
  int s = 0;
  for (auto _ : state) {
    call(A, d, s);
    benchmark::ClobberMemory();
    s = (s + 1) % kStates;
  }
}

#define CHAIN_BENCH(NAME, EXPR)                     \
  void BM_##NAME(benchmark::State& st) {            \
    run(st, [](const Arm& A, ChainData& d, int s) { \
      const auto& m = A.model;                      \
      (void)m;                                      \
      benchmark::DoNotOptimize(EXPR);               \
    });                                             \
  }                                                 \
  BENCHMARK(BM_##NAME)->Name("Chain/" #NAME)

CHAIN_BENCH(forward_kinematics, forward_kinematics(m, d, A.q[s]).data());
CHAIN_BENCH(rnea, rnea(m, d, A.q[s], A.dq[s], A.a[s]).data());
CHAIN_BENCH(gravity, gravity(m, d, A.q[s]).data());
CHAIN_BENCH(crba, crba(m, d, A.q[s]).data());
CHAIN_BENCH(coriolis_matrix, coriolis_matrix(m, d, A.q[s], A.dq[s]).data());
CHAIN_BENCH(aba, aba(m, d, A.q[s], A.dq[s], A.a[s]).data());
CHAIN_BENCH(forward_dynamics_cholesky,
            forward_dynamics_cholesky(m, d, A.q[s], A.dq[s], A.a[s]).data());
CHAIN_BENCH(slotine_li_regressor,
            slotine_li_regressor(m, d, A.q[s], A.dq[s], A.v[s], A.a[s]).data());
CHAIN_BENCH(momentum_regressor, momentum_regressor(m, d, A.q[s], A.dq[s]).data());
CHAIN_BENCH(remainder_regressor, remainder_regressor(m, d, A.q[s], A.dq[s]).data());
CHAIN_BENCH(regressors_fused, (regressors(m, d, A.q[s], A.dq[s], A.v[s], A.a[s]), d.Y_h.data()));

// Exits with status 1 when another engine's torques differ from cadapt's RNEA.
void check_torques(const char* engine, const VectorXd& theirs, const VectorXd& ours,
                   double tol = 1e-9) {
  const double err = (theirs - ours).cwiseAbs().maxCoeff() / ours.cwiseAbs().maxCoeff();
  if (!(err < tol)) {
    std::fprintf(stderr, "model_bench: %s's torques differ from cadapt's by %.3g (relative)\n",
                 engine, err);
    std::exit(1);
  }
}

#ifdef CADAPT_BENCH_HAS_KDL
KDL::Chain kdl_chain(const ChainModel& model) {
  KDL::Chain chain;
  for (int i = 0; i < model.num_joints(); ++i) {
    const ChainJoint& j = model.joint(i);
    const spatial::Matrix3 R = j.origin.E.transpose();  // joint frame axes in the parent
    const spatial::Vector3 p = j.origin.r, axis = R * j.axis;
    KDL::Rotation rot(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                      R(2, 2));
    const KDL::Vector origin(p.x(), p.y(), p.z());
    const KDL::Joint joint(
        j.name, origin, KDL::Vector(axis.x(), axis.y(), axis.z()),
        j.type == JointType::prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
    // KDL wants m, the centre of mass and the inertia about it, in the segment's (tip) frame.
    const spatial::Params10& pi = model.body(i).inertia;
    const double m = pi[0];
    const spatial::Vector3 c = pi.segment<3>(1) / m;
    const spatial::Matrix3 Ic =
        spatial::rotational_inertia(pi) -
        m * (c.squaredNorm() * spatial::Matrix3::Identity() - c * c.transpose());
    const KDL::RigidBodyInertia I(
        m, KDL::Vector(c.x(), c.y(), c.z()),
        KDL::RotationalInertia(Ic(0, 0), Ic(1, 1), Ic(2, 2), Ic(0, 1), Ic(0, 2), Ic(1, 2)));
    chain.addSegment(KDL::Segment(model.body(i).link, joint, KDL::Frame(rot, origin), I));
  }
  return chain;
}

void BM_KdlRne(benchmark::State& state) {
  const Arm& A = arm();
  const int n = A.model.num_joints();
  const spatial::Vector3 g = A.model.spec().gravity;
  const KDL::Chain chain = kdl_chain(A.model);  // the solver keeps a reference to it
  KDL::ChainIdSolver_RNE solver(chain, KDL::Vector(g.x(), g.y(), g.z()));
  std::vector<KDL::JntArray> q(kStates, KDL::JntArray(n)), dq = q, ddq = q;
  for (int s = 0; s < kStates; ++s) {
    q[static_cast<std::size_t>(s)].data = A.q[static_cast<std::size_t>(s)];
    dq[static_cast<std::size_t>(s)].data = A.dq[static_cast<std::size_t>(s)];
    ddq[static_cast<std::size_t>(s)].data = A.a[static_cast<std::size_t>(s)];
  }
  const KDL::Wrenches f_ext(static_cast<std::size_t>(n), KDL::Wrench::Zero());
  KDL::JntArray tau(n);
  ChainData d(A.model);
  solver.CartToJnt(q[0], dq[0], ddq[0], f_ext, tau);
  check_torques("KDL", tau.data, rnea(A.model, d, A.q[0], A.dq[0], A.a[0]));
  std::size_t s = 0;
  for (auto _ : state) {
    solver.CartToJnt(q[s], dq[s], ddq[s], f_ext, tau);
    benchmark::DoNotOptimize(tau.data.data());
    s = (s + 1) % kStates;
  }
}
BENCHMARK(BM_KdlRne)->Name("KDL/ChainIdSolver_RNE");
#endif

#ifdef CADAPT_BENCH_HAS_MUJOCO
// MuJoCo's model of the same chain: the URDF without visuals, collisions and mimic tags, the
// fingers fixed and the fixed bodies fused (8 bodies, as cadapt's 7 plus the ground). MuJoCo
// diagonalizes the fused inertias with its own eigen-solver, accurate to about 1e-8 only, so its
// torques are checked to 1e-6 (tests/model/mujoco_oracle_test.cpp compares at 1e-9 with the
// inertias given in principal axes).
struct Mujoco {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  Mujoco() {
    std::ifstream in(g_urdf);
    std::stringstream text;
    text << in.rdbuf();
    std::string xml = text.str();
    for (const char* pattern : {R"(<visual>[\s\S]*?</visual>)",
                                R"(<collision>[\s\S]*?</collision>)", R"(<mimic[^>]*/>)"}) {
      xml = std::regex_replace(xml, std::regex(pattern), "");
    }
    xml = std::regex_replace(xml, std::regex(R"(type="prismatic")"), "type=\"fixed\"");
    xml = std::regex_replace(xml, std::regex(R"((<robot[^>]*>))"),
                             "$1<mujoco><compiler angle='radian' fusestatic='true' "
                             "discardvisual='true' inertiafromgeom='false'/></mujoco>");
    const std::string path = "/tmp/cadapt_model_bench_" + std::to_string(::getpid()) + ".urdf";
    std::ofstream(path) << xml;
    char error[1000] = "";
    m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
    std::remove(path.c_str());
    if (!m || m->nv != arm().model.num_joints()) {
      problem = m ? "MuJoCo's model of this URDF has another number of dofs than the chain"
                  : std::string("mj_loadXML: ") + error;
      if (g_urdf.ends_with("/models/panda.urdf")) {  // the default arm must load
        std::fprintf(stderr, "model_bench: %s\n", problem.c_str());
        std::exit(1);
      }
      return;
    }
    d = mj_makeData(m);
  }
  std::string problem;  // not empty: skip the MuJoCo benchmarks with it
  ~Mujoco() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  void set(const Arm& A, int s) {
    for (int i = 0; i < m->nv; ++i) {
      d->qpos[i] = A.q[static_cast<std::size_t>(s)][i];
      d->qvel[i] = A.dq[static_cast<std::size_t>(s)][i];
      d->qacc[i] = A.a[static_cast<std::size_t>(s)][i];
    }
  }
  void inverse_dynamics(mjtNum* tau) {
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_comVel(m, d);
    mj_rne(m, d, 1, tau);
  }
};

void check_mujoco(Mujoco& mj, const Arm& A) {
  std::vector<mjtNum> tau(static_cast<std::size_t>(mj.m->nv));
  mj.set(A, 0);
  mj.inverse_dynamics(tau.data());
  ChainData d(A.model);
  const VectorXd ours = rnea(A.model, d, A.q[0], A.dq[0], A.a[0]);
  check_torques("MuJoCo", Eigen::Map<VectorXd>(tau.data(), mj.m->nv), ours, 1e-6);
}

void BM_MujocoRne(benchmark::State& state) {
  Mujoco mj;
  if (!mj.problem.empty()) return state.SkipWithError(mj.problem.c_str());
  const Arm& A = arm();
  check_mujoco(mj, A);
  std::vector<mjtNum> tau(static_cast<std::size_t>(mj.m->nv));
  mj.set(A, 0);
  mj.inverse_dynamics(tau.data());
  for (auto _ : state) {
    mj_rne(mj.m, mj.d, 1, tau.data());
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_MujocoRne)->Name("MuJoCo/rne");

void BM_MujocoInverseDynamics(benchmark::State& state) {
  Mujoco mj;
  if (!mj.problem.empty()) return state.SkipWithError(mj.problem.c_str());
  const Arm& A = arm();
  check_mujoco(mj, A);
  std::vector<mjtNum> tau(static_cast<std::size_t>(mj.m->nv));
  int s = 0;
  for (auto _ : state) {
    mj.set(A, s);
    mj.inverse_dynamics(tau.data());
    benchmark::DoNotOptimize(tau.data());
    s = (s + 1) % kStates;
  }
}
BENCHMARK(BM_MujocoInverseDynamics)->Name("MuJoCo/inverse_dynamics");
#endif

}  // namespace

// --- the paper's law and the plant on the Panda
// ---------------------------------------------------

// One control period of the paper's law (run-time sizes, r base parameters, implicit update)
// along the seeded states: `cholesky` solves the r×r system, otherwise the Woodbury form; `law`
// the adaptation law (docs/theory.md §6.8).
void BM_ControlStep(benchmark::State& state, bool cholesky,
                    AdaptationLaw law = AdaptationLaw::kGradient) {
  const Arm& A = arm();
  const auto chain = std::make_shared<const ChainModel>(A.model);
  const auto model = std::make_shared<const ChainArm>(chain);
  const int n = model->num_joints(), p = model->num_parameters();
  CompositeGains g;
  g.Lambda = Eigen::MatrixXd::Identity(n, n) * 5.0;
  g.K_D = Eigen::MatrixXd::Identity(n, n) * 20.0;
  g.Gamma1 = Eigen::MatrixXd::Identity(p, p) * 0.1;
  g.kappa = Eigen::MatrixXd::Identity(n, n) * 0.01;
  g.Gamma2 = g.Gamma3 = Eigen::MatrixXd::Identity(n, n);
  CompositeOptions o;
  o.torque_limits = VectorXd::Constant(n, 80.0);
  o.adaptation = law;
  CompositeAdaptiveController ctrl(model->kinematics_only(), g, o);
  if (cholesky) ctrl.use_cholesky_update();
  ctrl.reset(0.0, A.q[0], A.dq[0]);
  TrajectoryPoint ref(n);
  VectorXd tau(n);
  int s = 0;
  for (auto _ : state) {
    ref.q = A.v[s];
    ref.dq = A.dq[(s + 1) % kStates];
    ref.ddq = A.a[s];
    ctrl.update(0.0, A.q[s], A.dq[s], ref, tau);
    benchmark::DoNotOptimize(tau.data());
    s = (s + 1) % kStates;
  }
  state.counters["parameters"] = p;
}
BENCHMARK_CAPTURE(BM_ControlStep, woodbury, false)->Name("Panda/control_step_woodbury");
BENCHMARK_CAPTURE(BM_ControlStep, cholesky, true)->Name("Panda/control_step_cholesky");
BENCHMARK_CAPTURE(BM_ControlStep, least_squares, false, AdaptationLaw::kLeastSquares)
    ->Name("Panda/control_step_least_squares");
BENCHMARK_CAPTURE(BM_ControlStep, memory, false, AdaptationLaw::kMemory)
    ->Name("Panda/control_step_memory");

// One RK4 plant substep (four forward dynamics, CRBA + Cholesky) with friction-free joints.
void BM_PlantSubstep(benchmark::State& state) {
  const Arm& A = arm();
  const auto model = std::make_shared<const ChainArm>(std::make_shared<const ChainModel>(A.model));
  const int n = model->num_joints();
  SimulatedPlant plant(model, std::make_shared<NoFriction>(n), VectorXd::Constant(n, 80.0));
  plant.reset(A.q[0], VectorXd::Zero(n));
  const VectorXd tau = VectorXd::Constant(n, 1.0);
  for (auto _ : state) {
    plant.step(tau, 1e-4, 1);
    benchmark::DoNotOptimize(plant.q().data());
  }
}
BENCHMARK(BM_PlantSubstep)->Name("Panda/plant_substep");

// Google Benchmark's main, after taking --urdf FILE and --tip LINK off the command line.
int main(int argc, char** argv) {
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--urdf" || a == "--tip") && i + 1 < argc) {
      (a == "--urdf" ? g_urdf : g_tip) = argv[++i];
    } else if (a.starts_with("--urdf=")) {
      g_urdf = a.substr(7);
    } else if (a.starts_with("--tip=")) {
      g_tip = a.substr(6);
    } else if (a == "--urdf" || a == "--tip") {
      std::fprintf(stderr, "model_bench: %s needs a value\n", a.c_str());
      return 2;
    } else {
      rest.push_back(argv[i]);
    }
  }
  try {
    const ChainModel& m = arm().model;  // load it now: a bad file is reported before timing
    std::fprintf(stderr, "model_bench: %s, %d joints, %s to %s\n", m.spec().name.c_str(),
                 m.num_joints(), m.spec().base_link.c_str(), m.spec().tip_link.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "model_bench: %s\n", e.what());
    return 2;
  }
  int rc = static_cast<int>(rest.size());
  benchmark::Initialize(&rc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rc, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
