// Offline identification (docs/identification.md): identify() over the experiment layer the
// command line calls, the GIL released while C++ runs, Ctrl-C turned into its stop request.

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "cadapt/experiment/html_reports.hpp"
#include "cadapt/experiment/identification.hpp"
#include "cadapt/ident/feasible.hpp"
#include "cadapt/ident/urdf_out.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cadapt/model/urdf.hpp"
#include "interruptible.hpp"
#include "yaml_object.hpp"

namespace cadapt::python {
namespace {

// A log as Python hands it over: a path (str) or a run's log in memory, a tuple (name,
// columns, data) with data a (columns, rows) float64 array (SimulationResult's buffer).
struct LogInput {
  std::string path;  // a file; empty: the table
  std::string name;  // what messages call the table
  std::optional<CsvColumns> table;
};

LogInput log_input(const py::object& obj, const char* what) {
  LogInput in;
  if (py::isinstance<py::str>(obj)) {
    in.path = obj.cast<std::string>();
    return in;
  }
  const auto t = obj.cast<py::tuple>();
  in.name = t[0].cast<std::string>();
  const auto columns = t[1].cast<std::vector<std::string>>();
  const auto data = py::array_t<double, py::array::forcecast>::ensure(t[2]);
  if (!data || data.ndim() != 2 || static_cast<std::size_t>(data.shape(0)) != columns.size()) {
    throw py::value_error(fmt::format("{}: expected a run's log (one row per column)", what));
  }
  const auto u = data.unchecked<2>();  // any strides: the run's buffer is (columns, max rows)
  CsvColumns csv;
  csv.header = columns;
  csv.rows = static_cast<std::size_t>(data.shape(1));
  csv.data.resize(columns.size());
  for (std::size_t j = 0; j < columns.size(); ++j) {
    csv.kept.push_back(j);
    csv.data[j].resize(csv.rows);
    for (std::size_t k = 0; k < csv.rows; ++k) {
      csv.data[j][k] = u(static_cast<py::ssize_t>(j), static_cast<py::ssize_t>(k));
    }
  }
  in.table = std::move(csv);
  return in;
}

LogData read_input(const LogInput& in, const RobotModel& model, const IdentifySettings& s,
                   double lambda_f) {
  return in.table ? identification_log(*in.table, in.name, model, s, lambda_f)
                  : identification_log(in.path, model, s, lambda_f);
}

const std::string& label(const LogInput& in) { return in.table ? in.name : in.path; }

py::dict prediction_dict(const TorquePrediction& p) {
  py::dict d;
  d["t"] = to_numpy(p.t);
  d["y"] = to_numpy(p.y);
  d["y_hat"] = to_numpy(p.y_hat);
  d["rms"] = to_numpy(p.rms);
  d["torque_rms"] = to_numpy(p.torque_rms);
  return d;
}

// identify(): `config_path` and `sets` as load_config takes them; `log_config`: use the
// config.yaml next to a log file when there is one (config=None with a path).
py::dict identify_impl(const py::object& log_obj, const py::object& validate_obj,
                       const std::string& config_path, const std::vector<std::string>& sets,
                       bool log_config, const IdentifySettings& settings, const std::string& out,
                       bool force, bool plots, const std::string& urdf_out) {
  const LogInput log_in = log_input(log_obj, "log");
  std::optional<LogInput> val_in;
  if (!validate_obj.is_none()) val_in = log_input(validate_obj, "validate");
  std::string path = config_path, folder;
  if (log_config && !log_in.table) path = log_configuration(log_in.path).string();
  IdentificationReport r;
  FiguresResult figures;
  std::string urdf_text;
  run_interruptibly([&](const std::atomic<bool>* stop) {
    IdentifySettings s = settings;
    s.stop_request = stop;  // Ctrl-C: nothing written, KeyboardInterrupt (figures: results kept)
    const Config cfg = load_config(path, sets);
    if (!urdf_out.empty()) {  // the command line's --urdf-out (implies feasible)
      check_urdf_out(urdf_out, cfg.robot.model == Config::Robot::Model::kUrdf, cfg.robot.urdf);
      s.feasible = true;
    }
    const Robot robot = make_robot(cfg);
    const double lambda_f = cfg.controller.gains.lambda_f;
    s.control_period = cfg.simulation.sample_time;
    const LogData log = read_input(log_in, *robot.controller, s, lambda_f);
    std::optional<LogData> second;
    if (val_in)
      second = read_input(*val_in, *robot.controller, validation_settings(s, log), lambda_f);
    r = identify_configured(cfg, robot, log, label(log_in), second ? &*second : nullptr,
                            val_in ? label(*val_in) : std::string(), s);
    if (!urdf_out.empty()) {
      urdf_text =
          identified_urdf(read_urdf_file(cfg.robot.urdf), standard_map(*robot.truth), *r.feasible);
    }
    if (!out.empty()) {  // everything computed: only now is a folder made
      OutputDir dir(out, "identify", force);
      figures = dir.writing([&] {
        const FiguresResult f = write_identification(dir.staging(), r, plots);
        write_identification_report(dir.staging(), r);  // as the command line (docs/report.md)
        return f;
      });
      dir.commit();
      folder = dir.final_path().string();
    }
    if (!urdf_out.empty()) write_file_atomically(urdf_out, urdf_text);
    r.options.stop_request = nullptr;  // the flag ends with this call; the result outlives it
  });
  py::dict d;
  d["json"] = identification_json(r);
  d["yaml"] = identification_yaml(r);
  d["fragment"] = config_from_yaml(YAML::Load(d["yaml"].cast<std::string>()));
  d["markdown"] = identification_markdown(r);
  d["table"] = estimates_table(r);
  d["config"] = path;
  d["covariance"] = to_numpy(r.result.covariance);
  d["fit"] = prediction_dict(r.fit);
  d["validation"] = r.validation ? py::object(prediction_dict(*r.validation)) : py::none();
  d["folder"] = folder.empty() ? py::object(py::none()) : py::object(py::str(folder));
  d["figures_message"] = figures.ok ? std::string() : figures.message;
  d["urdf"] = urdf_text.empty() ? py::object(py::none()) : py::object(py::str(urdf_text));
  return d;
}

}  // namespace

void bind_ident(py::module_& m) {
  m.def("_identify",
        [](const py::object& log, const py::object& validate, const std::string& config_path,
           const std::vector<std::string>& sets, bool log_config, const std::string& signals,
           const std::string& velocity, double velocity_cutoff, bool asymmetric, bool feasible,
           double settle, double lowpass, bool lowpass_torque, double holdout, int max_fill,
           bool torque_offsets, const std::string& columns, const std::string& out, bool force,
           bool plots, const std::string& urdf_out) {
          IdentifySettings s;
          s.signals = signals == "true" ? LogSignals::kTrue : LogSignals::kMeasured;
          s.central_velocity = velocity == "central";
          s.velocity_cutoff = velocity_cutoff;
          s.asymmetric = asymmetric;
          s.feasible = feasible;
          s.settle = settle;
          s.lowpass = lowpass;
          s.lowpass_torque = lowpass_torque;
          s.holdout = holdout;
          s.grid.max_fill = max_fill;
          s.torque_offsets = torque_offsets;
          if (!columns.empty()) s.columns = parse_column_map(columns);
          return identify_impl(log, validate, config_path, sets, log_config, s, out, force, plots,
                               urdf_out);
        });
  m.def("feasible_available", &feasible_available,
        "Whether this build has Ipopt (identify(feasible=True) needs it).");
}

}  // namespace cadapt::python
