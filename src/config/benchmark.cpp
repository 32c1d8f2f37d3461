#include "cadapt/config/benchmark.hpp"

#include <fmt/format.h>
#include <stdlib.h>  // mkdtemp (POSIX)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <vector>

#include "cadapt/config/factory.hpp"
#include "cadapt/io/csv_log.hpp"

namespace cadapt {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

/// A temporary folder, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "cadapt_bench_XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) {
      throw std::runtime_error("cadapt bench: cannot create a temporary folder in " +
                               std::filesystem::temp_directory_path().string());
    }
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace

ClosedLoopRecording record_closed_loop(Scenario& sc, long start, long length) {
  const int n = sc.model->num_joints();
  const double Ts = sc.settings.sample_time;
  const int substeps = sc.settings.substeps;
  ClosedLoopRecording r;
  r.t.resize(static_cast<std::size_t>(length));
  r.q_m = r.dq_m = r.tau = Mat::Zero(n, length);
  r.ref.assign(static_cast<std::size_t>(length), TrajectoryPoint(n));
  sc.plant->reset(sc.settings.initial_q, sc.settings.initial_dq, 0.0);
  sc.sensors->reset(sc.settings.initial_q, sc.settings.initial_dq);
  sc.controller->reset(0.0, sc.settings.initial_q, sc.settings.initial_dq);
  TrajectoryPoint ref(n);
  Vec q_m(n), dq_m(n), tau(n);
  for (long k = 0; k < start + length; ++k) {
    const double t = static_cast<double>(k) * Ts;
    if (k == start) {
      r.q0 = sc.plant->q();
      r.dq0 = sc.plant->dq();
      r.t0 = t;
    }
    sc.sensors->measure(sc.plant->q(), sc.plant->dq(), q_m, dq_m);
    sc.trajectory->evaluate(t, ref);
    sc.controller->update(t, q_m, dq_m, ref, tau);
    if (!tau.allFinite()) {
      throw std::runtime_error(
          fmt::format("record_closed_loop: the closed loop diverged at t = {} s", t));
    }
    if (k >= start) {
      const long j = k - start;
      r.t[static_cast<std::size_t>(j)] = t;
      r.q_m.col(j) = q_m;
      r.dq_m.col(j) = dq_m;
      r.tau.col(j) = tau;
      r.ref[static_cast<std::size_t>(j)] = ref;
    }
    sc.plant->step(tau, Ts, substeps);
  }
  return r;
}

namespace {

// Batches of 10⁴ steps; at least 10 batches, i.e. 10⁵ timed control steps.
constexpr long kBatch = 10000;

// Times the control step: the recorded inputs replayed through the controller, restarted at
// every wrap of the recording. Fills control_step_ns, control_steps, control_period_share.
void time_control_step(Controller& ctrl, const ClosedLoopRecording& rec, int batches,
                       BenchmarkResult& res) {
  const long window = rec.length();
  Vec tau = Vec::Zero(rec.q_m.rows());
  double checksum = 0.0;
  long k = window;
  auto control_batch = [&](long steps) {
    const auto t0 = Clock::now();
    for (long i = 0; i < steps; ++i) {
      if (k == window) {
        k = 0;
        ctrl.reset(rec.t[0], rec.q_m.col(0), rec.dq_m.col(0));
      }
      const auto j = static_cast<std::size_t>(k);
      ctrl.update(rec.t[j], rec.q_m.col(k), rec.dq_m.col(k), rec.ref[j], tau);
      checksum += tau[0];
      ++k;
    }
    return seconds_since(t0) * 1e9 / static_cast<double>(steps);
  };
  control_batch(kBatch);  // warm-up
  std::vector<double> per_step;
  for (int b = 0; b < batches; ++b) per_step.push_back(control_batch(kBatch));
  if (!std::isfinite(checksum)) {
    throw std::runtime_error("cadapt bench: the replayed controller produced a non-finite torque");
  }
  res.control_step_ns = median(per_step);
  res.control_steps = static_cast<long>(batches) * kBatch;
  res.control_period_share = res.control_step_ns * 1e-9 / res.sample_time_s;
}

// Times the plant substep: the recorded torques replayed from the recorded start state. Fills
// plant_substep_ns and plant_substeps.
void time_plant_substep(Plant& plant, const ClosedLoopRecording& rec, int substeps, int batches,
                        BenchmarkResult& res) {
  const long window = rec.length();
  const double Ts = res.sample_time_s;
  const long periods_per_batch = std::max(1L, kBatch / std::max(1, substeps));
  long k = window;
  auto plant_batch = [&]() {
    const auto t0 = Clock::now();
    for (long i = 0; i < periods_per_batch; ++i) {
      if (k == window) {
        k = 0;
        plant.reset(rec.q0, rec.dq0, rec.t0);
      }
      plant.step(rec.tau.col(k), Ts, substeps);
      ++k;
    }
    return seconds_since(t0) * 1e9 / static_cast<double>(periods_per_batch * substeps);
  };
  plant_batch();  // warm-up
  std::vector<double> per_step;
  for (int b = 0; b < batches; ++b) per_step.push_back(plant_batch());
  if (!plant.q().allFinite() || !plant.dq().allFinite()) {
    throw std::runtime_error("cadapt bench: the replayed plant state became non-finite");
  }
  res.plant_substep_ns = median(per_step);
  res.plant_substeps = static_cast<long>(batches) * periods_per_batch * substeps;
}

// Times whole `simulate` runs, log.csv written to a temporary folder. Fills sim_runs,
// sim_duration_s, sim_wall_s and sim_realtime_factor.
void time_simulation(const BenchmarkOptions& options, BenchmarkResult& res) {
  const Config& cfg = options.config;
  Config sim_cfg = cfg;
  if (options.quick) sim_cfg.simulation.duration = std::min(cfg.simulation.duration, 10.0);
  const int runs = options.sim_runs > 0 ? options.sim_runs : (options.quick ? 3 : 5);
  std::vector<double> walls;
  double simulated = 0.0;
  TempDir tmp;
  const std::string log_path = (tmp.path() / "log.csv").string();
  for (int r = 0; r < runs; ++r) {
    const auto t0 = Clock::now();
    Metrics m;
    if (options.log_to_csv) {
      CsvLogWriter log(log_path);
      m = simulate(sim_cfg, &log);
    } else {
      m = simulate(sim_cfg);
    }
    walls.push_back(seconds_since(t0));
    // Less than the duration if it stopped.
    simulated = static_cast<double>(m.steps) * cfg.simulation.sample_time;
  }
  res.sim_runs = runs;
  res.sim_duration_s = simulated;
  res.sim_wall_s = median(walls);
  res.sim_realtime_factor = res.sim_duration_s / res.sim_wall_s;
}

}  // namespace

