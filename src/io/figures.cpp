#include "cadapt/io/figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <vector>

#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/process.hpp"
#include "io/figures_internal.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

struct Figure {
  std::string file;   // without extension
  std::string title;  // the paper's caption
  std::string ylabel;
  std::string plot;  // gnuplot plot clause
  // A second panel below with the last third alone (t >= tail_start), y scaled to it: where an
  // estimate's start-up transient sets the full run's range, its final error is still visible.
  bool tail_panel = false;
};

std::vector<Figure> paper_figures(const Metrics& m) {
  std::vector<Figure> f;
  const char* data = "'../log.csv'";
  for (int j = 1; j <= 2; ++j) {
    f.push_back(
        {fmt::format("fig{:02d}_position_q{}", 3 + j, j),
         fmt::format("Figure {}. Angular position for joint {}", 3 + j, j),
         fmt::format("q_{} [rad]", j),
         fmt::format("{0} every 5 using \"t\":\"qd{1}\" with lines lw 2 dt 2 lc rgb '#d62728' "
                     "title 'desired q_{{d{1}}}', {0} every 5 using \"t\":\"q{1}\" with "
                     "lines lw 1.5 lc rgb '#1f77b4' title 'q_{1}'",
                     data, j)});
  }
  for (int j = 1; j <= 2; ++j) {
    f.push_back({fmt::format("fig{:02d}_error_q{}", 5 + j, j),
                 fmt::format("Figure {}. Angular position error for joint {}", 5 + j, j),
                 fmt::format("q̃_{} = q_{} − q_{{d{}}} [mrad]", j, j, j),
                 fmt::format("{0} using \"t\":(1000*(column(\"q{1}\")-column(\"qd{1}\"))) "
                             "with lines lw 1 lc rgb '#1f77b4' title 'q̃_{1}'",
                             data, j)});
  }
  for (int j = 1; j <= 2; ++j) {
    f.push_back({fmt::format("fig{:02d}_torque_tau{}", 7 + j, j),
                 fmt::format("Figure {}. Torque applied at joint {}", 7 + j, j),
                 fmt::format("τ_{} [N·m]", j),
                 fmt::format("{0} using \"t\":\"tau{1}\" with lines lw 1 lc rgb '#1f77b4' "
                             "title 'τ_{1}'",
                             data, j)});
  }
  const char* units[] = {"kg·m²", "kg·m", "kg·m²", "kg·m"};
  const char* sub[] = {"", "₁", "₂", "₃", "₄"};
  for (int i = 1; i <= 4; ++i) {
    const double truth = m.theta_true.size() >= 4 ? m.theta_true[i - 1] : 0.0;
    f.push_back({fmt::format("fig{:02d}_theta{}", 9 + i, i),
                 fmt::format("Figure {}. Evolution of the estimated parameter θ{}", 9 + i, sub[i]),
                 fmt::format("θ_{} [{}]", i, units[i - 1]),
                 fmt::format("{0} every 5 using \"t\":\"theta{1}\" with lines lw 1.5 lc rgb "
                             "'#1f77b4' title 'estimate of θ_{1}', {2} with lines lw 2 dt 2 lc rgb "
                             "'#d62728' title 'θ_{1}* = {2:.6g}'",
                             data, i, truth),
                 true});
  }
  f.push_back(
      {"fig14_coulomb", "Figure 14. Estimated Coulomb-like friction coefficients of joints 1 and 2",
       "f_C [N·m]",
       fmt::format(
           "{0} every 5 using \"t\":\"fc1\" with lines lw 1.5 lc rgb '#1f77b4' "
           "title 'estimate of f_{{C1}}', {0} every 5 using \"t\":\"fc_true1\" with lines lw 2 "
           "dt 2 lc rgb '#1f77b4' title 'truth, joint 1 (mean of F_{{C+}}, "
           "F_{{C−}})', {0} every 5 using \"t\":\"fc2\" with lines lw 1.5 lc rgb "
           "'#ff7f0e' title 'estimate of f_{{C2}}', {0} every 5 using \"t\":\"fc_true2\" with "
           "lines lw 2 dt 2 lc rgb '#ff7f0e' title 'truth, joint 2'",
           data)});
  f.push_back(
      {"fig15_viscous", "Figure 15. Estimated viscous-like friction coefficients of joints 1 and 2",
       "f_v [N·m·s/rad]",
       fmt::format(
           "{0} every 5 using \"t\":\"fv1\" with lines lw 1.5 lc rgb '#1f77b4' "
           "title 'estimate of f_{{v1}}', {0} every 5 using \"t\":\"fv_true1\" with lines lw 2 "
           "dt 2 lc rgb '#1f77b4' title 'truth, joint 1', {0} every 5 using "
           "\"t\":\"fv2\" with lines lw 1.5 lc rgb '#ff7f0e' title 'estimate of f_{{v2}}', "
           "{0} every 5 using \"t\":\"fv_true2\" with lines lw 2 dt 2 lc rgb "
           "'#ff7f0e' title 'truth, joint 2'",
           data)});
  // Persistent-excitation report (not a figure of the paper), for controllers with a filter W.
  if (std::isfinite(m.pe_min_eig)) {
    f.push_back({"pe_min_eig",
                 "Persistent excitation: smallest eigenvalue of the windowed integral of WᵀW",
                 "log₁₀ λ_{min}",
                 fmt::format("{0} every 5 using \"t\":(log10(column(\"pe_min_eig\"))) with lines "
                             "lw 1.5 lc rgb '#1f77b4' title 'λ_{{min}}(∫ WᵀW dt over the window)'",
                             data)});
  }
  return f;
}

