// The summary figures of a finished sweep (sweep.hpp, docs/sweep.md): the worst joint's tail
// RMS error of every completed point, as box plots per controller, against the first grid key
// (median per value and controller), and as a heatmap over the first two grid keys (median per
// cell, one per controller). Data files in figures/data/, one gnuplot script, figures/sweep.gp.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include "cadapt/experiment/sweep.hpp"
#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/html_report.hpp"
#include "cadapt/io/input_file.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// A name safe in a file name and in a gnuplot string.
std::string plain(const std::string& s) {
  std::string p;
  for (const char c : s) p += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return p;
}
// A label inside a gnuplot '...' string: no quote or backslash (the string would end), and no
// control character (a line break would start a command: the keys and values come from
// sweep.json, which is input).
std::string label(const std::string& s) {
  std::string p;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'' || c == '\\' || c == '"' || u < 0x20 || u == 0x7f) continue;
    p += c;
  }
  return p;
}

// A number cell: NaN if empty or not entirely a number (a damaged cell is not an exception).
double number_cell(const std::string& s) {
  if (s.empty()) return std::nan("");
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() ? v : std::nan("");
}

struct Point {
  std::size_t index = 0;          // the point's number
  std::vector<std::size_t> grid;  // index of each grid key's value
  std::string controller;
  double metric = 0.0;  // worst joint's tail RMS [mrad]
};

// The completed points of sweep.csv, the controllers in order of appearance, and the count of
// rows.
struct Study {
  std::vector<Point> points;
  std::vector<std::string> controllers;
  std::size_t rows = 0;
  std::size_t no_metric = 0;                   // completed, but the metric is not finite
  std::map<std::string, std::size_t> rows_of;  // per controller, every status
};

Study read_study(const fs::path& folder, const SweepDefinition& def, int joints) {
  const std::string text =
      read_input_file(folder / "sweep.csv", "sweep.csv", std::uintmax_t{1} << 34);
  std::vector<std::string> lines;
  for (std::size_t pos = 0, nl; (nl = text.find('\n', pos)) != std::string::npos; pos = nl + 1) {
    lines.push_back(text.substr(pos, nl - pos));
  }
  Study st;
  if (lines.size() < 2) return st;
  const auto header = csv_cells(lines[0]);
  const auto col = [&header](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t c_ctrl = col("controller"), c_status = col("status");
  for (std::size_t l = 1; l < lines.size(); ++l) {
    const auto cells = csv_cells(lines[l]);
    if (cells.size() != header.size()) continue;
    ++st.rows;
    ++st.rows_of[cells[c_ctrl]];
    if (cells[c_status] != "completed") continue;
    Point p;
    p.index = static_cast<std::size_t>(l - 1);
    const double index = number_cell(cells[0]);
    if (index >= 0 && index < 1e18) p.index = static_cast<std::size_t>(index);
    p.controller = cells[c_ctrl];
    if (std::find(st.controllers.begin(), st.controllers.end(), p.controller) ==
        st.controllers.end()) {
      st.controllers.push_back(p.controller);
    }
    // The worst joint; a joint without a finite value leaves the point out of the figures
    // (std::max would take a NaN for a 0).
    for (int j = 1; j <= joints && std::isfinite(p.metric); ++j) {
      const std::size_t k = col(fmt::format("rms_error_tail_{}", j));
      const double v = k < cells.size() ? number_cell(cells[k]) : std::nan("");
      p.metric = std::isfinite(v) ? std::max(p.metric, 1e3 * v) : std::nan("");
    }
    if (!std::isfinite(p.metric)) {
      ++st.no_metric;
      continue;
    }
    for (const auto& g : def.grids) {
      const auto& values = g.values;
      std::string cell = cells[col(g.key)];
      p.grid.push_back(
          static_cast<std::size_t>(std::find(values.begin(), values.end(), cell) - values.begin()));
    }
    st.points.push_back(std::move(p));
  }
  return st;
}

}  // namespace

