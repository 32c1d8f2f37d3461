// The figures of a run for an arm of any size (docs/figures/README.md, "Any arm"): small
// multiples with one panel per joint, the relative error of every parameter in one figure, the
// persistent-excitation report. gnuplot reads thinned copies of the log (data/), written here in
// one pass over log.csv, so that a 7-joint, 48-parameter, 60 s run renders in seconds.

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <string_view>
#include <vector>

#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/run_report.hpp"
#include "io/figures_internal.hpp"

namespace fs = std::filesystem;

namespace cadapt::detail {
namespace {

constexpr int kRows = 3000;  // rows of the thinned series over the run

void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t from = 0;
  for (;;) {
    const std::size_t comma = line.find(',', from);
    out.push_back(line.substr(from, comma == std::string_view::npos ? comma : comma - from));
    if (comma == std::string_view::npos) return;
    from = comma + 1;
  }
}

double number(std::string_view s) {
  const std::string text(s);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  return end != text.c_str() ? v : std::nan("");
}

// The log's columns by name.
class Header {
 public:
  Header(const std::string& line, const fs::path& log) : log_(log) {
    std::vector<std::string_view> cells;
    split(line, cells);
    for (std::size_t c = 0; c < cells.size(); ++c) index_[std::string(cells[c])] = c;
  }
  std::size_t at(const std::string& name) const {
    const auto it = index_.find(name);
    if (it == index_.end()) {
      throw OutputError(fmt::format("{}: no column '{}' (figures need it)", log_.string(), name));
    }
    return it->second;
  }
  bool has(const std::string& name) const { return index_.count(name) > 0; }

 private:
  fs::path log_;
  std::map<std::string, std::size_t> index_;
};

// The time the run covers: a run that stopped early is drawn over what it ran.
double run_span(const Metrics& m) {
  return m.status != "completed" && std::isfinite(m.stop_time) ? m.stop_time : m.duration;
}

struct Series {
  std::string file;                  // data/<file>
  std::vector<std::size_t> columns;  // of the log, copied as text
  std::string text;                  // the file's contents
};

}  // namespace

void write_joint_figure_data(const fs::path& log, const fs::path& data_dir, const Metrics& m) {
  std::ifstream in(log);
  std::string line;
  if (!in || !std::getline(in, line)) throw OutputError(log.string() + ": cannot read the log");
  const Header h(line, log);
  const int n = m.joints;
  std::vector<Series> series;
  for (int i = 1; i <= n; ++i) {
    Series s{fmt::format("joint{}.csv", i), {}, "t,q,qd,tau,fc,fc_true,fv,fv_true\n"};
    s.columns.push_back(h.at("t"));
    for (const char* c : {"q", "qd", "tau", "fc", "fc_true", "fv", "fv_true"}) {
      s.columns.push_back(h.at(fmt::format("{}{}", c, i)));
    }
    series.push_back(std::move(s));
  }
  Series run{"run.csv", {h.at("t"), h.at("theta_err_norm"), h.at("V")}, "t,theta_err_norm,V"};
  if (h.has("pe_min_eig")) {
    run.columns.push_back(h.at("pe_min_eig"));
    run.text += ",pe_min_eig";
  }
  run.text += '\n';
  series.push_back(std::move(run));
  // θ̂_k of the parameters whose relative error applies (relative_error_applies): their
  // relative error, one block each.
  std::vector<std::size_t> theta_k, theta_col;
  const bool theta = !m.theta_final.empty() && m.theta_true.size() == m.theta_final.size();
  for (std::size_t k = 0; theta && k < m.theta_true.size(); ++k) {
    if (!relative_error_applies(m, k)) continue;
    theta_k.push_back(k);
    theta_col.push_back(h.at(fmt::format("theta{}", k + 1)));
  }
  std::vector<std::string> blocks(theta_k.size());
  const std::size_t t_col = h.at("t");
  const double span = run_span(m);
  const double every = span > 0.0 ? span / kRows : 0.0;
  double next = -1e300;
  std::vector<std::string_view> cells;
  std::string last;
  bool last_kept = false;
  auto keep = [&](std::string_view row) {
    split(row, cells);
    for (auto& s : series) {
      for (std::size_t c = 0; c < s.columns.size(); ++c) {
        s.text.append(c ? "," : "").append(s.columns[c] < cells.size() ? cells[s.columns[c]] : "");
      }
      s.text += '\n';
    }
    const std::string_view t = cells[t_col];
    for (std::size_t j = 0; j < theta_k.size(); ++j) {
      const double truth = m.theta_true[theta_k[j]];
      const double est = theta_col[j] < cells.size() ? number(cells[theta_col[j]]) : std::nan("");
      blocks[j] +=
          fmt::format("{},{:.6g},{}\n", t, std::abs(est - truth) / std::abs(truth), theta_k[j] + 1);
    }
  };
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::size_t comma = line.find(',');
    const double t = number(std::string_view(line).substr(0, comma));
    last_kept = !(t < next);
    if (last_kept) {
      keep(line);
      next = t + every * (1.0 - 1e-9);
    } else {
      last = line;
    }
  }
  if (!last_kept && !last.empty()) keep(last);  // the curves end where the run ended
  if (in.bad()) throw OutputError(log.string() + ": read failed");
  create_folder(data_dir);
  for (const auto& s : series) write_text_file(data_dir / s.file, s.text);
  if (theta) {
    std::string text = "t,rel,k\n";
    for (const auto& b : blocks) text += b + "\n";  // a blank line ends a parameter's curve
    write_text_file(data_dir / "theta.csv", text);
  }
}

