// Google-Benchmark suite of cadapt's hot paths (build Release; figures are medians of
// repetitions):
//   ControlStep/<type>/<update>[/<option>]  one Controller::update of every controller variant
//   Regressor/<name>                          Y_SL, Y_p, Y_h and the two control-law forms
//   SwappingFilter, Trajectory, Sensors       the other parts of one control period
//   PlantSubstep/<friction>                   one RK4 substep of the plant (every friction model)
//   CsvRow                                    formatting one log row (33 numbers) to /dev/null
//   Simulate60s/<log>                         the whole 60 s paper scenario (log to memory, CSV,
//                                             none)
// Steps are timed on states recorded from an implicit closed-loop run and replayed; the
// controller (plant) is restarted at every wrap of the recording, so forward Euler, which
// diverges on the paper scenario after ~1.5 s (docs/theory.md §6.6), is replayed on its first
// second only.
//
// Own flags (before Google Benchmark's): --reps=N repetitions per benchmark (default 9);
// --smoke: one repetition, 1 s simulations, exit status 1 if any benchmark reports an error
// (the ctest smoke test). --benchmark_min_time defaults to 0.2 s.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cadapt/cadapt.hpp"

namespace {

using namespace cadapt;

int g_reps = 9;
bool g_smoke = false;
bool g_failed = false;

void fail(benchmark::State& state, const std::string& why) {
  g_failed = true;
  state.SkipWithError(why.c_str());
}

/// A closed-loop window (record_closed_loop: `length` consecutive control periods and the plant
/// state at the first one) with the reference velocity and acceleration q̇_r, q̈_r (29) of each
/// period, for the regressor benchmarks.
struct Recording : ClosedLoopRecording {
  Mat dq_r, ddq_r;  // n × length
};

Recording record(const std::vector<std::string>& sets, long start, long length) {
  Scenario sc = build_scenario(parse_config("", sets));
  const Mat& Lambda = *sc.controller->sliding_gain();
  Recording r;
  static_cast<ClosedLoopRecording&>(r) = record_closed_loop(sc, start, length);
  r.dq_r = r.ddq_r = Mat::Zero(sc.model->num_joints(), length);
  for (long j = 0; j < length; ++j) {
    const TrajectoryPoint& ref = r.ref[static_cast<std::size_t>(j)];
    // (29) q̇_r = q̇_d − Λ q̃, q̈_r = q̈_d − Λ q̃̇, from the measurements.
    r.dq_r.col(j) = ref.dq - Lambda * (r.q_m.col(j) - ref.q);
    r.ddq_r.col(j) = ref.ddq - Lambda * (r.dq_m.col(j) - ref.dq);
  }
  return r;
}

/// 2 s of the paper scenario from t = 5 s (implicit law): the steady part of the motion.
const Recording& steady() {
  static const Recording r = record({}, 5000, 2000);
  return r;
}
/// The first second of the paper scenario, where forward Euler is still finite.
const Recording& first_second() {
  static const Recording r = record({}, 0, 1000);
  return r;
}

// --- control step -------------------------------------------------------------------------------

void BM_ControlStep(benchmark::State& state, std::vector<std::string> sets) {
  const bool euler = std::find(sets.begin(), sets.end(), "controller.update=euler") != sets.end();
  const Recording& rec = euler ? first_second() : steady();
  Scenario sc = build_scenario(parse_config("", sets));
  Controller& ctrl = *sc.controller;
  Vec tau = Vec::Zero(ctrl.num_joints());
  long k = rec.length();
  for (auto _ : state) {
    if (k == rec.length()) {
      k = 0;
      ctrl.reset(rec.t[0], rec.q_m.col(0), rec.dq_m.col(0));
    }
    ctrl.update(rec.t[static_cast<std::size_t>(k)], rec.q_m.col(k), rec.dq_m.col(k),
                rec.ref[static_cast<std::size_t>(k)], tau);
    benchmark::DoNotOptimize(tau.data());
    ++k;
  }
  if (!tau.allFinite()) fail(state, "non-finite torque");
}

// --- regressors ---------------------------------------------------------------------------------

enum class Reg { kSL, kYp, kYh, kLawSlotineLi, kLawPaper, kFused };

void BM_Regressor(benchmark::State& state, Reg which) {
  const Recording& rec = steady();
  const TwoLinkArm arm;
  const auto data = arm.make_data();
  Mat Y = Mat::Zero(2, 4), Yp = Mat::Zero(2, 4), Yh = Mat::Zero(2, 4);
  long k = 0;
  for (auto _ : state) {
    const auto j = static_cast<std::size_t>(k);
    switch (which) {
      case Reg::kSL:  // Y(q, q̇, q̈) (11), here with q̈ = q̈_d
        arm.regressor(*data, rec.q_m.col(k), rec.dq_m.col(k), rec.dq_m.col(k), rec.ref[j].ddq, Y);
        break;
      case Reg::kYp:
        arm.momentum_regressor(*data, rec.q_m.col(k), rec.dq_m.col(k), Y);
        break;
      case Reg::kYh:
        arm.remainder_regressor(*data, rec.q_m.col(k), rec.dq_m.col(k), Y);
        break;
      case Reg::kLawSlotineLi:  // controller.regressor = slotine_li: Y_SL(q, q̇, q̇_r, q̈_r)
        arm.regressor(*data, rec.q_m.col(k), rec.dq_m.col(k), rec.dq_r.col(k), rec.ddq_r.col(k), Y);
        break;
      case Reg::kLawPaper:  // controller.regressor = paper: Y_SL(q, q̇_r, q̇_r, q̈_r)
        arm.regressor(*data, rec.q_m.col(k), rec.dq_r.col(k), rec.dq_r.col(k), rec.ddq_r.col(k), Y);
        break;
      case Reg::kFused:  // Y_SL(q, q̇, q̇_r, q̈_r), Y_p, Y_h in one call, as the law asks
        arm.regressors(*data, rec.q_m.col(k), rec.dq_m.col(k), rec.dq_r.col(k), rec.ddq_r.col(k), Y,
                       Yp, Yh);
        break;
    }
    benchmark::DoNotOptimize(Y.data());
    benchmark::ClobberMemory();
    if (++k == rec.length()) k = 0;
  }
  if (!Y.allFinite()) fail(state, "non-finite regressor");
}

// --- the rest of a control period ---------------------------------------------------------------

void BM_SwappingFilter(benchmark::State& state) {
  const Recording& rec = steady();
  const CompositeGains g = paper_gains();
  SwappingFilter filter(std::make_shared<TwoLinkArm>(), g.lambda_f, g.tanh_slope, 1e-3);
  long k = 0;
  for (auto _ : state) {
    filter.update(rec.q_m.col(k), rec.dq_m.col(k), rec.dq_m.col(k), rec.tau.col(k));
    benchmark::DoNotOptimize(filter.W().data());
    if (++k == rec.length()) {
      k = 0;
      filter.reset();
    }
  }
  if (!filter.W().allFinite()) fail(state, "non-finite W");
}

void BM_Trajectory(benchmark::State& state) {
  const SmoothMultisineTrajectory traj(paper_trajectory_parameters());
  TrajectoryPoint p(2);
  double t = 5.0;
  for (auto _ : state) {
    traj.evaluate(t, p);
    benchmark::DoNotOptimize(p.ddq.data());
    t += 1e-3;
    if (t > 60.0) t = 5.0;
  }
}

void BM_Sensors(benchmark::State& state) {
  const Recording& rec = steady();
  const Config c = load_config();
  SensorOptions o;
  o.encoder_counts = c.sensors.encoder_counts;
  JointSensors sensors(2, o);
  sensors.reset(rec.q0, rec.dq0);
  Vec q_m(2), dq_m(2);
  long k = 0;
  for (auto _ : state) {
    // The recorded measurements stand in for the true state (same magnitudes).
    sensors.measure(rec.q_m.col(k), rec.dq_m.col(k), q_m, dq_m);
    benchmark::DoNotOptimize(dq_m.data());
    if (++k == rec.length()) k = 0;
  }
}

// --- plant ------------------------------------------------------------------------------------

void BM_PlantSubstep(benchmark::State& state, const char* friction) {
  const Recording& rec = steady();
  Scenario sc = build_scenario(parse_config("", {std::string("plant.friction.model=") + friction}));
  Plant& plant = *sc.plant;
  const double Ts = sc.settings.sample_time;
  const int substeps = sc.settings.substeps;
  const double h = Ts / substeps;
  long k = rec.length(), sub = 0;
  for (auto _ : state) {
    if (k == rec.length()) {
      k = 0;
      plant.reset(rec.q0, rec.dq0, rec.t0);
    }
    // The recorded torque of period k, held over its `substeps` RK4 substeps.
    plant.step(rec.tau.col(k), h, 1);
    if (++sub == substeps) {
      sub = 0;
      ++k;
    }
  }
  if (!plant.q().allFinite() || !plant.dq().allFinite()) fail(state, "non-finite plant state");
}

// --- logging ----------------------------------------------------------------------------------

void BM_CsvRow(benchmark::State& state) {
  const Recording& rec = steady();
  CsvLogWriter log("/dev/null");
  std::vector<std::string> cols(33, "x");
  log.begin(cols);
  std::vector<double> row(cols.size());
  long k = 0;
  for (auto _ : state) {
    // A row of realistic magnitudes: the recorded signals, repeated.
    for (std::size_t i = 0; i < row.size(); ++i) {
      const long r = static_cast<long>(i % 2);
      switch (i % 4) {
        case 0:
          row[i] = rec.q_m(r, k);
          break;
        case 1:
          row[i] = rec.dq_m(r, k);
          break;
        case 2:
          row[i] = rec.tau(r, k);
          break;
        default:
          row[i] = rec.dq_r(r, k) * 1e-3;
          break;
      }
    }
    log.row(row.data(), row.size());
    if (++k == rec.length()) k = 0;
  }
  log.end();
  state.SetItemsProcessed(state.iterations() * static_cast<long>(row.size()));
}

// --- the whole scenario -------------------------------------------------------------------------

enum class Log { kMemory, kCsv, kNone };

void BM_Simulate(benchmark::State& state, Log log) {
  Config cfg;
  if (g_smoke) cfg.simulation.duration = 1.0;
  const std::string csv = (std::filesystem::temp_directory_path() /
                           ("cadapt_bench_" + std::to_string(::getpid()) + ".csv"))
                              .string();
  for (auto _ : state) {
    Metrics m;
    if (log == Log::kMemory) {
      MemoryLog sink;
      m = simulate(cfg, &sink);
      benchmark::DoNotOptimize(sink.rows().data());
    } else if (log == Log::kCsv) {
      CsvLogWriter sink(csv);
      m = simulate(cfg, &sink);
    } else {
      m = simulate(cfg);
    }
    if (m.status != "completed") fail(state, "simulation stopped: " + m.stop_reason);
  }
  std::filesystem::remove(csv);
  state.counters["realtime_factor"] =
      benchmark::Counter(cfg.simulation.duration * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void register_all() {
  auto reps = [](benchmark::internal::Benchmark* b) {
    b->Repetitions(g_reps)->ReportAggregatesOnly(true);
    return b;
  };
  struct Variant {
    const char* name;
    std::vector<std::string> sets;
  };
  const std::vector<Variant> variants = {
      {"composite_friction/implicit", {}},
      {"composite_friction/euler", {"controller.update=euler"}},
      {"composite/implicit", {"controller.type=composite"}},
      {"composite/euler", {"controller.type=composite", "controller.update=euler"}},
      {"slotine_li/implicit", {"controller.type=slotine_li"}},
      {"slotine_li/euler", {"controller.type=slotine_li", "controller.update=euler"}},
      {"composite_friction/implicit/regressor_paper", {"controller.regressor=paper"}},
      {"composite_friction/implicit/friction_filter_reference",
       {"controller.friction_filter_argument=reference"}},
      {"composite_friction/implicit/dead_zone", {"controller.dead_zone=0.002"}},
      {"composite_friction/least_squares", {"controller.adaptation=least_squares"}},
      {"composite_friction/memory", {"controller.adaptation=memory"}},
      {"composite_friction_lumped/implicit", {"controller.type=composite_friction_lumped"}},
      {"composite_friction_lumped/euler",
       {"controller.type=composite_friction_lumped", "controller.update=euler"}},
      {"pd_gravity", {"controller.type=pd_gravity"}},
      {"computed_torque", {"controller.type=computed_torque"}},
  };
  for (const auto& v : variants) {
    reps(benchmark::RegisterBenchmark((std::string("ControlStep/") + v.name).c_str(),
                                      BM_ControlStep, v.sets));
  }
  const std::pair<const char*, Reg> regs[] = {{"Y_SL", Reg::kSL},
                                              {"Y_p", Reg::kYp},
                                              {"Y_h", Reg::kYh},
                                              {"law_slotine_li", Reg::kLawSlotineLi},
                                              {"law_paper", Reg::kLawPaper},
                                              {"fused_slotine_li", Reg::kFused}};
  for (const auto& [name, r] : regs) {
    reps(benchmark::RegisterBenchmark((std::string("Regressor/") + name).c_str(), BM_Regressor, r));
  }
  reps(benchmark::RegisterBenchmark("SwappingFilter", BM_SwappingFilter));
  reps(benchmark::RegisterBenchmark("Trajectory", BM_Trajectory));
  reps(benchmark::RegisterBenchmark("Sensors", BM_Sensors));
  for (const char* f : {"none", "paper", "stribeck", "lugre"}) {
    reps(benchmark::RegisterBenchmark((std::string("PlantSubstep/") + f).c_str(), BM_PlantSubstep,
                                      f));
  }
  reps(benchmark::RegisterBenchmark("CsvRow", BM_CsvRow));
  const std::pair<const char*, Log> logs[] = {
      {"memory", Log::kMemory}, {"csv", Log::kCsv}, {"none", Log::kNone}};
  for (const auto& [name, l] : logs) {
    reps(benchmark::RegisterBenchmark((std::string("Simulate60s/") + name).c_str(), BM_Simulate, l))
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Own flags first; default --benchmark_min_time=0.2 unless given.
  std::vector<char*> args{argv[0]};
  bool min_time_given = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--smoke") == 0) {
      g_smoke = true;
    } else if (std::strncmp(argv[i], "--reps=", 7) == 0) {
      g_reps = std::max(1, std::atoi(argv[i] + 7));
    } else {
      if (std::strncmp(argv[i], "--benchmark_min_time", 20) == 0) min_time_given = true;
      args.push_back(argv[i]);
    }
  }
  if (g_smoke) g_reps = 1;
  static char default_min_time[] = "--benchmark_min_time=0.2";
  if (!min_time_given) args.push_back(default_min_time);
  int n = static_cast<int>(args.size());
  args.push_back(nullptr);
  register_all();
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return g_smoke && g_failed ? 1 : 0;
}