HtmlReportResult write_sweep_report(const fs::path& folder, const SweepDefinition& def,
                                    int joints) {
  const Study st = read_study(folder, def, joints);
  HtmlReport r;
  r.title = fmt::format("cadapt sweep: {} points", sweep_points(def));
  r.notes.push_back(fmt::format(
      "{} rows in sweep.csv, {} completed{}; the metric: the worst "
      "joint's tail RMS error [mrad]",
      st.rows, st.points.size() + st.no_metric,
      st.no_metric ? fmt::format(" ({} without a finite metric, left out)", st.no_metric)
                   : std::string()));
  ReportTable t;
  t.title = "Per controller";
  t.header = {"controller", "points", "completed", "median [mrad]", "min [mrad]", "max [mrad]"};
  ReportChart chart;
  chart.title = "Every completed point";
  chart.ylabel = "worst joint's tail RMS error [mrad]";
  chart.xlabel = "point";
  chart.linked = false;
  chart.points = true;
  chart.log_y = true;
  for (const auto& c : st.controllers) {
    std::vector<double> m;
    ReportSeries series;
    series.name = c;
    for (const auto& p : st.points) {
      if (p.controller != c) continue;
      m.push_back(p.metric);
      series.t.push_back(static_cast<double>(p.index));
      series.y.push_back(p.metric);
    }
    const auto [lo, hi] = std::minmax_element(m.begin(), m.end());
    const auto g = [&m](double v) { return m.empty() ? std::string() : fmt::format("{:.4g}", v); };
    t.rows.push_back({c, std::to_string(st.rows_of.at(c)), std::to_string(m.size()), g(median(m)),
                      g(m.empty() ? 0.0 : *lo), g(m.empty() ? 0.0 : *hi)});
    chart.series.push_back(std::move(series));
  }
  r.tables.push_back(std::move(t));
  if (!chart.series.empty()) r.charts.push_back(std::move(chart));
  r.links.emplace_back("sweep.csv", "sweep.csv");
  // The figures, linked (and shown where the page has no interactive charts).
  std::error_code ec;
  std::vector<std::string> figures;
  for (const auto& e : fs::directory_iterator(folder / "figures", ec)) {
    if (e.path().extension() == ".png") figures.push_back(e.path().filename().string());
  }
  std::sort(figures.begin(), figures.end());
  for (const auto& f : figures) {
    r.images.push_back("figures/" + f);
    r.links.emplace_back("figures/" + f, "figures/" + f);
  }
  r.configuration = read_input_file(folder / "sweep.json", "sweep.json", std::uintmax_t{64} << 20);
  r.configuration_title = "The study (sweep.json)";
  return write_html_report(folder / "report.html", r);
}

