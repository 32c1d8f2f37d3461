// `cadapt identify` on a configuration: the log read as identification reads it and the report
// assembled (docs/identification.md), for the command line and the Python module alike.

#include "cadapt/experiment/identification.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <system_error>

#include "cadapt/ident/feasible.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

// Mean square of each row of x.
Vec mean_square(const Mat& x) {
  return x.rowwise().squaredNorm() / static_cast<double>(std::max<Eigen::Index>(x.cols(), 1));
}

// The velocity (and with lowpass_torque the torque) low-passed, the cutoff chosen or given.
void form_signals(LogData& log, const IdentifySettings& s, double lambda_f) {
  if (!(s.velocity_cutoff >= 0.0) || !std::isfinite(s.velocity_cutoff)) {
    throw std::invalid_argument(
        fmt::format("velocity cutoff {}: expected a finite number >= 0 [Hz]", s.velocity_cutoff));
  }
  if (std::isnan(s.lowpass) || std::isinf(s.lowpass)) {
    throw std::invalid_argument(fmt::format(
        "low-pass {}: expected a finite cutoff [Hz], 0 (none) or < 0 (auto)", s.lowpass));
  }
  if (s.central_velocity) differentiate_positions(log, s.velocity_cutoff);
  if (s.lowpass < 0.0) {
    // Chosen on the fitted part only (the held-out part is not looked at).
    log.lowpass = log.holdout_start > 0
                      ? choose_lowpass(slice_log(log, 0, log.holdout_start), lambda_f)
                      : choose_lowpass(log, lambda_f);
  } else {
    log.lowpass = LowpassChoice{};
    log.lowpass.cutoff = s.lowpass;
    log.lowpass.rule =
        s.lowpass_from_fit
            ? (s.lowpass > 0.0 ? fmt::format("{:g} Hz, the identified log's", s.lowpass)
                               : std::string("none, as the identified log's"))
        : s.lowpass > 0.0 ? fmt::format("{:g} Hz (--lowpass)", s.lowpass)
                          : std::string("none (--lowpass 0)");
  }
  zero_phase_lowpass(log.dq, log.segment_starts, log.sample_time, log.lowpass.cutoff);
  if (s.lowpass_torque) {
    zero_phase_lowpass(log.tau, log.segment_starts, log.sample_time, log.lowpass.cutoff);
  }
}

// A segment boundary at the first sample of the held-out part (so that no filter runs across).
void mark_holdout(LogData& log, double holdout) {
  if (holdout == 0.0) return;
  if (!(holdout > 0.0 && holdout < 1.0)) {
    throw std::invalid_argument(
        fmt::format("holdout {}: expected a fraction of the log in (0, 1)", holdout));
  }
  const double split = log.t[0] + (1.0 - holdout) * (log.t[log.num_samples() - 1] - log.t[0]);
  long k = 0;
  while (k < log.num_samples() && log.t[k] < split) ++k;
  if (k < 3 || k > log.num_samples() - 3) {
    throw LogError(
        fmt::format("{}: a holdout of {:g} leaves no samples on one side", log.source, holdout));
  }
  log.holdout_start = k;
  auto& seg = log.segment_starts;
  log.holdout_split_added = !std::binary_search(seg.begin(), seg.end(), k);
  if (log.holdout_split_added) seg.insert(std::upper_bound(seg.begin(), seg.end(), k), k);
}

LogData prepared(LogData log, const IdentifySettings& s, double lambda_f) {
  TimeBase& tb = log.time_base;
  tb.stamp_period = tb.period;
  const double Ts = s.control_period;
  if (!tb.regular && Ts > 0.0 && std::abs(tb.period - Ts) < 0.01 * Ts) {
    // The samples are on the controller's clock: its period, the times rescaled to it.
    const double t0 = log.t[0];
    for (Eigen::Index k = 0; k < log.t.size(); ++k)
      log.t[k] = t0 + (log.t[k] - t0) * Ts / tb.period;
    tb.period = log.sample_time = Ts;
    tb.snapped = true;
  }
  mark_holdout(log, s.holdout);
  form_signals(log, s, lambda_f);
  return log;
}