namespace {

constexpr int kPanelWidth = 440, kPanelHeight = 250;  // [px] at 10 pt

struct Grid {
  int rows, cols;
};

// About 3:2 panels in a landscape grid: 2 joints side by side, 7 as 4 + 3, 16 as 4 × 4.
Grid grid(int n) {
  int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(1.5 * n))));
  const int rows = (n + cols - 1) / cols;
  cols = (n + rows - 1) / rows;
  return {rows, cols};
}

}  // namespace

std::string terminal(const std::string& ext, int width, int height) {
  return ext == "png"
             ? fmt::format("set terminal pngcairo size {},{} enhanced font 'DejaVu Sans,10'\n",
                           width, height)
             : fmt::format("set terminal svg size {},{} enhanced dynamic font 'DejaVu Sans,10'\n",
                           width, height);
}

std::string grid_figure(int n, const std::vector<std::string>& joint_names, const GridFigure& f,
                        const std::string& ext) {
  const Grid g = grid(n);
  // A band above the panels holds the title and one key for all of them, so that no key hides a
  // curve.
  const int band = 95, width = g.cols * kPanelWidth, height = g.rows * kPanelHeight + band;
  const double top = 1.0 - static_cast<double>(band) / height;
  std::string gp = terminal(ext, width, height);
  gp += fmt::format(
      "set output '{}.{}'\nset multiplot layout {},{} title \"{}\" noenhanced font ',12' "
      "margins {:.4f},0.99,{:.4f},{:.4f} spacing {:.4f},{:.4f}\nset ylabel \"{}\"\nunset key\n",
      f.file, ext, g.rows, g.cols, f.title, 80.0 / width, 45.0 / height, top, 75.0 / width,
      70.0 / height, f.ylabel);
  for (int i = 1; i <= n; ++i) {
    const std::size_t u = static_cast<std::size_t>(i - 1);
    const std::string name = u < joint_names.size() ? gnuplot_safe(joint_names[u]) : "";
    // The time axis named under the bottom panels only.
    gp += fmt::format("set title \"{} {}\" noenhanced\n{}\nplot {}\n", i, name,
                      i + g.cols > n ? "set xlabel 't [s]'" : "unset xlabel", f.plot(i));
  }
  // The key: joint 1's curves once more, in an empty plot the width of the band (its ranges
  // hold none of their points), with its margins fixed in screen coordinates.
  gp += fmt::format(
      "set lmargin at screen 0.02\nset rmargin at screen 0.98\nset tmargin at screen {:.4f}\n"
      "set bmargin at screen {:.4f}\nunset border\nunset tics\nunset grid\nunset title\n"
      "unset xlabel\nunset ylabel\nset xrange [-2:-1]\nset yrange [-2:-1]\n"
      "set key inside center center horizontal maxrows 1 noopaque nobox\nplot {}\n",
      1.0 - 28.0 / height, 1.0 - 52.0 / height, f.plot(1));
  return gp +
         "unset multiplot\nunset lmargin\nunset rmargin\nunset tmargin\nunset bmargin\n"
         "set border\nset tics\nset grid lc rgb '#dddddd'\nset autoscale xy\nset key default\n"
         "set key top right box opaque\nset xlabel 't [s]'\n";
}