FiguresResult render_sweep_figures(const fs::path& folder, const SweepDefinition& def, int joints) {
  const Study st = read_study(folder, def, joints);
  const auto& points = st.points;
  const auto& controllers = st.controllers;
  if (points.empty()) return {false, "no completed point: no summary figures"};
  const fs::path fig = folder / "figures";
  create_folder(fig / "data");
  const std::string metric = "worst joint's tail RMS error [mrad]";
  std::string gp =
      "set terminal pngcairo size 900,600 noenhanced font 'DejaVu Sans,11'\nset grid\n"
      "set datafile missing NaN\n";
  // Box plots per controller, over every completed point of it (the seeds, samples, grids).
  {
    std::string tics, plot = "plot ";
    for (std::size_t c = 0; c < controllers.size(); ++c) {
      std::string data;
      for (const auto& p : points) {
        if (p.controller == controllers[c]) data += fmt::format("{}\n", p.metric);
      }
      const std::string file = fmt::format("data/box_{}.dat", c);
      write_text_file(fig / file, data);
      tics += fmt::format("{}'{}' {}", c ? ", " : "", label(controllers[c]), c + 1);
      plot += fmt::format("{}'{}' using ({}):1 with boxplot lc {} notitle", c ? ", " : "", file,
                          c + 1, c + 1);
    }
    gp += fmt::format(
        "set output 'box_controllers.png'\nset title 'Every completed point per controller'\n"
        "set ylabel \"{}\"\nset xtics ({})\nset style fill solid 0.3\n"
        "set style boxplot outliers pointtype 7\nset xrange [0.5:{}.5]\nset logscale y\n{}\n"
        "unset logscale y\nset autoscale x\n",
        metric, tics, controllers.size(), plot);
  }
  // The metric against the first grid key: the median per value and controller.
  if (!def.grids.empty()) {
    const auto& g = def.grids[0];
    std::string plot = "plot ";
    for (std::size_t c = 0; c < controllers.size(); ++c) {
      std::string data;
      for (std::size_t v = 0; v < g.values.size(); ++v) {
        std::vector<double> m;
        for (const auto& p : points) {
          if (p.controller == controllers[c] && p.grid[0] == v) m.push_back(p.metric);
        }
        data += fmt::format("{} {}\n", v, median(m));
      }
      const std::string file = fmt::format("data/vs_{}.dat", c);
      write_text_file(fig / file, data);
      plot += fmt::format("{}'{}' using 1:2 with linespoints lw 2 title '{}'", c ? ", " : "", file,
                          label(controllers[c]));
    }
    std::string tics;
    for (std::size_t v = 0; v < g.values.size(); ++v) {
      tics += fmt::format("{}'{}' {}", v ? ", " : "", label(g.values[v]), v);
    }
    gp += fmt::format(
        "set output 'metric_vs_{}.png'\nset title 'Median over the other axes'\n"
        "set xlabel '{}'\nset ylabel \"{}\"\nset xtics ({})\nset logscale y\n{}\n"
        "unset logscale y\nset xtics autofreq\n",
        plain(g.key), label(g.key), metric, tics, plot);
  }
  // Heatmaps over the first two grid keys, one per controller.
  if (def.grids.size() >= 2) {
    const auto &gx = def.grids[0], &gy = def.grids[1];
    std::string xt, yt;
    for (std::size_t v = 0; v < gx.values.size(); ++v) {
      xt += fmt::format("{}'{}' {}", v ? ", " : "", label(gx.values[v]), v);
    }
    for (std::size_t v = 0; v < gy.values.size(); ++v) {
      yt += fmt::format("{}'{}' {}", v ? ", " : "", label(gy.values[v]), v);
    }
    for (std::size_t c = 0; c < controllers.size(); ++c) {
      std::string data;
      for (std::size_t y = 0; y < gy.values.size(); ++y) {
        for (std::size_t x = 0; x < gx.values.size(); ++x) {
          std::vector<double> m;
          for (const auto& p : points) {
            if (p.controller == controllers[c] && p.grid[0] == x && p.grid[1] == y) {
              m.push_back(p.metric);
            }
          }
          data += fmt::format("{} {} {}\n", x, y, median(m));
        }
        data += "\n";
      }
      const std::string file = fmt::format("data/heat_{}.dat", c);
      write_text_file(fig / file, data);
      gp += fmt::format(
          "set output 'heatmap_{}.png'\nset title \"{}: median {}\"\nset xlabel '{}'\n"
          "set ylabel '{}'\nset xtics ({})\nset ytics ({})\nset xrange [-0.5:{}.5]\n"
          "set yrange [-0.5:{}.5]\nset palette defined (0 '#ffffcc', 1 '#fd8d3c', 2 '#800026')\n"
          "set style fill solid 1.0\n"  // the box plots' translucent fill would pale the colour box
          "plot '{}' using 1:2:3 with image notitle, '{}' using 1:2:(sprintf('%.3g', $3)) "
          "with labels notitle\nset autoscale\n",
          plain(controllers[c]), label(controllers[c]), metric, label(gx.key), label(gy.key), xt,
          yt, gx.values.size() - 1, gy.values.size() - 1, file, file);
    }
  }
  write_text_file(fig / "sweep.gp", gp);
  return run_gnuplot(fig, "sweep.gp");
}

}  // namespace cadapt
