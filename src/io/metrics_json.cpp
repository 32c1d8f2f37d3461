#include "cadapt/io/metrics_json.hpp"

#include <fmt/format.h>

#include <cmath>

#include "cadapt/io/json.hpp"

namespace cadapt {

std::string to_json(const Metrics& m) {
  std::string s = "{\n";
  auto num = [&](const char* k, double v) {
    s += fmt::format("  \"{}\": {},\n", k, json_number(v));
  };
  auto arr = [&](const char* k, const std::vector<double>& v) {
    s += fmt::format("  \"{}\": {},\n", k, json_array(v));
  };
  s += fmt::format("  \"status\": {},\n", json_string(m.status));
  if (m.status != "completed") {
    s += fmt::format("  \"stop_reason\": {},\n  \"stop_time\": {},\n", json_string(m.stop_reason),
                     json_number(m.stop_time));
  }
  if (!m.safety_reason.empty()) {
    s += fmt::format(
        "  \"safety_event\": {{\"reason\": {}, \"time\": {}, \"joint\": {}, "
        "\"value\": {}}},\n",
        json_string(m.safety_reason), json_number(m.safety_time),
        m.safety_joint > 0 ? std::to_string(m.safety_joint) : "null", json_number(m.safety_value));
  }
  num("joints", m.joints);
  num("parameters", m.parameters);
  s += fmt::format("  \"joint_names\": {},\n", json_array(m.joint_names));
  s += fmt::format("  \"parameter_names\": {},\n", json_array(m.parameter_names));
  num("duration", m.duration);
  num("tail_start", m.tail_start);
  num("steps", static_cast<double>(m.steps));
  arr("rms_error", m.rms_error);
  arr("max_abs_error", m.max_abs_error);
  arr("rms_error_tail", m.rms_error_tail);
  arr("max_abs_error_tail", m.max_abs_error_tail);
  arr("rms_tau", m.rms_tau);
  arr("max_abs_tau", m.max_abs_tau);
  arr("saturation_time", m.saturation_time);
  arr("energy", m.energy);
  arr("settle_time_1mrad", m.settle_time);
  arr("theta_final", m.theta_final);
  arr("theta_true", m.theta_true);
  arr("theta_rel_error", m.theta_rel_error);
  num("theta_error_norm_final", m.theta_error_norm_final);
  num("theta_learn_time_10pct", m.theta_learn_time_10);
  num("theta_learn_time_5pct", m.theta_learn_time_5);
  arr("fc_final", m.fc_final);
  arr("fv_final", m.fv_final);
  arr("fc_true", m.fc_true);
  arr("fv_true", m.fv_true);
  arr("fc_rel_error", m.fc_rel_error);
  arr("fv_rel_error", m.fv_rel_error);
  num("V_initial", m.V_initial);
  num("V_final", m.V_final);
  num("pe_min_eig", m.pe_min_eig);
  s += fmt::format("  \"V_max_increase\": {}\n}}\n", json_number(m.V_max_increase));
  return s;
}

}  // namespace cadapt
