#pragma once
/// @file benchmark.hpp
/// Self-timing of the hot paths (what `cadapt bench` prints): the control step, one RK4 plant
/// substep and the whole closed-loop simulation, each measured with std::chrono::steady_clock as
/// the median of several repetitions of batches. The Google-Benchmark suite in bench/ measures
/// the same and more; this one needs no extra library and runs on any installed cadapt.

#include <limits>
#include <string>
#include <vector>

#include "cadapt/config/config.hpp"
#include "cadapt/control/trajectory.hpp"
#include "cadapt/types.hpp"

namespace cadapt {

struct Scenario;

/// One window of a closed-loop run recorded for replay: the controller's inputs and its torque at
/// every period, and the plant state at the window's start (what the benchmarks time a
/// controller or plant on, without the rest of the loop).
struct ClosedLoopRecording {
  std::vector<double> t;             ///< Sample times of the window [s].
  Mat q_m, dq_m, tau;                ///< Measurements and torque, n × length, a column a period.
  std::vector<TrajectoryPoint> ref;  ///< Desired motion at each period.
  Vec q0, dq0;                       ///< Plant state at t[0].
  double t0 = 0.0;                   ///< t[0] [s].
  long length() const { return static_cast<long>(t.size()); }
};

/// Runs the closed loop of `sc` (plant, sensors, trajectory, controller as `simulate` does, from
/// the configured initial state; no supervisor, faults or logging) and records periods
/// [start, start + length). Not real-time safe. Throws std::runtime_error if the torque becomes
/// non-finite while recording (e.g. forward Euler past its stability limit).
ClosedLoopRecording record_closed_loop(Scenario& sc, long start, long length);

/// What `run_benchmark` measures and how long it tries.
struct BenchmarkOptions {
  Config config;       ///< Scenario measured (default: the paper experiment, docs/theory.md §2.4).
  bool quick = false;  ///< Fewer repetitions and a 10 s simulation instead of the full run.
  int repetitions = 0;     ///< Timed batches of 10⁴ steps each (0: 20, quick 10; at least 10).
  int sim_runs = 0;        ///< Timed simulation runs (0: 5, quick 3).
  bool log_to_csv = true;  ///< Simulation writes log.csv to a temporary folder (deleted after).
};

/// Medians measured by `run_benchmark`.
struct BenchmarkResult {
  double control_step_ns = 0.0;   ///< Median time of one control step (`Controller::update`) [ns].
  double plant_substep_ns = 0.0;  ///< Median time of one RK4 plant substep [ns].
  double sim_realtime_factor = 0.0;  ///< Simulated seconds per wall-clock second of `simulate` [-].
  double control_period_share = 0.0;  ///< control_step_ns / T_s: share of the period used [-].
  double sim_wall_s = 0.0;            ///< Median wall time of one simulation run [s].
  double sim_duration_s = 0.0;        ///< Simulated time of one run (less if it stopped) [s].
  double sample_time_s = 0.0;         ///< Control period T_s of the scenario [s].
  long control_steps = 0;             ///< Timed control steps (all batches, warm-up excluded).
  long plant_substeps = 0;            ///< Timed plant substeps (all batches, warm-up excluded).
  int repetitions = 0;                ///< Batches of the step timings.
  int sim_runs = 0;                   ///< Timed simulation runs.
  bool log_to_csv = true;             ///< Whether the simulation runs wrote a CSV log.
  std::string controller;             ///< Controller type, update, regressor, adaptation measured.
  /// With controller.adaptation least_squares or memory: the gradient law's control step on the
  /// same recording in the same run (side by side) [ns]; NaN otherwise.
  double gradient_control_step_ns = std::numeric_limits<double>::quiet_NaN();
};

/// Measures the scenario of `options.config`: records one closed-loop run's measurements and
/// torques (untimed), replays them through a fresh controller and plant in timed batches (a
/// warm-up batch first, the controller and plant reset at every wrap of the recording), then
/// times whole `simulate` runs. Not real-time safe; takes about a second (quick: a fraction).
/// Throws what `build_scenario` throws on a bad configuration, std::runtime_error if the replayed
/// controller produces a non-finite torque or the temporary log cannot be written.
BenchmarkResult run_benchmark(const BenchmarkOptions& options = {});

/// The result as a JSON object (one key per field of BenchmarkResult).
std::string to_json(const BenchmarkResult& result);

}  // namespace cadapt