// Two sample times that are not the same to 1e-6 relative.
bool differs(double a, double b) { return std::abs(a - b) > 1e-6 * a; }

}  // namespace

fs::path log_configuration(const fs::path& log) {
  const fs::path beside = log.parent_path() / "config.yaml";
  std::error_code ec;
  return fs::is_regular_file(beside, ec) ? beside : fs::path();
}

IdentifySettings validation_settings(const IdentifySettings& settings, const LogData& identified) {
  IdentifySettings v = settings;
  if (settings.lowpass < 0.0) {
    v.lowpass = identified.lowpass.cutoff;
    v.lowpass_from_fit = true;
  }
  return v;
}

LowpassChoice choose_lowpass(const LogData& log, double lambda_f) {
  // Noise below kNoiseFloor of the signal (in what the regression sees): no low-pass.
  constexpr double kNoiseFloor = 1e-3, kBandwidth = 0.833;
  LowpassChoice c;
  const double T = log.sample_time, nyquist = 0.5 / T;
  // What the regression sees of the velocity: d = λ_f (v − F[v]), F = λ_f / (s + λ_f) (the
  // momentum term of W, a high-pass of gain λ_f: velocity noise passes it with that gain).
  Mat d = log.dq;
  const double a = std::exp(-lambda_f * T);
  for (std::size_t s = 0; s < log.segment_starts.size(); ++s) {
    const long b = log.segment_starts[s];
    const long e =
        s + 1 < log.segment_starts.size() ? log.segment_starts[s + 1] : log.num_samples();
    for (Eigen::Index i = 0; i < d.rows(); ++i) {
      double f = log.dq(i, b);
      for (long k = b; k < e; ++k) {
        f = a * f + (1.0 - a) * log.dq(i, k);
        d(i, k) = lambda_f * (log.dq(i, k) - f);
      }
    }
  }
  const double power = mean_square(d).sum();
  // The power a zero-phase Butterworth of cutoff f removes from d; white noise of σ² loses
  // σ² (1 − 0.833 f / f_N) to it (0.833 = ∫|H|⁴ df / f_c). The band above f_N / 4 is taken to
  // hold noise only.
  const auto removed = [&](double f) {
    Mat x = d;
    zero_phase_lowpass(x, log.segment_starts, T, f);
    return mean_square(d - x).sum();
  };
  const double f_high = nyquist / 4.0;
  const double noise = removed(f_high) / (1.0 - kBandwidth / 4.0);
  const double signal = power - noise;
  c.noise_rms = std::sqrt(noise / static_cast<double>(d.rows())) / lambda_f;
  c.noise_to_signal = signal > 0.0 ? noise / signal : std::numeric_limits<double>::infinity();
  // The cutoff (quarter octaves from 1 Hz to f_N / 4) that minimizes the error it leaves in d:
  // the signal it removes, removed(f) − noise (1 − 0.833 f/f_N), plus the noise it keeps,
  // noise · 0.833 f/f_N.
  double best = std::numeric_limits<double>::infinity();
  for (double f = 1.0; f <= f_high * 1.0001; f *= std::pow(2.0, 0.25)) {
    const double kept = noise * kBandwidth * f / nyquist;
    const double error = removed(f) - noise + 2.0 * kept;
    if (error < best) best = error, c.motion_band = f;
  }
  if (!(signal > 0.0)) {
    c.cutoff = 0.0;
    c.rule = "none: the velocity has no signal above its noise estimate (a log without motion?)";
    return c;
  }
  if (!(c.noise_to_signal >= kNoiseFloor)) {
    c.cutoff = 0.0;
    c.rule = fmt::format(
        "none: the velocity's noise is {:.2g} of its signal in what the regression sees "
        "(lambda_f (v - F[v]); below {:g})",
        c.noise_to_signal, kNoiseFloor);
    return c;
  }
  c.cutoff = c.motion_band;
  c.rule = fmt::format(
      "{:.3g} Hz: the cutoff (1 Hz to f_N/4 in quarter octaves) with the least signal removed "
      "plus noise kept in lambda_f (v - F[v]); velocity noise {:.2g} rad/s RMS, noise/signal "
      "power {:.2g} there",
      c.cutoff, c.noise_rms, c.noise_to_signal);
  return c;
}