namespace {

std::string line(const std::string& data, const std::string& using_, const char* style,
                 const std::string& title) {
  return fmt::format("'{}' using {} with lines {} title '{}'", data, using_, style, title);
}

const char* const kEstimate = "lw 1.5 lc rgb '#1f77b4'";
const char* const kTruth = "lw 2 dt 2 lc rgb '#d62728'";

std::string friction_plot(int i, const char* est, const char* truth, const char* symbol) {
  const std::string d = fmt::format("data/joint{}.csv", i);
  return line(d, fmt::format("\"t\":\"{}\"", truth), kTruth, "truth") + ", " +
         line(d, fmt::format("\"t\":\"{}\"", est), kEstimate, fmt::format("{} estimate", symbol));
}

// The relative error of the parameter vector against time in black, the five parameters worst
// at the end (of those whose relative error applies, as in the terminal's digest) in colour (named
// by index in the key, with their final error), every other one in grey beneath: 48 coloured curves
// are a tangle nobody reads. The y range runs from below the smallest final error (so the vector's
// curve is never cut off) up to what the run reached.
std::string theta_figure(const Metrics& m, const std::string& ext) {
  double norm = 0.0;
  for (const double v : m.theta_true) norm += v * v;
  norm = std::sqrt(norm);
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < m.theta_true.size() && k < m.theta_final.size(); ++k) {
    if (relative_error_applies(m, k)) order.push_back(k);
  }
  auto rel = [&](std::size_t k) {
    return std::abs((m.theta_final[k] - m.theta_true[k]) / m.theta_true[k]);
  };
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return rel(a) > rel(b); });
  const std::size_t worst = std::min<std::size_t>(5, order.size());
  double low = norm > 0.0 ? m.theta_error_norm_final / norm : 1.0;
  for (const std::size_t k : order) low = std::min(low, rel(k) > 0.0 ? rel(k) : low);
  if (!(low > 0.0) || !std::isfinite(low)) low = 1e-4;
  low = std::clamp(std::pow(10.0, std::floor(std::log10(low) - 0.3)), 1e-8, 1e-1);
  std::string gp = terminal(ext, 1200, 640);
  gp += fmt::format(
      "set output 'theta_rel_error.{}'\nset offsets 0, 0, 0, 0\nset logscale y\n"
      "set yrange [{:g}:*]\nset title \"Relative error of the {} parameter estimates: the "
      "vector, the {} worst at the end, the others in grey{}\" noenhanced\n"
      "set ylabel \"|θ̂_k − θ_k*| / |θ_k*|\"\nset format y '10^{{%L}}'\n"
      "set key outside right top vertical box opaque\n",
      ext, low, m.theta_true.size(), worst,
      order.size() < m.theta_true.size()
          ? fmt::format(" ({} near 0 left out)", m.theta_true.size() - order.size())
          : std::string());
  static const char* const kColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd"};
  gp += fmt::format(
      "plot 'data/theta.csv' using \"t\":\"rel\" with lines lw 0.7 lc rgb '#c8c8c8' title 'the "
      "other {}'",
      order.size() - worst);
  for (std::size_t j = 0; j < worst; ++j) {
    gp += fmt::format(
        ", 'data/theta.csv' using \"t\":(column(\"k\") == {} ? column(\"rel\") : NaN) with lines "
        "lw 1.5 lc rgb '{}' title 'θ_{{{}}}: {:.3g} % at the end'",
        order[j] + 1, kColours[j], order[j] + 1, 100.0 * rel(order[j]));
  }
  gp += fmt::format(
      ", 'data/run.csv' using \"t\":(column(\"theta_err_norm\")/{:.17g}) with lines lw 2.5 lc "
      "rgb 'black' title '‖θ̂ − θ*‖ / ‖θ*‖: {:.3g} %'\n"
      "set autoscale y\nunset logscale y\nset format y '% h'\n"
      "set offsets 0, 0, graph 0.05, graph 0.05\nset key default\nset key top right box opaque\n",
      norm > 0.0 ? norm : 1.0, norm > 0.0 ? 100.0 * m.theta_error_norm_final / norm : NAN);
  return gp;
}

}  // namespace

