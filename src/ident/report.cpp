#include "cadapt/ident/report.hpp"

#include <fmt/format.h>

#include <cmath>

#include "cadapt/io/json.hpp"

namespace cadapt {
namespace {

// YAML flow list in shortest round-trip form (a non-finite value cannot be an initial value:
// written as 0 and said in the header).
std::string yaml_list(const Vec& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    s += (i ? ", " : "") + (std::isfinite(v[i]) ? fmt::format("{}", v[i]) : std::string("0"));
  }
  return s + "]";
}

// The online estimate in the log of unknown j (NaN if the log has none for it).
double online_value(const IdentificationReport& r, std::size_t j) {
  const IdentificationResult& x = r.result;
  const auto p = static_cast<std::size_t>(x.base_parameters);
  const auto n = static_cast<std::size_t>(x.joints);
  double v = std::nan("");
  if (j < p && r.theta_online.size()) {
    v = r.theta_online[static_cast<Eigen::Index>(j)];
  } else if (!x.asymmetric_coulomb && j >= p && j < p + n && r.fc_online.size()) {
    v = r.fc_online[static_cast<Eigen::Index>(j - p)];
  } else if (const std::size_t fv0 =
                 x.parameters.size() - n - static_cast<std::size_t>(x.tau_offset.size());
             j >= fv0 && j < fv0 + n && r.fv_online.size()) {
    v = r.fv_online[static_cast<Eigen::Index>(j - fv0)];
  }
  return v;
}

std::string fmt_or_dash(double v, const char* spec) {
  return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : std::string("—");
}

std::string feasible_json(const FeasibleResult& f, bool asymmetric) {
  std::string s = "{\n";
  auto put = [&](const char* key, const std::string& value) {
    s += fmt::format("    \"{}\": {},\n", key, value);
  };
  put("estimates", json_array(f.x));
  put("theta", json_array(f.theta));
  put("fc", json_array(f.fc));
  if (asymmetric) {
    put("fc_pos", json_array(f.fc_pos));
    put("fc_neg", json_array(f.fc_neg));
  }
  put("fv", json_array(f.fv));
  if (f.tau_offset.size()) put("tau_offset", json_array(f.tau_offset));
  put("residual_rms", json_array(f.residual_rms));
  put("ls_residual_rms", json_array(f.ls_residual_rms));
  put("chi2_increase", json_number(f.chi2_increase));
  put("bodies", json_array(f.bodies));
  put("min_eigenvalue", json_array(f.min_eigenvalue));
  put("ls_min_eigenvalue", json_array(f.ls_min_eigenvalue));
  put("ls_feasible", f.ls_feasible ? "true" : "false");
  put("ls_violations", json_array(f.ls_violations));
  put("standard", json_array(f.standard));
  put("margin", json_array(f.margin));
  put("evaluations", std::to_string(f.evaluations));
  put("iterations", std::to_string(f.iterations));
  put("converged", f.converged ? "true" : "false");
  s += fmt::format("    \"stop_reason\": {}\n  }}", json_string(f.stop_reason));
  return s;
}

// The least-squares fit against the feasible one, per unknown and per body.
std::string feasible_markdown(const IdentificationReport& r) {
  const FeasibleResult& f = *r.feasible;
  const IdentificationResult& x = r.result;
  std::string s = fmt::format(
      "## Physically consistent fit (--feasible)\n\n"
      "Every body's standard parameters through the log-Cholesky parameterization (a positive-"
      "definite pseudo-inertia), armatures and friction >= 0, fitted to the same weighted stack "
      "(Ipopt, {} iterations: {}{}); identified.yaml carries these values. Every body's smallest "
      "eigenvalue is at least its margin ({:g} of the configured body's largest). The "
      "least-squares fit is {}; the weighted cost rose by {:.4g} (chi-square units).\n\n"
      "| parameter | least squares | feasible |\n|---|---|---|\n",
      f.iterations, f.stop_reason, f.converged ? "" : ", NOT converged", f.relative_margin,
      f.ls_feasible ? "physically consistent" : "NOT physically consistent", f.chi2_increase);
  for (std::size_t j = 0; j < x.parameters.size(); ++j) {
    s += fmt::format("| {} | {:.6g} | {:.6g} |\n", x.parameters[j].name,
                     x.x[static_cast<Eigen::Index>(j)], f.x[static_cast<Eigen::Index>(j)]);
  }
  s +=
      "\n| body | min eigenvalue of J, least squares [kg m²] | feasible [kg m²] |\n|---|---|---|\n";
  for (std::size_t b = 0; b < f.bodies.size(); ++b) {
    const auto i = static_cast<Eigen::Index>(b);
    s += fmt::format("| {} | {:.4g} | {:.4g} |\n", f.bodies[b], f.ls_min_eigenvalue[i],
                     f.min_eigenvalue[i]);
  }
  for (const auto& v : f.ls_violations) s += "\nLeast squares infeasible: " + v + ".";
  s += "\n\n| joint | RMS of y − ŷ, least squares [N m] | feasible [N m] |\n|---|---|---|\n";
  for (int i = 0; i < x.joints; ++i) {
    s += fmt::format("| {} | {:.4g} | {:.4g} |\n", i + 1, f.ls_residual_rms[i], f.residual_rms[i]);
  }
  return s + "\n";
}

}  // namespace

