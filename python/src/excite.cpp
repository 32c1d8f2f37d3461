// Exciting trajectories (docs/identification.md, "Exciting trajectories"): excite() over the
// experiment layer the command line calls, the GIL released while C++ runs, Ctrl-C turned into
// its stop request.

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <limits>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "cadapt/experiment/excitation.hpp"
#include "cadapt/experiment/html_reports.hpp"
#include "cadapt/io/output_dir.hpp"
#include "interruptible.hpp"
#include "yaml_object.hpp"

namespace cadapt::python {
namespace {

// Extremes at the samples or bounds over all t (the same type).
py::dict extremes_dict(const TrajectoryExtremes& e) {
  py::dict d;
  d["q_min"] = to_numpy(e.q_min);
  d["q_max"] = to_numpy(e.q_max);
  d["dq_max"] = to_numpy(e.dq_max);
  d["ddq_max"] = to_numpy(e.ddq_max);
  return d;
}

py::dict excite_impl(const std::string& config_path, const std::vector<std::string>& sets,
                     const ExciteSettings& settings, const std::string& out, bool force,
                     bool plots) {
  Excitation e;
  FiguresResult figures;
  std::string folder;
  run_interruptibly([&](const std::atomic<bool>* stop) {
    const Config cfg = load_config(config_path, sets);
    const Robot robot = make_robot(cfg);
    if (!settings.max_acceleration.empty() &&
        static_cast<Eigen::Index>(settings.max_acceleration.size()) != cfg.trajectory.b.size()) {
      throw std::invalid_argument(fmt::format("max_acceleration: {} values for {} joints",
                                              settings.max_acceleration.size(),
                                              cfg.trajectory.b.size()));
    }
    ExciteSettings s = settings;
    if (!config_path.empty()) s.config_paths = {config_path};
    s.overrides = sets;
    s.stop_request = stop;  // Ctrl-C: nothing written, KeyboardInterrupt (figures: results kept)
    e = excite_configured(cfg, robot, s);
    if (!out.empty()) {
      OutputDir dir(out, "excite", force);
      figures = dir.writing([&] {
        const FiguresResult f = write_excitation(dir.staging(), e, plots);
        write_excitation_report(dir.staging(), e, cfg);  // as the command line (docs/report.md)
        return f;
      });
      dir.commit();
      folder = dir.final_path().string();
    }
    e.options.stop_request = nullptr;  // the flag ends with this call; the result outlives it
  });
  const ExciteResult& r = e.result;
  py::dict d;
  d["condition_initial"] = r.condition_initial;
  d["condition_optimized"] = r.condition_optimized;
  d["logdet_initial"] = r.logdet_initial;
  d["logdet_optimized"] = r.logdet_optimized;
  d["criterion"] = std::string(to_string(r.criterion));
  d["torque_fraction"] = e.torque_fraction;
  d["torque_scale"] = r.torque_scale;
  d["damping_fraction"] = e.damping_fraction;
  d["damping_rate_initial"] = r.damping_rate_initial;
  d["damping_rate"] = r.damping_rate_optimized;
  d["min_damping_rate"] = e.limits.damping.size() > 0 ? e.limits.min_damping_rate
                                                      : std::numeric_limits<double>::quiet_NaN();
  d["torque_peaks_initial"] = to_numpy(r.torque_peaks_initial);
  d["torque_peaks"] = to_numpy(r.torque_peaks_optimized);
  if (e.check.run) {
    const Metrics& m = e.check.metrics;
    py::dict c;
    c["trackable"] = e.check.trackable;
    c["verdict"] = e.check.verdict;
    c["status"] = m.status;
    c["stop_reason"] = m.stop_reason;
    c["stop_time"] = m.stop_time;
    c["rms_error_tail"] = m.rms_error_tail;
    c["saturation_time"] = m.saturation_time;
    c["max_abs_tau"] = m.max_abs_tau;
    d["check"] = c;
  } else {
    d["check"] = py::none();
  }
  d["amplitudes_initial"] = to_numpy(r.initial.harmonic_amplitude);
  d["phases_initial"] = to_numpy(r.initial.harmonic_phase);
  d["amplitudes"] = to_numpy(r.optimized.harmonic_amplitude);
  d["phases"] = to_numpy(r.optimized.harmonic_phase);
  d["extremes_initial"] = extremes_dict(r.extremes_initial);
  d["extremes"] = extremes_dict(r.extremes_optimized);
  d["bounds_initial"] = extremes_dict(r.bounds_initial);
  d["bounds"] = extremes_dict(r.bounds_optimized);
  d["initial_within_limits"] = r.initial_within_limits;
  py::dict limits;
  limits["q_min"] = to_numpy(e.limits.q_min);
  limits["q_max"] = to_numpy(e.limits.q_max);
  limits["dq_max"] = to_numpy(e.limits.dq_max);
  limits["ddq_max"] = to_numpy(e.limits.ddq_max);
  limits["tau_max"] = to_numpy(e.limits.tau_max);
  d["limits"] = limits;
  d["limits_hold"] = e.limits_hold;
  d["evaluations"] = r.evaluations;
  d["stop_reason"] = r.stop_reason;
  const std::string yaml = excitation_yaml(r);
  d["yaml"] = yaml;
  d["fragment"] = config_from_yaml(YAML::Load(yaml));
  d["markdown"] = excitation_markdown(e);
  d["folder"] = folder.empty() ? py::object(py::none()) : py::object(py::str(folder));
  d["figures_message"] = figures.ok ? std::string() : figures.message;
  return d;
}

}  // namespace

void bind_excite(py::module_& m) {
  m.def("_excite", [](const std::string& config_path, const std::vector<std::string>& sets,
                      const std::vector<double>& max_acceleration, double margin,
                      double speed_fraction, double sample_time, int max_evaluations,
                      const std::string& out, bool force, bool plots, double torque_fraction,
                      const std::string& criterion, bool check, double damping_fraction) {
    ExciteSettings s;
    s.max_acceleration = max_acceleration;
    s.margin = margin;
    s.speed_fraction = speed_fraction;
    s.sample_time = sample_time;
    s.max_evaluations = max_evaluations;
    s.torque_fraction = torque_fraction;
    if (criterion != "cond" && criterion != "logdet") {
      throw std::invalid_argument(
          fmt::format("criterion '{}': expected 'cond' or 'logdet'", criterion));
    }
    s.criterion = criterion == "logdet" ? ExciteCriterion::kLogDet : ExciteCriterion::kCondition;
    s.check = check;
    s.damping_fraction = damping_fraction;
    return excite_impl(config_path, sets, s, out, force, plots);
  });
  m.def("excite_available", &excite_available, "Whether this build has NLopt (excite() needs it).");
}

}  // namespace cadapt::python