std::string joint_figures_script(const Metrics& m, const std::string& ext) {
  auto q = [](int i) {
    const std::string d = fmt::format("data/joint{}.csv", i);
    return line(d, "\"t\":\"qd\"", kTruth, "q_d") + ", " + line(d, "\"t\":\"q\"", kEstimate, "q");
  };
  auto e = [](int i) {
    return line(fmt::format("data/joint{}.csv", i), "\"t\":(1000*(column(\"q\")-column(\"qd\")))",
                "lw 1 lc rgb '#1f77b4'", "q̃ = q − q_d");
  };
  auto tau = [](int i) {
    return line(fmt::format("data/joint{}.csv", i), "\"t\":\"tau\"", "lw 1 lc rgb '#1f77b4'", "τ");
  };
  std::string gp =
      grid_figure(m.joints, m.joint_names, {"positions", "Joint positions", "q [rad]", q}, ext);
  gp += grid_figure(m.joints, m.joint_names, {"errors", "Tracking errors", "q̃ [mrad]", e}, ext);
  gp += grid_figure(m.joints, m.joint_names,
                    {"torques", "Torques applied at the joints", "τ [N·m]", tau}, ext);
  if (!m.fc_final.empty()) {
    gp += grid_figure(m.joints, m.joint_names,
                      {"friction_coulomb",
                       "Coulomb-like friction: estimate and the truth's equivalent coefficient",
                       "f_C [N·m]", [](int i) { return friction_plot(i, "fc", "fc_true", "f̂_C"); }},
                      ext);
    gp += grid_figure(
        m.joints, m.joint_names,
        {"friction_viscous",
         "Viscous-like friction: estimate and the truth's equivalent coefficient",
         "f_v [N·m·s/rad]", [](int i) { return friction_plot(i, "fv", "fv_true", "f̂_v"); }},
        ext);
  }
  if (!m.theta_final.empty() && m.theta_true.size() == m.theta_final.size()) {
    gp += theta_figure(m, ext);
  }
  if (std::isfinite(m.pe_min_eig)) {
    gp += terminal(ext, 1000, 520);
    gp += fmt::format(
        "set output 'pe_min_eig.{}'\nset title \"Persistent excitation: smallest eigenvalue of "
        "the windowed integral of WᵀW\" noenhanced\nset ylabel \"log₁₀ λ_{{min}}\"\nplot "
        "'data/run.csv' using \"t\":(log10(column(\"pe_min_eig\"))) with lines lw 1.5 lc rgb "
        "'#1f77b4' title 'λ_{{min}}(∫ WᵀW dt over the window)'\n",
        ext);
  }
  return gp;
}

std::string gnuplot_safe(const std::string& name) {
  std::string s;
  for (const char ch : name.substr(0, 40)) {
    const auto c = static_cast<unsigned char>(ch);
    s += c < 0x80 && (std::isalnum(c) || ch == '_' || ch == '-' || ch == '.' || ch == ' ') ? ch
                                                                                           : '_';
  }
  return s;
}

}  // namespace cadapt::detail