std::string identification_json(const IdentificationReport& r) {
  const IdentificationResult& x = r.result;
  std::vector<std::string> names;
  Vec rel(static_cast<Eigen::Index>(x.parameters.size()));
  std::string excited = "[";
  for (std::size_t j = 0; j < x.parameters.size(); ++j) {
    names.push_back(x.parameters[j].name);
    rel[static_cast<Eigen::Index>(j)] = x.parameters[j].rel_std;
    excited += (j ? ", " : "") + std::string(x.parameters[j].excited ? "true" : "false");
  }
  excited += "]";
  std::string s = "{\n";
  auto put = [&](const char* key, const std::string& value) {
    s += fmt::format("  \"{}\": {},\n", key, value);
  };
  put("log", json_string(r.log_file));
  put("signals", json_string(r.signals));
  put("model", json_string(r.model));
  put("lambda_f", json_number(r.options.lambda_f));
  put("tanh_slope", json_number(r.options.tanh_slope));
  put("asymmetric_coulomb", x.asymmetric_coulomb ? "true" : "false");
  put("samples", std::to_string(x.samples));
  put("sample_time", json_number(x.sample_time));
  {
    const TimeBase& tb = r.time_base;
    put("time_base",
        fmt::format("{{\"regular\": {}, \"rows\": {}, \"period\": {}, \"stamp_median\": {}, "
                    "\"stale_rows\": {}, \"stale_q\": {}, \"stale_dq\": {}, \"stale_tau\": "
                    "{}, \"slots_from_motion\": {}, \"slot_disagreements\": {}, \"filled\": {}, "
                    "\"max_fill\": {}, \"gaps\": {}, \"longest_gap\": {}, \"jitter_rms\": {}, "
                    "\"jitter_max\": {}, \"stamp_period\": {}, \"snapped\": {}, \"segments\": {}}}",
                    tb.regular ? "true" : "false", tb.rows, json_number(tb.period),
                    json_number(tb.stamp_median), tb.stale_rows, tb.stale_q, tb.stale_dq,
                    tb.stale_tau, tb.slots_from_motion, tb.slot_disagreements, tb.filled,
                    tb.max_fill, tb.gaps, json_number(tb.longest_gap), json_number(tb.jitter_rms),
                    json_number(tb.jitter_max), json_number(tb.stamp_period),
                    tb.snapped ? "true" : "false", r.segments));
    const LowpassChoice& lp = r.lowpass;
    put("lowpass", fmt::format("{{\"cutoff\": {}, \"motion_band\": {}, \"noise_rms\": {}, "
                               "\"noise_to_signal\": {}, \"torque\": {}, \"rule\": {}}}",
                               json_number(lp.cutoff), json_number(lp.motion_band),
                               json_number(lp.noise_rms), json_number(lp.noise_to_signal),
                               r.lowpass_torque ? "true" : "false", json_string(lp.rule)));
  }
  put("names", json_array(names));
  put("estimates", json_array(x.x));
  put("rel_std", json_array(rel));
  put("excited", excited);
  put("theta", json_array(x.theta));
  put("theta_std", json_array(x.theta_std));
  put("fc", json_array(x.fc));
  put("fc_std", json_array(x.fc_std));
  if (x.asymmetric_coulomb) {
    put("fc_pos", json_array(x.fc_pos));
    put("fc_pos_std", json_array(x.fc_pos_std));
    put("fc_neg", json_array(x.fc_neg));
    put("fc_neg_std", json_array(x.fc_neg_std));
  }
  put("fv", json_array(x.fv));
  put("fv_std", json_array(x.fv_std));
  if (x.tau_offset.size()) {
    put("tau_offset", json_array(x.tau_offset));
    put("tau_offset_std", json_array(x.tau_offset_std));
  }
  put("condition_number", json_number(x.condition_number));
  put("rank", std::to_string(x.rank));
  put("unknowns", std::to_string(x.parameters.size()));
  put("singular_values", json_array(x.singular_values));
  put("joint_sigma", json_array(x.joint_sigma));
  put("residual_rms", json_array(x.residual_rms));
  if (r.validation) {
    put("validation_log", json_string(r.validation_file));
    put("validation_rms", json_array(r.validation->rms));
    put("validation_torque_rms", json_array(r.validation->torque_rms));
  }
  put("torque_rms", json_array(r.fit.torque_rms));
  put("unexcited", json_array(x.unexcited));
  if (r.feasible) put("feasible", feasible_json(*r.feasible, x.asymmetric_coulomb));
  s += fmt::format("  \"warnings\": {}\n}}\n", json_array(x.warnings));
  return s;
}

