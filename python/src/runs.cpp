// Configurations, scenarios and whole runs: simulate() and compare() over the library, the GIL
// released while C++ runs, Ctrl-C turned into the stop request the command line's SIGINT sets.

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <sys/mman.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <memory>
#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/experiment/compare.hpp"
#include "cadapt/experiment/run_folder.hpp"
#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/io/output_dir.hpp"
#include "interruptible.hpp"
#include "trajectory.hpp"
#include "yaml_object.hpp"

namespace cadapt::python {
namespace {

py::dict config_dict(const Config& c) { return config_from_yaml(YAML::Load(to_yaml(c))); }

Config read_config(const std::string& path, const std::vector<std::string>& overrides) {
  return load_config(path, overrides);
}

// The log in memory, column-major: one buffer of columns × max_rows doubles, written in place
// and handed to Python without a copy (a buffer-protocol object NumPy wraps on first use of
// SimulationResult.log, so a run whose log is never read never imports NumPy). The buffer asks
// for transparent huge pages: the 16 MB of the default run's log are otherwise 4000 first-touch
// page faults, which cost more than writing the values (docs/python.md, "Speed").
class LogBuffer {
 public:
  LogBuffer(std::size_t columns, std::size_t max_rows)
      : columns_(columns),
        max_rows_(max_rows),
        bytes_(round_up(columns * max_rows * sizeof(double))) {
    data_ = static_cast<double*>(std::aligned_alloc(kHugePage, bytes_));
    if (data_ == nullptr) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
    madvise(data_, bytes_, MADV_HUGEPAGE);  // advice only: without it, ordinary pages
#endif
  }
  ~LogBuffer() { std::free(data_); }
  LogBuffer(const LogBuffer&) = delete;
  LogBuffer& operator=(const LogBuffer&) = delete;
  double* column(std::size_t j) { return data_ + j * max_rows_; }
  // The filled part as a (columns, rows) float64 array, rows contiguous.
  py::buffer_info info() {
    const auto c = static_cast<py::ssize_t>(columns_);
    const auto r = static_cast<py::ssize_t>(rows);
    return py::buffer_info(data_, sizeof(double), py::format_descriptor<double>::format(), 2,
                           {c, r},
                           {static_cast<py::ssize_t>(max_rows_ * sizeof(double)),
                            static_cast<py::ssize_t>(sizeof(double))});
  }
  std::size_t rows = 0;

 private:
  static constexpr std::size_t kHugePage = std::size_t{1} << 21;
  static std::size_t round_up(std::size_t b) {
    return std::max<std::size_t>(1, (b + kHugePage - 1) / kHugePage) * kHugePage;
  }
  std::size_t columns_, max_rows_, bytes_;
  double* data_ = nullptr;
};

class ColumnLog final : public LogSink {
 public:
  explicit ColumnLog(std::size_t max_rows) : max_rows_(max_rows) {}
  void begin(const std::vector<std::string>& columns) override {
    columns_ = columns;
    buffer_ = std::make_shared<LogBuffer>(columns.size(), max_rows_);
  }
  void row(const double* values, std::size_t count) override {
    if (buffer_->rows == max_rows_) return;  // never: max_rows_ bounds the periods of the run
    for (std::size_t j = 0; j < count; ++j) buffer_->column(j)[buffer_->rows] = values[j];
    ++buffer_->rows;
  }
  // (names, the buffer: a (columns, rows) float64 array through the buffer protocol).
  py::tuple take() {
    if (!buffer_) buffer_ = std::make_shared<LogBuffer>(0, 0);
    return py::make_tuple(to_list(columns_), py::cast(std::move(buffer_)));
  }

 private:
  std::size_t max_rows_;
  std::vector<std::string> columns_;
  std::shared_ptr<LogBuffer> buffer_;
};

// A Python trajectory in a Scenario (which owns its trajectory): shares it.
class SharedTrajectory final : public Trajectory {
 public:
  explicit SharedTrajectory(std::shared_ptr<Trajectory> t) : t_(std::move(t)) {}
  int num_joints() const override { return t_->num_joints(); }
  void evaluate(double t, TrajectoryPoint& out) const override { t_->evaluate(t, out); }

