// The files of an identification: the JSON, YAML and Markdown texts, the fit as CSV and its
// figures (gnuplot without a shell, as a run's figures).

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "cadapt/ident/report.hpp"
#include "cadapt/io/checked_write.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

// t, y1 … yn, yhat1 … yhatn, evenly thinned to at most max_rows rows.
std::string prediction_csv(const TorquePrediction& p, long max_rows) {
  const auto n = p.y.rows();
  const long K = static_cast<long>(p.t.size());
  const long step = std::max<long>(1, (K + max_rows - 1) / std::max<long>(max_rows, 1));
  std::string s = "t";
  for (Eigen::Index i = 1; i <= n; ++i) s += fmt::format(",y{}", i);
  for (Eigen::Index i = 1; i <= n; ++i) s += fmt::format(",yhat{}", i);
  s += '\n';
  for (long k = 0; k < K; k += step) {
    s += fmt::format("{}", p.t[k]);
    for (Eigen::Index i = 0; i < n; ++i) s += fmt::format(",{}", p.y(i, k));
    for (Eigen::Index i = 0; i < n; ++i) s += fmt::format(",{}", p.y_hat(i, k));
    s += '\n';
  }
  return s;
}

// index, name, estimate, 2σ, online: the ratios to |estimate| (so that parameters of every
// scale share one axis).
std::string estimates_csv(const IdentificationReport& r) {
  const IdentificationResult& x = r.result;
  const int p = x.base_parameters, n = x.joints;
  const auto P = static_cast<int>(x.parameters.size());
  std::string s = "index,name,ratio,two_sigma,online,label\n";
  for (int j = 0; j < P; ++j) {
    const ParameterEstimate& e = x.parameters[static_cast<std::size_t>(j)];
    double online = std::nan("");
    if (j < p && r.theta_online.size()) online = r.theta_online[j];
    if (!x.asymmetric_coulomb && j >= p && j < p + n && r.fc_online.size()) {
      online = r.fc_online[j - p];
    }
    const int fv0 = P - n - static_cast<int>(x.tau_offset.size());
    if (j >= fv0 && j < fv0 + n && r.fv_online.size()) online = r.fv_online[j - fv0];
    const double scale = std::abs(e.value) > 0.0 ? std::abs(e.value) : 1.0;
    auto cell = [](double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); };
    s += fmt::format("{},{},{},{},{},{}\n", j + 1, e.name, cell(e.value / scale),
                     cell(2.0 * e.std / scale), cell(online / scale),
                     parameter_label(x, static_cast<std::size_t>(j)));
  }
  return s;
}