BenchmarkResult run_benchmark(const BenchmarkOptions& options) {
  const Config& cfg = options.config;
  Scenario sc = build_scenario(cfg);
  const double Ts = cfg.simulation.sample_time;
  const long total_periods = std::max(1L, std::lround(cfg.simulation.duration / Ts));

  BenchmarkResult res;
  res.sample_time_s = Ts;
  res.log_to_csv = options.log_to_csv;
  res.controller =
      fmt::format("{} (update {}, regressor {}, adaptation {})", to_string(cfg.controller.type),
                  to_string(cfg.controller.update), to_string(cfg.controller.regressor),
                  to_string(cfg.controller.adaptation));
  const int batches =
      std::max(10, options.repetitions > 0 ? options.repetitions : (options.quick ? 10 : 20));
  res.repetitions = batches;

  // Record a window of the closed loop (untimed): 2 s from t = 5 s, or the first second for
  // forward Euler, shortened to the run's length.
  const bool euler = cfg.controller.update == Config::Controller::Update::kEuler;
  const long window = std::min(total_periods, euler ? 1000L : 2000L);
  const long start = euler ? 0L : std::clamp(std::lround(5.0 / Ts), 0L, total_periods - window);
  const ClosedLoopRecording rec = record_closed_loop(sc, start, window);

  time_control_step(*sc.controller, rec, batches, res);
  // Another adaptation law: the gradient law's step on the same recording, side by side.
  using Type = Config::Controller::Type;
  if (cfg.controller.adaptation != Config::Controller::Adaptation::kGradient &&
      (cfg.controller.type == Type::kCompositeFriction ||
       cfg.controller.type == Type::kComposite)) {
    Config gradient = cfg;
    gradient.controller.adaptation = Config::Controller::Adaptation::kGradient;
    Scenario gsc = build_scenario(gradient);
    BenchmarkResult g = res;
    time_control_step(*gsc.controller, rec, batches, g);
    res.gradient_control_step_ns = g.control_step_ns;
  }
  time_plant_substep(*sc.plant, rec, cfg.simulation.substeps, batches, res);
  time_simulation(options, res);
  return res;
}

std::string to_json(const BenchmarkResult& r) {
  auto num = [](double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string("null"); };
  std::string s = "{\n";
  s += fmt::format("  \"control_step_ns\": {},\n", num(r.control_step_ns));
  s += fmt::format("  \"plant_substep_ns\": {},\n", num(r.plant_substep_ns));
  s += fmt::format("  \"sim_realtime_factor\": {},\n", num(r.sim_realtime_factor));
  s += fmt::format("  \"control_period_share\": {},\n", num(r.control_period_share));
  s += fmt::format("  \"sim_wall_s\": {},\n", num(r.sim_wall_s));
  s += fmt::format("  \"sim_duration_s\": {},\n", num(r.sim_duration_s));
  s += fmt::format("  \"sample_time_s\": {},\n", num(r.sample_time_s));
  s += fmt::format("  \"control_steps\": {},\n", r.control_steps);
  s += fmt::format("  \"plant_substeps\": {},\n", r.plant_substeps);
  s += fmt::format("  \"repetitions\": {},\n", r.repetitions);
  s += fmt::format("  \"sim_runs\": {},\n", r.sim_runs);
  s += fmt::format("  \"log_to_csv\": {},\n", r.log_to_csv ? "true" : "false");
  s += fmt::format("  \"gradient_control_step_ns\": {},\n", num(r.gradient_control_step_ns));
  s += fmt::format("  \"controller\": \"{}\"\n}}\n", r.controller);
  return s;
}

}  // namespace cadapt
