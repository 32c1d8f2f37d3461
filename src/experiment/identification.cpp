// `cadapt identify` on a configuration: the log read as identification reads it and the report
// assembled (docs/identification.md), for the command line and the Python module alike.

#include "cadapt/experiment/identification.hpp"

#include <fmt/format.h>

#include <cmath>
#include <system_error>

#include "cadapt/ident/feasible.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

void form_velocity(LogData& log, const IdentifySettings& s) {
  if (!(s.velocity_cutoff >= 0.0) || !std::isfinite(s.velocity_cutoff)) {
    throw std::invalid_argument(
        fmt::format("velocity cutoff {}: expected a finite number >= 0 [Hz]", s.velocity_cutoff));
  }
  if (s.central_velocity) differentiate_positions(log, s.velocity_cutoff);
}

// Two sample times that are not the same to 1e-6 relative.
bool differs(double a, double b) { return std::abs(a - b) > 1e-6 * a; }

}  // namespace

fs::path log_configuration(const fs::path& log) {
  const fs::path beside = log.parent_path() / "config.yaml";
  std::error_code ec;
  return fs::is_regular_file(beside, ec) ? beside : fs::path();
}

LogData identification_log(const fs::path& path, const RobotModel& model,
                           const IdentifySettings& settings) {
  LogData log = read_log(path, model.num_joints(), model.num_parameters(), settings.signals);
  form_velocity(log, settings);
  return log;
}

LogData identification_log(const CsvColumns& table, const std::string& source,
                           const RobotModel& model, const IdentifySettings& settings) {
  LogData log =
      log_from_columns(table, source, model.num_joints(), model.num_parameters(), settings.signals);
  form_velocity(log, settings);
  return log;
}

IdentificationReport identify_configured(const Config& cfg, const Robot& robot, const LogData& log,
                                         const std::string& log_file, const LogData* validation,
                                         const std::string& validation_file,
                                         const IdentifySettings& settings) {
  const RobotModel& model = *robot.controller;
  IdentificationReport r;
  r.options.lambda_f = cfg.controller.gains.lambda_f;
  r.options.tanh_slope = cfg.controller.tanh_slope;
  r.options.asymmetric_coulomb = settings.asymmetric;
  r.options.settle = settings.settle;
  r.options.stop_request = settings.stop_request;
  r.model = model.name();
  r.log_file = log_file;
  r.signals = fmt::format("{}, {}, tau", log.position_prefix, log.velocity_prefix);
  r.result = identify(log, model, r.options);
  if (settings.feasible) {
    // Without NLopt, feasible_fit says so (std::runtime_error, as excite).
    // The configured robot's inertias fill what the data do not determine (theory.md §11.6).
    r.feasible = feasible_fit(r.result, standard_map(*robot.truth));
  }
  r.fit = predict(log, model, r.result, r.options);
  r.theta_online = log.theta_online;
  r.fc_online = log.fc_online;
  r.fv_online = log.fv_online;
  if (differs(log.sample_time, cfg.simulation.sample_time)) {
    r.result.warnings.push_back(fmt::format(
        "the log's spacing {:g} s is not the control period {:g} s of the configuration (a "
        "decimated log?): the torque is then not constant between samples and the filtered "
        "torque is approximate",
        log.sample_time, cfg.simulation.sample_time));
  }
  if (validation != nullptr) {
    r.validation_file = validation_file;
    r.validation = predict(*validation, model, r.result, r.options);
    // Predicted with the filter at its own spacing, so the values apply; but its filtered torque
    // is another signal than the fitted one's, and its RMS not comparable to the fit's.
    if (differs(validation->sample_time, log.sample_time)) {
      r.result.warnings.push_back(fmt::format(
          "the validation log's spacing {:g} s is not the identified log's {:g} s: its "
          "filtered torque is sampled differently{}, so its RMS error is not comparable with "
          "the fit's",
          validation->sample_time, log.sample_time,
          differs(validation->sample_time, cfg.simulation.sample_time)
              ? fmt::format(" (and, not at the control period {:g} s, approximate)",
                            cfg.simulation.sample_time)
              : std::string()));
    }
  }
  return r;
}

}  // namespace cadapt
