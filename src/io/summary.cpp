#include "cadapt/io/summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "cadapt/io/checked_write.hpp"
#include "io/figures_internal.hpp"

namespace fs = std::filesystem;

namespace cadapt {

std::string_view to_string(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kCompleted:
      return "completed";
    case RunOutcome::kStopped:
      return "stopped";
    case RunOutcome::kFailed:
      return "failed";
    case RunOutcome::kNotRun:
      return "not_run";
  }
  return "unknown";
}

RunOutcome outcome_of(const Metrics& metrics) {
  return metrics.status == "completed" ? RunOutcome::kCompleted : RunOutcome::kStopped;
}

namespace {

bool has_results(const ComparedRun& r) {
  return r.outcome == RunOutcome::kCompleted || r.outcome == RunOutcome::kStopped;
}

// A row's controller.type: its name up to a `+law` (controller.adaptation) suffix.
bool estimates_friction(const std::string& row) {
  const std::string type = row.substr(0, row.find('+'));
  return type == "composite_friction" || type == "composite_friction_lumped";
}

// "" for a value that does not apply, else the number in `spec`.
std::string cell(double v, const char* spec) {
  if (!std::isfinite(v)) return "";
  return fmt::format(fmt::runtime(spec), v);
}

double at(const std::vector<double>& v, std::size_t i) {
  return i < v.size() ? v[i] : std::nan("");
}

struct Column {
  std::string name;  // CSV header
  std::string head;  // Markdown header
  std::function<std::string(const ComparedRun&)> value;
  // summary.csv's cell where it differs from the Markdown's: a number or empty, never a word
  // or a sign (pandas and spreadsheets read the column as numbers).
  std::function<std::string(const ComparedRun&)> csv_value = {};
  std::string csv(const ComparedRun& r) const { return csv_value ? csv_value(r) : value(r); }
};

using Values = std::vector<double> Metrics::*;

// One column per joint: `spec` of `scale` × metrics.*values[i].
void per_joint(std::vector<Column>& c, int n, const char* name, const char* head, Values values,
               double scale, const char* spec) {
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    c.push_back(
        {fmt::format(fmt::runtime(name), i + 1), fmt::format(fmt::runtime(head), i + 1),
         [=](const ComparedRun& r) { return cell(scale * at(r.metrics.*values, u), spec); }});
  }
}

// The friction errors (only for the controllers that estimate friction) [%].
void friction_errors(std::vector<Column>& c, int n, const char* name, const char* head,
                     Values values) {
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    c.push_back({fmt::format(fmt::runtime(name), i + 1), fmt::format(fmt::runtime(head), i + 1),
                 [=](const ComparedRun& r) {
                   if (!estimates_friction(r.controller)) return std::string("");
                   return cell(100.0 * at(r.metrics.*values, u), "{:+.1f}");
                 },
                 [=](const ComparedRun& r) {
                   if (!estimates_friction(r.controller)) return std::string("");
                   return cell(100.0 * at(r.metrics.*values, u), "{:.1f}");
                 }});
  }
}

std::vector<Column> columns(int n) {
  std::vector<Column> c;
  c.push_back({"friction", "friction", [](const ComparedRun& r) { return r.friction; }});
  c.push_back({"controller", "controller", [](const ComparedRun& r) { return r.controller; }});
  c.push_back({"status", "status", [](const ComparedRun& r) {
                 return r.outcome == RunOutcome::kNotRun   ? std::string("not run")
                        : r.outcome == RunOutcome::kFailed ? std::string("failed")
                                                           : r.metrics.status;
               }});
  per_joint(c, n, "tail_rms_err{}_mrad", "tail RMS q̃{} [mrad]", &Metrics::rms_error_tail, 1e3,
            "{:.3f}");
  per_joint(c, n, "tail_max_err{}_mrad", "tail max q̃{} [mrad]", &Metrics::max_abs_error_tail, 1e3,
            "{:.3f}");
  per_joint(c, n, "rms_tau{}_Nm", "RMS τ{} [N·m]", &Metrics::rms_tau, 1.0, "{:.2f}");
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    c.push_back(
        {fmt::format("settle{}_1mrad_s", i + 1), fmt::format("1 mrad band q{} [s]", i + 1),
         [u](const ComparedRun& r) {
           // "never" is a measurement (the run never entered the band): a run that was
           // not run or failed has none, its cell is empty as its other metrics.
           if (!has_results(r)) return std::string("");
           const double v = at(r.metrics.settle_time, u);
           return std::isfinite(v) ? fmt::format("{:.2f}", v) : std::string("never");
         },
         // In summary.csv "never" is an empty cell of a run whose status has results.
         [u](const ComparedRun& r) { return cell(at(r.metrics.settle_time, u), "{:.2f}"); }});
  }
  c.push_back({"theta_rel_err_pct", "‖θ̃‖/‖θ*‖ [%]", [](const ComparedRun& r) {
                 const Metrics& m = r.metrics;
                 if (m.theta_final.empty()) return std::string("");
                 double nt = 0.0;
                 for (double v : m.theta_true) nt += v * v;
                 return cell(100.0 * m.theta_error_norm_final / std::sqrt(nt), "{:.1f}");
               }});
  friction_errors(c, n, "fc{}_rel_err_pct", "θ̃_C{} [%]", &Metrics::fc_rel_error);
  friction_errors(c, n, "fv{}_rel_err_pct", "θ̃_v{} [%]", &Metrics::fv_rel_error);
  return c;
}