std::string identification_yaml(const IdentificationReport& r) {
  const IdentificationResult& x = r.result;
  std::string s = fmt::format(
      "# cadapt identify: initial estimates from {} ({} samples at {:g} s, model {}, lambda_f "
      "{:g} rad/s, tanh slope {:g} s/rad).\n"
      "# Use: cadapt simulate CONFIG identified.yaml (later files override earlier ones).\n",
      r.log_file, x.samples, x.sample_time, r.model, r.options.lambda_f, r.options.tanh_slope);
  if (x.asymmetric_coulomb) {
    s += "# Coulomb: the means of the identified F_C+ and F_C- (the controller's model has one "
         "level per joint).\n";
  }
  if (r.feasible) {
    s += "# The physically consistent fit (--feasible): realizable bodies, friction >= 0.\n";
  }
  for (const auto& w : x.warnings) s += "# WARNING: " + w + "\n";
  if (!x.x.allFinite()) s += "# WARNING: non-finite estimates are written as 0.\n";
  s += "controller:\n  initial:\n";
  s += "    theta: " + yaml_list(r.feasible ? r.feasible->theta : x.theta) + "\n";
  s += "    fc: " + yaml_list(r.feasible ? r.feasible->fc : x.fc) + "\n";
  s += "    fv: " + yaml_list(r.feasible ? r.feasible->fv : x.fv) + "\n";
  return s;
}

std::string parameter_label(const IdentificationResult& x, std::size_t j) {
  const auto p = static_cast<std::size_t>(x.base_parameters);
  if (j >= x.parameters.size()) return "";
  if (j >= p) return x.parameters[j].name;
  for (std::size_t k = 0; k < p && k < x.parameters.size(); ++k) {
    if (x.parameters[k].name.size() > 12) return fmt::format("k{}", j + 1);
  }
  return x.parameters[j].name;
}

std::string estimates_table(const IdentificationReport& r) {
  const bool online = r.theta_online.size() || r.fc_online.size() || r.fv_online.size();
  const bool feas = r.feasible.has_value();
  std::string s =
      fmt::format("  {:<10} {:>13} {:>11} {:>9}{}{}\n", "parameter", "estimate", "std", "rel. std",
                  feas ? "      feasible" : "", online ? "  online (log's last row)" : "");
  for (std::size_t j = 0; j < r.result.parameters.size(); ++j) {
    const ParameterEstimate& p = r.result.parameters[j];
    const double v = online_value(r, j);
    s += fmt::format(
        "  {:<10} {:>13.6g} {:>11} {:>9}{}{}{}\n", parameter_label(r.result, j), p.value,
        fmt_or_dash(p.std, "{:.3g}"), fmt_or_dash(100.0 * p.rel_std, "{:.3g} %"),
        feas ? fmt::format(" {:>13.6g}", r.feasible->x[static_cast<Eigen::Index>(j)]) : "",
        online ? fmt::format("  {:>13}", fmt_or_dash(v, "{:.6g}")) : "",
        p.excited ? "" : "  (not excited)");
  }
  if (parameter_label(r.result, 0) !=
      (r.result.parameters.empty() ? "" : r.result.parameters[0].name)) {
    s += fmt::format(
        "  k1…k{}: the base parameters; their expressions are in estimates.csv and report.md\n",
        r.result.base_parameters);
  }
  return s;
}