LogData identification_log(const fs::path& path, const RobotModel& model,
                           const IdentifySettings& settings, double lambda_f) {
  return prepared(read_log(path, model.num_joints(), model.num_parameters(), settings.signals,
                           settings.grid, settings.columns),
                  settings, lambda_f);
}

LogData identification_log(const CsvColumns& table, const std::string& source,
                           const RobotModel& model, const IdentifySettings& settings,
                           double lambda_f) {
  return prepared(log_from_columns(table, source, model.num_joints(), model.num_parameters(),
                                   settings.signals, settings.grid, settings.columns),
                  settings, lambda_f);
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
  r.options.torque_offsets = settings.torque_offsets;
  r.options.settle = settings.settle;
  r.options.stop_request = settings.stop_request;
  r.model = model.name();
  r.log_file = log_file;
  r.signals = fmt::format("{}, {}, tau", log.position_prefix, log.velocity_prefix);
  // --holdout: the fit on the part before the split, the rest predicted as a second log.
  std::optional<LogData> fitted, held_out;
  if (log.holdout_start > 0) {
    if (validation != nullptr) {
      throw std::invalid_argument("--holdout and --validate: give one of them");
    }
    fitted = slice_log(log, 0, log.holdout_start);
    held_out = slice_log(log, log.holdout_start, log.num_samples());
    validation = &*held_out;
    r.validation_file = fmt::format("{} after t = {:g} s (--holdout {:g})", log_file,
                                    log.t[log.holdout_start], settings.holdout);
  }
  const LogData& fit_log = fitted ? *fitted : log;
  r.time_base = log.time_base;
  // The log's own segments: the holdout split counts only where it added a start (a split on a
  // gap's boundary did not).
  r.segments = static_cast<long>(log.segment_starts.size()) - (log.holdout_split_added ? 1 : 0);
  r.lowpass = log.lowpass;
  r.lowpass_torque = settings.lowpass_torque;
  r.result = identify(fit_log, model, r.options);
  if (settings.feasible) {
    // Without Ipopt, feasible_fit says so (std::runtime_error, as excite without NLopt).
    // The configured robot's inertias fill what the data do not determine (theory.md §11.6).
    FeasibleOptions fo;
    fo.stop_request = settings.stop_request;
    fo.progress = settings.feasible_progress;
    r.feasible = feasible_fit(r.result, standard_map(*robot.truth), fo);
    if (!r.feasible->converged) {
      r.result.warnings.push_back(fmt::format(
          "the feasible fit did not converge ({}, {} iterations): its values are the last "
          "iterate's",
          r.feasible->stop_reason, r.feasible->iterations));
    }
  }
  r.fit = predict(fit_log, model, r.result, r.options);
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
  if (!r.time_base.regular) {
    const TimeBase& tb = r.time_base;
    r.result.warnings.push_back(fmt::format(
        "irregular log put on a {:.6g} s grid: {} rows, {} stale rows dropped, stale groups "
        "repaired (q {}, dq {}, tau {}), {} missing samples interpolated, {} gaps split "
        "(longest stamp spacing {:.3g} s), stamp jitter {:.3g} s RMS",
        tb.period, tb.rows, tb.stale_rows, tb.stale_q, tb.stale_dq, tb.stale_tau, tb.filled,
        tb.gaps, tb.longest_gap, tb.jitter_rms));
  }
  if (validation != nullptr) {
    if (r.validation_file.empty()) r.validation_file = validation_file;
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