// The median of |v_i| over the finite entries, NaN if none.
double median_abs(const std::vector<double>& v) {
  std::vector<double> a;
  for (const double x : v) {
    if (std::isfinite(x)) a.push_back(std::abs(x));
  }
  if (a.empty()) return std::nan("");
  std::sort(a.begin(), a.end());
  const std::size_t h = a.size() / 2;
  return a.size() % 2 ? a[h] : 0.5 * (a[h - 1] + a[h]);
}

double max_of(const std::vector<double>& v) {
  double m = std::nan("");
  for (const double x : v) {
    if (std::isfinite(x) && !(x <= m)) m = x;
  }
  return m;
}

// The Markdown table of an arm of any size (FigureLayout::kJoints): the tail RMS error per joint,
// everything else summarised over the joints (summary.csv keeps every per-joint column).
std::vector<Column> joint_layout_columns(const std::vector<Column>& all, int n) {
  std::vector<Column> c(all.begin(), all.begin() + 3);  // friction, controller, status
  for (int i = 0; i < n; ++i) {
    Column col = all[static_cast<std::size_t>(3 + i)];  // tail_rms_err<i>_mrad
    col.head = fmt::format("q̃{}", i + 1);
    c.push_back(col);
  }
  c.push_back({"", "worst tail max q̃ [mrad]", [](const ComparedRun& r) {
                 return cell(1e3 * max_of(r.metrics.max_abs_error_tail), "{:.3f}");
               }});
  c.push_back({"", "largest RMS τ [N·m]",
               [](const ComparedRun& r) { return cell(max_of(r.metrics.rms_tau), "{:.2f}"); }});
  c.push_back({"", "joints in the 1 mrad band", [n](const ComparedRun& r) {
                 int in = 0;
                 for (const double v : r.metrics.settle_time) in += std::isfinite(v) ? 1 : 0;
                 return fmt::format("{}/{}", in, n);
               }});
  c.push_back(*std::find_if(all.begin(), all.end(),
                            [](const Column& col) { return col.name == "theta_rel_err_pct"; }));
  c.push_back({"", "θ̃_C median [%]", [](const ComparedRun& r) {
                 if (!estimates_friction(r.controller)) return std::string("");
                 return cell(100.0 * median_abs(r.metrics.fc_rel_error), "{:.1f}");
               }});
  c.push_back({"", "θ̃_v median [%]", [](const ComparedRun& r) {
                 if (!estimates_friction(r.controller)) return std::string("");
                 return cell(100.0 * median_abs(r.metrics.fv_rel_error), "{:.1f}");
               }});
  return c;
}

// The overlay plots of one friction truth, `kind` 0: q̃_i, 1: τ_i, as gnuplot commands.
std::string overlay_plot(const fs::path& fig, const std::vector<ComparedRun>& runs,
                         const std::string& friction, int i, int kind) {
  static const char* const colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                       "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  const std::string file = kind == 0 ? fmt::format("{}_error_q{}.png", friction, i)
                                     : fmt::format("{}_torque_tau{}.png", friction, i);
  std::string gp = fmt::format("set output '{}'\n", file);
  gp += fmt::format("set title \"{} of joint {}, friction truth '{}'\" noenhanced\n",
                    kind == 0 ? "Tracking error" : "Applied torque", i, friction);
  gp += fmt::format("set ylabel \"{}\"\n",
                    kind == 0 ? fmt::format("q̃_{} [mrad]", i) : fmt::format("τ_{} [N·m]", i));
  gp += "plot ";
  int c = 0;
  for (const auto& r : runs) {
    if (r.friction != friction || !has_results(r)) continue;
    const std::string log = fs::relative(r.folder / "log.csv", fig).string();
    const std::string expr = kind == 0
                                 ? fmt::format("(1000*(column(\"q{0}\")-column(\"qd{0}\")))", i)
                                 : fmt::format("\"tau{}\"", i);
    gp += fmt::format(
        "{}'{}' every 10 using \"t\":{} with lines lw 1 lc rgb '{}' title "
        "'{}' noenhanced",
        c ? ", " : "", log, expr, colors[c % 8], r.controller);
    ++c;
  }
  return gp + "\n";
}

const char* const kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                               "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