std::string identification_markdown(const IdentificationReport& r) {
  const IdentificationResult& x = r.result;
  std::string s = "# Identification\n\n";
  s += fmt::format(
      "Log `{}` (columns {}), model `{}`: {} samples at {:g} s stacked after the filter's "
      "settling, swapping filter λ_f = {:g} rad/s, friction regressor tanh({:g} x), Coulomb "
      "{}. Two-step least squares weighted per joint by the residual variance; standard "
      "deviations from the batch-means covariance ({} batches; docs/identification.md).\n\n",
      r.log_file, r.signals, r.model, x.samples, x.sample_time, r.options.lambda_f,
      r.options.tanh_slope, x.asymmetric_coulomb ? "asymmetric (F_C+, F_C−)" : "symmetric",
      r.options.batches);
  s += fmt::format(
      "Condition number of the weighted, column-scaled stacked regressor: {:.4g}; "
      "rank {} of {} unknowns.\n\n",
      x.condition_number, x.rank, x.parameters.size());
  if (!x.warnings.empty()) {
    s += "## Warnings\n\n";
    for (const auto& w : x.warnings) s += "- " + w + "\n";
    s += "\n";
  }
  const bool online = r.theta_online.size() || r.fc_online.size() || r.fv_online.size();
  s += "## Estimates\n\n| parameter | estimate | std | rel. std |";
  s += online ? " online (log's last row) |\n|---|---|---|---|---|\n" : "\n|---|---|---|---|\n";
  for (std::size_t j = 0; j < x.parameters.size(); ++j) {
    const ParameterEstimate& p = x.parameters[j];
    const double v = online_value(r, j);
    s += fmt::format("| {} | {:.6g} | {} | {} |{}\n", p.name, p.value, fmt_or_dash(p.std, "{:.3g}"),
                     fmt_or_dash(100.0 * p.rel_std, "{:.3g} %"),
                     online ? fmt::format(" {} |", fmt_or_dash(v, "{:.6g}")) : "");
  }
  s += "\n## Residuals\n\n| joint | σ (step 1) [N m] | RMS of y − ŷ [N m] |";
  s += r.validation ? " validation RMS [N m] |\n|---|---|---|---|\n" : "\n|---|---|---|\n";
  for (int i = 0; i < x.joints; ++i) {
    s += fmt::format("| {} | {:.4g} | {:.4g} |{}\n", i + 1, x.joint_sigma[i], x.residual_rms[i],
                     r.validation ? fmt::format(" {:.4g} |", r.validation->rms[i]) : "");
  }
  if (r.validation) {
    s += fmt::format(
        "\nValidation log: `{}`. RMS of the torque itself (not filtered by F) "
        "against the inverse dynamics [N m]:",
        r.validation_file);
    for (int i = 0; i < x.joints; ++i) s += fmt::format(" {:.4g}", r.validation->torque_rms[i]);
    s += ".\n";
  }
  s += fmt::format("\nVelocity low-pass: {}.\n", r.lowpass.rule);
  if (!r.time_base.regular) {
    const TimeBase& tb = r.time_base;
    s += fmt::format(
        "\nTime base: {} rows put on a {:.6g} s grid (median stamp spacing {:.6g} s, jitter "
        "{:.3g} s RMS, {:.3g} s at most); {} stale rows dropped; stale groups repaired by "
        "interpolation: q {}, dq {}, tau {}; {} missing samples interpolated; {} gaps of more "
        "than {} missing samples split the log (longest stamp spacing {:.4g} s); {} segments.\n",
        tb.rows, tb.period, tb.stamp_median, tb.jitter_rms, tb.jitter_max, tb.stale_rows,
        tb.stale_q, tb.stale_dq, tb.stale_tau, tb.filled, tb.gaps, tb.max_fill, tb.longest_gap,
        r.segments);
  }
  if (r.feasible) {
    s += '\n';
    s += feasible_markdown(r);
  }
  s += "\nFiles: identified.json, identified.yaml (controller.initial.*: `cadapt simulate CONFIG "
       "identified.yaml`), fit.csv, figures/.\n";
  return s;
}

}  // namespace cadapt