// The files `script` (in `fig_dir`) asks gnuplot for: the names of its `set output '<name>'`
// lines (as every script of cadapt writes them).
std::vector<std::string> requested_figures(const fs::path& fig_dir, const std::string& script) {
  std::vector<std::string> files;
  std::ifstream in(fig_dir / script);
  const std::string prefix = "set output '";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) != 0 || line.size() <= prefix.size() + 1 || line.back() != '\'') {
      continue;
    }
    files.push_back(line.substr(prefix.size(), line.size() - prefix.size() - 1));
  }
  return files;
}

// The last `n` bytes of the file at `path` (fewer if it is shorter; empty if it cannot be read).
std::string tail(const fs::path& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - static_cast<std::streamoff>(n));
  in.seekg(from);
  std::string s(static_cast<std::size_t>(size - from), '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return in ? s : "";
}

// Whether gnuplot finished the figure at `path`: a file, not empty, and ending as its format
// does (a PNG with its IEND chunk, an SVG with </svg>). gnuplot exits 0 when its writes fail
// (a full disk), and the cut-off file is all that shows it.
bool figure_complete(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) == 0 || ec) return false;
  const std::string ext = path.extension().string();
  if (ext == ".png") {
    static const std::string iend("\0\0\0\0IEND\xAE\x42\x60\x82", 12);
    return tail(path, iend.size()) == iend;
  }
  if (ext == ".svg") {
    std::string end = tail(path, 64);
    while (!end.empty() && std::isspace(static_cast<unsigned char>(end.back()))) end.pop_back();
    return end.size() >= 6 && end.compare(end.size() - 6, 6, "</svg>") == 0;
  }
  return true;  // another format: not empty is what can be told
}

// "a.png, b.svg" for at most 6 names, then "and N more".
std::string name_list(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < 6; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > 6) s += fmt::format(" and {} more", names.size() - 6);
  return s;
}

}  // namespace

FiguresResult run_gnuplot(const fs::path& fig_dir, const std::string& script,
                          const std::atomic<bool>* stop_request,
                          const std::function<void(double)>& progress) {
  const std::string redo = "cd figures && gnuplot " + script + " in the results folder";
  if (find_program("gnuplot").empty()) {
    return {false,
            "gnuplot not found: figures skipped (install it: apt-get install gnuplot-nox; "
            "then " +
                redo + ")"};
  }
  const std::vector<std::string> requested = requested_figures(fig_dir, script);
  std::function<void()> tick;
  if (progress && !requested.empty()) {
    // gnuplot opens a figure's file when it starts on it: the figures begun, less the one it
    // is on, are done (the folder is new or emptied, so no file is left from before).
    tick = [&] {
      std::size_t begun = 0;
      std::error_code ec;
      for (const auto& f : requested) begun += fs::exists(fig_dir / f, ec) ? 1 : 0;
      progress(static_cast<double>(begun > 0 ? begun - 1 : 0) /
               static_cast<double>(requested.size()));
    };
  }
  const ProgramResult r = run_program({"gnuplot", script}, fig_dir, stop_request, tick);
  if (progress && r.ok()) progress(1.0);
  std::vector<std::string> incomplete;
  for (const auto& f : requested) {
    if (!figure_complete(fig_dir / f)) incomplete.push_back(f);
  }
  if (r.ok() && incomplete.empty()) return {};
  const std::string which = fmt::format("{} of the figures missing or incomplete: {}",
                                        incomplete.size(), name_list(incomplete));
  if (r.ok()) {
    // gnuplot said nothing, but its files are short: its writes failed (a full disk, a
    // file-size limit) — a failed write like any other.
    throw OutputError(fmt::format(
        "{}: {} after gnuplot ended without an error (the disk is full or failing, or a "
        "file-size limit was reached)",
        fig_dir.string(), which));
  }
  std::string where;
  try {
    write_text_file(fig_dir / "gnuplot.log", r.output + "\n" + r.error + "\n");
    where = "; its output is in figures/gnuplot.log";
  } catch (const OutputError&) {
    where = r.output.empty() ? "" : "; it said: " + r.output.substr(0, r.output.find('\n'));
  }
  return {false, fmt::format("gnuplot failed: {}{} (figures incomplete{}; {})", r.error, where,
                             incomplete.empty() ? "" : ": " + which, redo)};
}