 private:
  std::shared_ptr<Trajectory> t_;
};

// The supervisor's trip (None if it did not trip): reason, time [s], joint (1-based, None if
// not joint-specific), value [SI], as metrics.json's safety_* keys have them.
py::object safety_dict(const Metrics& m) {
  if (m.safety_reason.empty()) return py::none();
  py::dict d;
  d["reason"] = m.safety_reason;
  d["time"] = m.safety_time;
  d["joint"] = m.safety_joint > 0 ? py::object(py::int_(m.safety_joint)) : py::object(py::none());
  d["value"] = m.safety_value;
  return d;
}

py::dict simulate_impl(const std::string& path, const std::vector<std::string>& overrides,
                       const std::string& out, bool force, bool plots,
                       std::shared_ptr<Trajectory> trajectory) {
  const Config cfg = read_config(path, overrides);
  Scenario sc = build_scenario(cfg);
  if (trajectory) {
    const int n = sc.model->num_joints();
    if (trajectory->num_joints() != n) {
      throw py::value_error(
          fmt::format("trajectory: expected a trajectory of {} joints (the robot's), got {}", n,
                      trajectory->num_joints()));
    }
    sc.trajectory = std::make_unique<SharedTrajectory>(trajectory);
  }
  // Rows of periods k = 0..N with k % decimation == 0 (closed_loop.cpp), and one to spare.
  const long periods = std::lround(cfg.simulation.duration / cfg.simulation.sample_time);
  const auto rows = static_cast<std::size_t>(periods / cfg.log.decimation + 2);
  ColumnLog mem(rows);
  Metrics m;
  std::string folder, figures_message;
  run_interruptibly([&](const std::atomic<bool>* stop) {
    if (out.empty()) {
      m = simulate(sc, &mem, {}, stop);
      return;
    }
    OutputDir dir(out, cfg.scenario.name, force);
    const RunResult run =
        dir.writing([&] { return run_into(cfg, sc, dir.staging(), plots, &mem, {}, stop); });
    m = run.metrics;
    figures_message = run.figures_ok ? std::string() : run.figures_message;
    dir.commit();
    folder = dir.final_path().string();
  });
  py::dict r;
  r["status"] = m.status;
  r["stop_reason"] = m.stop_reason.empty() ? py::object(py::none()) : py::str(m.stop_reason);
  r["safety"] = safety_dict(m);
  r["metrics_json"] = to_json(m);
  r["log"] = mem.take();
  r["config"] = config_dict(cfg);
  r["folder"] = folder.empty() ? py::object(py::none()) : py::object(py::str(folder));
  r["figures_message"] = figures_message;
  return r;
}

py::dict compare_impl(const std::string& path, const std::vector<std::string>& overrides,
                      const std::vector<std::string>& controllers,
                      const std::vector<std::string>& frictions, const std::string& out, bool force,
                      bool plots, bool run_plots, int jobs) {
  CompareOptions o;
  o.config_path = path;
  o.overrides = overrides;
  o.controllers = controllers;
  o.frictions = frictions;
  o.out = out;
  o.force = force;
  o.figures = plots;
  o.run_figures = run_plots;
  o.jobs = jobs;
  CompareResult res;
  run_interruptibly([&](const std::atomic<bool>* stop) {
    o.stop_request = stop;
    res = compare(o);
  });
  py::list runs;
  for (const ComparedRun& run : res.runs) {
    py::dict d;
    d["friction"] = run.friction;
    d["controller"] = run.controller;
    d["outcome"] = std::string(to_string(run.outcome));
    const bool has = run.outcome == RunOutcome::kCompleted || run.outcome == RunOutcome::kStopped;
    d["metrics_json"] = has ? py::object(py::str(to_json(run.metrics))) : py::object(py::none());
    d["error"] = run.error;
    d["folder"] = run.folder.string();
    runs.append(d);
  }
  py::dict r;
  r["scenario"] = res.scenario;
  r["controllers"] = res.controllers;
  r["frictions"] = res.frictions;
  r["runs"] = runs;
  r["summary_csv"] = res.summary.csv;
  r["summary_markdown"] = res.summary.markdown;
  r["folder"] = res.folder.string();
  r["figures_message"] = res.figures_ok ? std::string() : res.figures_message;
  return r;
}

// Every object of a run, as build_scenario makes them, shared with Python.
struct PyScenario {
  std::shared_ptr<RobotModel> model;
  std::shared_ptr<FrictionModel> friction;
  std::shared_ptr<Trajectory> trajectory;
  std::shared_ptr<Controller> controller;
  std::shared_ptr<Plant> plant;
  std::shared_ptr<JointSensors> sensors;
  RunSettings settings;
  py::dict config;
};

PyScenario build_impl(const std::string& path, const std::vector<std::string>& overrides) {
  const Config cfg = read_config(path, overrides);
  Scenario sc = build_scenario(cfg);
  PyScenario p;
  p.model = std::const_pointer_cast<RobotModel>(sc.model);
  p.friction = std::const_pointer_cast<FrictionModel>(sc.friction);
  p.trajectory = std::move(sc.trajectory);
  p.controller = std::move(sc.controller);
  p.plant = std::move(sc.plant);
  p.sensors = std::move(sc.sensors);
  p.settings = sc.settings;
  p.config = config_dict(cfg);
  return p;
}

py::dict settings_dict(const RunSettings& s) {
  py::dict d;
  d["duration"] = s.duration;
  d["sample_time"] = s.sample_time;
  d["substeps"] = s.substeps;
  d["log_decimation"] = s.log_decimation;
  d["initial_q"] = to_numpy(s.initial_q);
  d["initial_dq"] = to_numpy(s.initial_dq);
  d["torque_limits"] = to_numpy(s.torque_limits);
  return d;
}

}  // namespace

void bind_runs(py::module_& m) {
  py::class_<LogBuffer, std::shared_ptr<LogBuffer>>(m, "_LogBuffer", py::buffer_protocol())
      .def_buffer(&LogBuffer::info);
  m.def("_simulate", &simulate_impl, py::arg("path"), py::arg("overrides"), py::arg("out"),
        py::arg("force"), py::arg("plots"), py::arg("trajectory"));
  m.def("_compare", &compare_impl);
  m.def("_config", [](const std::string& path, const std::vector<std::string>& overrides) {
    return config_dict(read_config(path, overrides));
  });
  m.def("_config_keys", [] {
    py::list l;
    for (const ConfigKey& k : config_keys()) {
      py::dict d;
      d["path"] = k.path;
      d["type"] = k.type;
      d["choices"] = k.choices;
      d["unit"] = k.unit;
      d["size"] = k.size;
      d["doc"] = k.doc;
      l.append(d);
    }
    return l;
  });
  py::class_<PyScenario>(
      m, "Scenario",
      "Every object of one run, built from a configuration as simulate() builds them.")
      .def_readonly("model", &PyScenario::model, "The plant's (true) RobotModel.")
      .def_readonly("friction", &PyScenario::friction, "The friction truth model.")
      .def_readonly("trajectory", &PyScenario::trajectory, "The desired trajectory.")
      .def_readonly("controller", &PyScenario::controller, "The controller (controller.type).")
      .def_readonly("plant", &PyScenario::plant, "The simulated plant (plant.backend).")
      .def_readonly("sensors", &PyScenario::sensors, "The joint sensors.")
      .def_readonly("config", &PyScenario::config, "The resolved configuration (dict).")
      .def_property_readonly(
          "settings", [](const PyScenario& s) { return settings_dict(s.settings); },
          "duration, sample_time [s], substeps, log_decimation, initial_q,\n"
          "initial_dq (n,), torque_limits (n,).");
  m.def("_build_scenario", &build_impl);
}

}  // namespace cadapt::python