// The overlays of an arm of any size: for each friction truth, the tracking errors and the
// torques of every run as a grid of one panel per joint, from thinned copies of the runs' logs
// (data/<friction>/<controller>/, written here).
std::string joint_overlays(const fs::path& fig, const std::vector<ComparedRun>& runs,
                           const std::vector<std::string>& frictions, int joints) {
  std::vector<std::string> names;
  for (const auto& r : runs) {
    if (!has_results(r)) continue;
    if (names.empty()) names = r.metrics.joint_names;
    detail::write_joint_figure_data(r.folder / "log.csv", fig / "data" / r.friction / r.controller,
                                    r.metrics);
  }
  std::string gp;
  for (const auto& f : frictions) {
    for (int kind = 0; kind < 2; ++kind) {
      auto plot = [&runs, &f, kind](int i) {
        std::string clause;
        int c = 0;
        for (const auto& r : runs) {
          if (r.friction != f || !has_results(r)) continue;
          clause += fmt::format(
              "{}'data/{}/{}/joint{}.csv' using \"t\":{} with lines lw 1 lc rgb '{}' title '{}' "
              "noenhanced",
              c ? ", " : "", f, r.controller, i,
              kind == 0 ? "(1000*(column(\"q\")-column(\"qd\")))" : "\"tau\"", kColors[c % 8],
              r.controller);
          ++c;
        }
        return clause.empty() ? std::string("NaN notitle") : clause;
      };
      gp += detail::grid_figure(joints, names,
                                {fmt::format("{}_{}", f, kind == 0 ? "errors" : "torques"),
                                 fmt::format("{}, friction truth '{}'",
                                             kind == 0 ? "Tracking errors" : "Applied torques", f),
                                 kind == 0 ? "q̃ [mrad]" : "τ [N·m]", plot},
                                "png");
    }
  }
  return gp;
}

}  // namespace

SummaryTables summary_tables(const std::vector<ComparedRun>& runs,
                             const std::vector<std::string>& frictions, int joints, double duration,
                             FigureLayout layout) {
  const auto cols = columns(joints);
  const auto md_cols = layout == FigureLayout::kPaper ? cols : joint_layout_columns(cols, joints);
  SummaryTables t;
  std::string& csv = t.csv;
  std::string& md = t.markdown;
  for (std::size_t c = 0; c < cols.size(); ++c) csv.append(c ? "," : "").append(cols[c].name);
  csv += "\n";
  for (const auto& f : frictions) {
    md += fmt::format("Friction truth `{}`, {} s, tail t ≥ {:.4g} s{}:\n\n|", f, duration,
                      duration * 2.0 / 3.0,
                      layout == FigureLayout::kPaper
                          ? ""
                          : "; q̃i: tail RMS error of joint i [mrad]; θ̃_C, θ̃_v median: of the "
                            "joints' relative friction errors, in magnitude");
    for (std::size_t c = 1; c < md_cols.size(); ++c) {
      md.append(" ").append(md_cols[c].head).append(" |");
    }
    md += "\n|";
    for (std::size_t c = 1; c < md_cols.size(); ++c) md += c == 1 ? "---|" : "---:|";
    md += "\n";
    for (const auto& r : runs) {
      if (r.friction != f) continue;
      for (std::size_t c = 0; c < cols.size(); ++c) {
        csv.append(c ? "," : "").append(cols[c].csv(r));
      }
      csv += "\n";
      md += "|";
      for (std::size_t c = 1; c < md_cols.size(); ++c) {
        md.append(" ").append(md_cols[c].value(r)).append(" |");
      }
      md += "\n";
    }
    md += "\n";
  }
  return t;
}

FiguresResult render_overlay_figures(const fs::path& root, const std::vector<ComparedRun>& runs,
                                     const std::vector<std::string>& frictions, int joints,
                                     FigureLayout layout, const std::atomic<bool>* stop_request) {
  const fs::path fig = root / "figures";
  create_folder(fig);
  std::string gp =
      "# Overlays of every controller. Re-render with: cd figures && gnuplot compare.gp\n"
      "set datafile separator ','\nset grid lc rgb '#dddddd'\nset xlabel 't [s]'\n"
      "set encoding utf8\nset key top right box opaque\n"
      "set terminal pngcairo size 1100,560 enhanced font 'DejaVu Sans,11'\n";
  // Every name below is a validated choice (friction model, controller type): nothing from a
  // path reaches the script.
  if (layout == FigureLayout::kJoints) {
    gp += joint_overlays(fig, runs, frictions, joints);
  } else {
    for (const auto& f : frictions) {
      for (int i = 1; i <= joints; ++i) {
        for (int kind = 0; kind < 2; ++kind) gp += overlay_plot(fig, runs, f, i, kind);
      }
    }
  }
  gp += "set output\n";
  write_text_file(fig / "compare.gp", gp);
  FiguresResult r = run_gnuplot(fig, "compare.gp", stop_request);
  if (!r.ok) return r;
  std::error_code ec;
  fs::remove(fig / "gnuplot.log", ec);
  return r;
}

}  // namespace cadapt
