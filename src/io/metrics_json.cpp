#include "cadapt/io/metrics_json.hpp"

#include <fmt/format.h>

#include <cmath>

namespace cadapt {

namespace {
std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{}", v);
}
// Length of the well-formed UTF-8 sequence at s[i] (1–4), or 0 if it is not one (a stray
// continuation byte, an overlong form, a surrogate, beyond U+10FFFF, cut short).
std::size_t utf8_length(const std::string& s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  const std::size_t len = c < 0x80           ? 1
                          : (c >> 5) == 0x6  ? 2
                          : (c >> 4) == 0xE  ? 3
                          : (c >> 3) == 0x1E ? 4
                                             : 0;
  if (len == 0 || i + len > s.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((b(k) & 0xC0) != 0x80) return 0;
  }
  if (len == 2 && c < 0xC2) return 0;                   // overlong
  if (len == 3 && c == 0xE0 && b(1) < 0xA0) return 0;   // overlong
  if (len == 3 && c == 0xED && b(1) >= 0xA0) return 0;  // surrogate
  if (len == 4 && (c > 0xF4 || (c == 0xF0 && b(1) < 0x90) || (c == 0xF4 && b(1) >= 0x90))) {
    return 0;  // overlong, > U+10FFFF
  }
  return len;
}

// A JSON string: names come from URDF files, so every quote, backslash and control character is
// escaped and any byte that is not well-formed UTF-8 becomes U+FFFD.
std::string json_string(const std::string& v) {
  std::string s = "\"";
  for (std::size_t i = 0; i < v.size();) {
    const auto c = static_cast<unsigned char>(v[i]);
    const std::size_t len = utf8_length(v, i);
    if (len == 0) {
      s += "\\ufffd";
      ++i;
      continue;
    }
    if (c == '"' || c == '\\') {
      s += '\\';
      s += v[i];
    } else if (c < 0x20 || c == 0x7f) {
      s += fmt::format("\\u{:04x}", c);
    } else {
      s.append(v, i, len);
    }
    i += len;
  }
  return s + '"';
}
std::string json_strings(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json_string(v[i]);
  return s + "]";
}
std::string json_array(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json_number(v[i]);
  return s + "]";
}
}  // namespace

std::string to_json(const Metrics& m) {
  std::string s = "{\n";
  auto num = [&](const char* k, double v) {
    s += fmt::format("  \"{}\": {},\n", k, json_number(v));
  };
  auto arr = [&](const char* k, const std::vector<double>& v) {
    s += fmt::format("  \"{}\": {},\n", k, json_array(v));
  };
  s += fmt::format("  \"status\": \"{}\",\n", m.status);
  if (m.status != "completed") {
    s += fmt::format("  \"stop_reason\": \"{}\",\n  \"stop_time\": {},\n", m.stop_reason,
                     json_number(m.stop_time));
  }
  if (!m.safety_reason.empty()) {
    s += fmt::format(
        "  \"safety_event\": {{\"reason\": \"{}\", \"time\": {}, \"joint\": {}, "
        "\"value\": {}}},\n",
        m.safety_reason, json_number(m.safety_time),
        m.safety_joint > 0 ? std::to_string(m.safety_joint) : "null", json_number(m.safety_value));
  }
  num("joints", m.joints);
  num("parameters", m.parameters);
  s += fmt::format("  \"joint_names\": {},\n", json_strings(m.joint_names));
  s += fmt::format("  \"parameter_names\": {},\n", json_strings(m.parameter_names));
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