std::string figure_script(const IdentificationReport& r) {
  const int n = r.result.joints;
  std::string gp =
      "# Figures of the identification. Re-render with: cd figures && gnuplot figures.gp\n"
      "set datafile separator ','\nset datafile missing ''\nset grid lc rgb '#dddddd'\n"
      "set key top right box opaque\nset encoding utf8\n";
  for (const char* ext : {"png", "svg"}) {
    gp += std::string(ext) == "png"
              ? "set terminal pngcairo size 1000,520 enhanced font 'DejaVu Sans,11'\n"
              : "set terminal svg size 1000,520 enhanced dynamic font 'DejaVu Sans,11'\n";
    gp += "set xlabel 't [s]'\nunset xtics\nset xtics\n";
    for (int i = 1; i <= n; ++i) {
      gp += fmt::format(
          "set output 'torque_joint{0}.{1}'\nset title 'Joint {0}: filtered torque y = F[τ], "
          "measured and predicted by the identified values'\nset ylabel 'y_{0} [N·m]'\n"
          "plot '../fit.csv' using 't':'y{0}' with lines lw 1.5 lc rgb '#1f77b4' title "
          "'measured y_{0}', '' using 't':'yhat{0}' with lines lw 1 dt 2 lc rgb '#d62728' "
          "title 'predicted ŷ_{0}'\n",
          i, ext);
      if (r.validation) {
        gp += fmt::format(
            "set output 'validation_joint{0}.{1}'\nset title 'Joint {0}, validation log: "
            "measured and predicted filtered torque'\n"
            "plot '../validation.csv' using 't':'y{0}' with lines lw 1.5 lc rgb '#1f77b4' "
            "title 'measured y_{0}', '' using 't':'yhat{0}' with lines lw 1 dt 2 lc rgb "
            "'#d62728' title 'predicted ŷ_{0}'\n",
            i, ext);
      }
    }
    gp += fmt::format(
        "set output 'residuals.{}'\nset title 'Residuals y − ŷ'\n"
        "set ylabel 'y − ŷ [N·m]'\nplot ",
        ext);
    for (int i = 1; i <= n; ++i) {
      gp += fmt::format(
          "{0}'../fit.csv' using 't':(column('y{1}')-column('yhat{1}')) with lines "
          "lw 1 title 'joint {1}'",
          i > 1 ? ", " : "", i);
    }
    // One tick per unknown, its short label upright; wide enough for 16 px a tick. The y range
    // is that of the identified values ±2σ (an online estimate far off is drawn at the edge).
    const std::size_t P = r.result.parameters.size();
    const int width = std::max<int>(1000, static_cast<int>(16 * P) + 160);
    gp += '\n';
    if (std::string(ext) == "png") {
      gp +=
          fmt::format("set terminal pngcairo size {},520 enhanced font 'DejaVu Sans,11'\n", width);
    } else {
      gp += fmt::format("set terminal svg size {},520 enhanced dynamic font 'DejaVu Sans,11'\n",
                        width);
    }
    gp += fmt::format(
        "set output 'estimates.{}'\nset title 'Identified values ±2σ (1 = the estimate) and "
        "the online estimates of the log, k1… as in estimates.csv' noenhanced\nset xlabel ''\n"
        "set ylabel 'value / |estimate|'\nset xtics rotate by 90 right noenhanced font ',9'\n"
        "set xrange [0.5:{}.5]\nset yrange [-3:3]\nset key below horizontal\n"
        "plot '../estimates.csv' using 'index':'ratio':'two_sigma':xtic(stringcolumn('label')) "
        "with yerrorbars pt 7 lc rgb '#1f77b4' title 'identified ±2σ', '' using "
        "'index':(column('online') > 3 ? 3 : column('online') < -3 ? -3 : column('online')) with "
        "points pt 5 ps 1.2 lc rgb '#d62728' title 'online (last row of the log; at the edge: "
        "beyond ±3)'\nset xrange [*:*]\nset yrange [*:*]\nset xtics norotate font ',11'\nset key "
        "default\nset key top right box opaque\n",
        ext, P);
  }
  return gp;
}

}  // namespace

FiguresResult write_identification(const fs::path& dir, const IdentificationReport& r, bool figures,
                                   long max_rows,
                                   const std::function<void(double)>& figures_progress) {
  write_text_file(dir / "identified.json", identification_json(r));
  write_text_file(dir / "identified.yaml", identification_yaml(r));
  write_text_file(dir / "report.md", identification_markdown(r));
  write_text_file(dir / "fit.csv", prediction_csv(r.fit, max_rows));
  write_text_file(dir / "estimates.csv", estimates_csv(r));
  if (r.validation)
    write_text_file(dir / "validation.csv", prediction_csv(*r.validation, max_rows));
  if (!figures) return {};
  const fs::path fig_dir = dir / "figures";
  create_folder(fig_dir);
  write_text_file(fig_dir / "figures.gp", figure_script(r));
  FiguresResult f = run_gnuplot(fig_dir, "figures.gp", r.options.stop_request, figures_progress);
  if (f.ok) {
    std::error_code ec;
    fs::remove(fig_dir / "gnuplot.log", ec);
  }
  return f;
}

}  // namespace cadapt