namespace {
// The script of the figures for any arm (figures_joints.cpp).
std::string joint_layout_script(const fs::path& dir, const fs::path& fig_dir, const Metrics& m) {
  detail::write_joint_figure_data(dir / "log.csv", fig_dir / "data", m);
  std::string gp =
      "# The figures of this run, one panel per joint (docs/figures/README.md). Re-render with: "
      "cd figures && gnuplot figures.gp\n"
      "set datafile separator ','\n"
      "set grid lc rgb '#dddddd'\n"
      "set key top right box opaque\n"
      "set xlabel 't [s]'\n"
      "set encoding utf8\n"
      "set offsets 0, 0, graph 0.05, graph 0.05\n";  // a constant (truth) off the frame
  for (const char* ext : {"png", "svg"}) gp += detail::joint_figures_script(m, ext);
  return gp + "set output\n";
}
}  // namespace

FiguresResult render_run_figures(const fs::path& dir, const Metrics& metrics, FigureLayout layout,
                                 const std::atomic<bool>* stop_request,
                                 const std::function<void(double)>& progress) {
  const fs::path fig_dir = dir / "figures";
  create_folder(fig_dir);
  if (layout == FigureLayout::kJoints) {
    write_text_file(fig_dir / "figures.gp", joint_layout_script(dir, fig_dir, metrics));
    FiguresResult r = run_gnuplot(fig_dir, "figures.gp", stop_request, progress);
    if (!r.ok) return r;
    std::error_code ec;
    fs::remove(fig_dir / "gnuplot.log", ec);
    return r;
  }
  std::string gp =
      "# Figures 4-15 of the paper for this run. Re-render with: cd figures && gnuplot "
      "figures.gp\n"
      "set datafile separator ','\n"
      "set grid lc rgb '#dddddd'\n"
      "set key top right box opaque\n"
      "set xlabel 't [s]'\n"
      "set encoding utf8\n";
  const auto figs = paper_figures(metrics);
  for (const char* ext : {"png", "svg"}) {
    // A figure with the tail panel is taller, so that each panel keeps the height of one.
    const auto terminal = [&](int height) {
      return std::string(ext) == "png"
                 ? fmt::format(
                       "set terminal pngcairo size 1000,{} enhanced font 'DejaVu Sans,11'\n",
                       height)
                 : fmt::format(
                       "set terminal svg size 1000,{} enhanced dynamic font 'DejaVu Sans,11'\n",
                       height);
    };
    for (const auto& f : figs) {
      gp += terminal(f.tail_panel ? 780 : 520);
      // Estimates converge from below and positions rise to b and oscillate about it: the lower
      // right corner is free for the key.
      const bool low_key = f.file.find("theta") != std::string::npos ||
                           f.file.find("coulomb") != std::string::npos ||
                           f.file.find("viscous") != std::string::npos ||
                           f.file.find("position") != std::string::npos;
      const char* key = low_key ? "bottom right" : "top right";
      if (!f.tail_panel) {
        gp += fmt::format(
            "set output '{}.{}'\nset title \"{}\" noenhanced\nset ylabel \"{}\"\n"
            "set key {} box opaque\nplot {}\n",
            f.file, ext, f.title, f.ylabel, key, f.plot);
        continue;
      }
      // Two panels: the whole run (64 % of the height), then the last third on its own scale.
      gp += fmt::format(
          "set output '{0}.{1}'\nset multiplot\nset lmargin 11\n"
          "set size 1,0.64\nset origin 0,0.36\nset title \"{2}\" noenhanced\n"
          "set ylabel \"{3}\"\nset key {4} box opaque\nunset xlabel\nplot {5}\n"
          "set size 1,0.36\nset origin 0,0\n"
          "set title \"the last third (t ≥ {6:.4g} s), on its own scale\" noenhanced\n"
          "set xlabel 't [s]'\nset xrange [{6}:*]\nunset key\nplot {5}\n"
          "unset multiplot\nset size 1,1\nset origin 0,0\nset xrange [*:*]\nunset lmargin\nset "
          "key\n",
          f.file, ext, f.title, f.ylabel, key, f.plot, metrics.tail_start);
    }
  }
  gp += "set output\n";
  write_text_file(fig_dir / "figures.gp", gp);
  FiguresResult r = run_gnuplot(fig_dir, "figures.gp", stop_request, progress);
  if (!r.ok) return r;
  std::error_code ec;
  fs::remove(fig_dir / "gnuplot.log", ec);
  return r;
}

}  // namespace cadapt
