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

// The colours of the overlays, told apart also in print and by colour-blind readers (Okabe and
// Ito's palette): the paper's scheme (composite_friction with its own law) in black, drawn last so
// that it is on top, the others in the order of the runs.
const char* const kColors[] = {"#E69F00", "#56B4E9", "#009E73", "#0072B2",
                               "#D55E00", "#CC79A7", "#999999", "#F0E442"};
bool is_paper_scheme(const ComparedRun& r) { return r.controller == "composite_friction"; }

// The runs of one friction truth that have results, the paper's scheme last, each with its
// line style.
std::vector<std::pair<const ComparedRun*, std::string>> overlay_runs(
    const std::vector<ComparedRun>& runs, const std::string& friction) {
  std::vector<std::pair<const ComparedRun*, std::string>> out;
  const ComparedRun* paper = nullptr;
  int c = 0;
  for (const auto& r : runs) {
    if (r.friction != friction || !has_results(r)) continue;
    if (is_paper_scheme(r)) {
      paper = &r;
      continue;
    }
    out.emplace_back(&r, fmt::format("lw 1 lc rgb '{}'", kColors[c++ % 8]));
  }
  if (paper) out.emplace_back(paper, "lw 1.8 lc rgb '#000000'");
  return out;
}

// The overlay plots of one friction truth, `kind` 0: q̃_i, 1: τ_i, as gnuplot commands.
std::string overlay_plot(const fs::path& fig, const std::vector<ComparedRun>& runs,
                         const std::string& friction, int i, int kind) {
  const std::string file = kind == 0 ? fmt::format("{}_error_q{}.png", friction, i)
                                     : fmt::format("{}_torque_tau{}.png", friction, i);
  std::string gp = fmt::format("set output '{}'\n", file);
  gp += fmt::format("set title \"{} of joint {}, friction truth '{}'\" noenhanced\n",
                    kind == 0 ? "Tracking error" : "Applied torque", i, friction);
  gp += fmt::format("set ylabel \"{}\"\n",
                    kind == 0 ? fmt::format("q̃_{} [mrad]", i) : fmt::format("τ_{} [N·m]", i));
  gp += "plot ";
  int c = 0;
  for (const auto& [r, style] : overlay_runs(runs, friction)) {
    const std::string log = fs::relative(r->folder / "log.csv", fig).string();
    const std::string expr = kind == 0
                                 ? fmt::format("(1000*(column(\"q{0}\")-column(\"qd{0}\")))", i)
                                 : fmt::format("\"tau{}\"", i);
    gp += fmt::format("{}'{}' every 10 using \"t\":{} with lines {} title '{}' noenhanced",
                      c++ ? ", " : "", log, expr, style, r->controller);
  }
  return gp + "\n";
}

// The tail RMS error of every joint and controller as clustered bars on a log scale (one cluster
// per joint), from data/<friction>_tail_rms.csv (written here): the table's main column at a
// glance, PD's tens of mrad and the paper's one on one axis. A run stopped before the tail has
// no bar.
std::string tail_rms_bars(const fs::path& fig, const std::vector<ComparedRun>& runs,
                          const std::string& friction, int joints) {
  std::vector<const ComparedRun*> rows;
  for (const auto& r : runs) {
    if (r.friction == friction && has_results(r)) rows.push_back(&r);
  }
  if (rows.empty()) return "";
  std::string csv = "joint";
  for (const auto* r : rows) csv += "," + r->controller;
  csv += '\n';
  double lowest = 1e300;
  for (int i = 0; i < joints; ++i) {
    csv += fmt::format("q{}", i + 1);
    for (const auto* r : rows) {
      const double v = 1e3 * at(r->metrics.rms_error_tail, static_cast<std::size_t>(i));
      csv += std::isfinite(v) ? fmt::format(",{:.6g}", v) : std::string(",NaN");
      if (std::isfinite(v) && v > 0.0) lowest = std::min(lowest, v);
    }
    csv += '\n';
  }
  create_folder(fig / "data");
  write_text_file(fig / "data" / (friction + "_tail_rms.csv"), csv);
  const double floor = lowest < 1e300 ? std::pow(10.0, std::floor(std::log10(lowest))) : 1e-3;
  std::string gp = fmt::format(
      "set output '{0}_tail_rms.png'\nset title \"Tail RMS tracking error per joint and "
      "controller, friction truth '{0}'\" noenhanced\nset ylabel 'tail RMS q̃ [mrad]'\n"
      "unset xlabel\nset logscale y\nset yrange [{1:g}:*]\nset style data histograms\n"
      "set style histogram clustered gap 1\nset style fill solid 0.9 border -1\n"
      "set boxwidth 0.9\nset key below horizontal noenhanced\nset xrange [-0.6:{2}.4]\nplot ",
      friction, floor / 2.0, joints - 1);
  int c = 0;
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const std::string colour =
        is_paper_scheme(*rows[j]) ? std::string("#000000") : kColors[c++ % 8];
    gp +=
        fmt::format("{}'data/{}_tail_rms.csv' using {}:xtic(1) title columnheader({}) lc rgb '{}'",
                    j ? ", " : "", friction, j + 2, j + 2, colour);
  }
  return gp +
         "\nunset logscale y\nset xrange [*:*]\nset yrange [*:*]\nset style data lines\n"
         "set xlabel 't [s]'\n";
}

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
        for (const auto& [r, style] : overlay_runs(runs, f)) {
          clause += fmt::format(
              "{}'data/{}/{}/joint{}.csv' using \"t\":{} with lines {} title '{}' noenhanced",
              c++ ? ", " : "", f, r->controller, i,
              kind == 0 ? "(1000*(column(\"q\")-column(\"qd\")))" : "\"tau\"", style,
              r->controller);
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
                                     FigureLayout layout, const std::atomic<bool>* stop_request,
                                     const std::function<void(double)>& progress) {
  const fs::path fig = root / "figures";
  create_folder(fig);
  std::string gp =
      "# Overlays of every controller. Re-render with: cd figures && gnuplot compare.gp\n"
      "set datafile separator ','\nset grid lc rgb '#dddddd'\nset xlabel 't [s]'\n"
      "set encoding utf8\nset key below horizontal\n"
      "set terminal pngcairo size 1100,600 enhanced font 'DejaVu Sans,11'\n";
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
  for (const auto& f : frictions) gp += tail_rms_bars(fig, runs, f, joints);
  gp += "set output\n";
  write_text_file(fig / "compare.gp", gp);
  FiguresResult r = run_gnuplot(fig, "compare.gp", stop_request, progress);
  if (!r.ok) return r;
  std::error_code ec;
  fs::remove(fig / "gnuplot.log", ec);
  return r;
}

}  // namespace cadapt
