// Sweeps (docs/sweep.md): a study's definition checked and drawn by the library, one point run
// (what a Dask task calls on a worker), and the whole study on local threads.

#include "cadapt/experiment/sweep.hpp"

#include <pybind11/stl.h>

#include <atomic>
#include <filesystem>

#include "bindings.hpp"
#include "interruptible.hpp"

namespace py = pybind11;

namespace cadapt::python {
namespace {

// (sweep.json text, sweep.csv header, points) of a study given as the command line's options.
py::tuple sweep_plan(const std::vector<std::string>& config_paths,
                     const std::vector<std::string>& overrides,
                     const std::vector<std::string>& grids, const std::vector<std::string>& randoms,
                     int samples, std::uint64_t random_seed, int seeds, const std::string& seed_key,
                     const std::vector<std::string>& controllers, bool keep_runs, bool force) {
  SweepDefinition d;
  d.config_paths = config_paths;
  d.overrides = overrides;
  for (const auto& g : grids) d.grids.push_back(parse_sweep_grid(g));
  for (const auto& r : randoms) d.randoms.push_back(parse_sweep_random(r));
  d.samples = samples;
  d.random_seed = random_seed;
  d.seeds = seeds;
  d.seed_key = seed_key;
  d.controllers = controllers;
  d.keep_runs = keep_runs;
  run_interruptibly([&](const std::atomic<bool>* stop) { prepare_sweep(d, force, stop); });
  return py::make_tuple(sweep_json(d), sweep_csv_header(d, sweep_joints(d)), sweep_points(d));
}

// A definition that came from sweep.json or a task: checked (every point's configuration too
// with `every_point`: a resumed study), its draws kept.
SweepDefinition checked(const std::string& definition, bool every_point) {
  SweepDefinition d;
  run_interruptibly(
      [&](const std::atomic<bool>* stop) { d = read_sweep_json(definition, every_point, stop); });
  return d;
}

std::string sweep_point(const std::string& definition, std::size_t index) {
  const SweepDefinition d = checked(definition, false);
  if (index >= sweep_points(d)) throw py::index_error("point " + std::to_string(index));
  std::string row;
  run_interruptibly([&](const std::atomic<bool>* stop) {
    bool interrupted = false;
    row = run_sweep_point(d, index, {}, stop, &interrupted);
  });
  return row;
}

py::dict sweep_run(const std::string& definition, const std::string& out, bool resume, int workers,
                   bool figures) {
  SweepOptions o;
  o.definition = checked(definition, resume);
  o.out = out;
  o.resume = resume;
  o.workers = workers;
  o.figures = figures;
  SweepResult r;
  run_interruptibly([&](const std::atomic<bool>* stop) {
    o.stop_request = stop;
    r = run_sweep(o);
  });
  py::dict d;
  d["folder"] = r.folder.string();
  d["points"] = r.points;
  d["already"] = r.already;
  d["ran"] = r.ran;
  d["workers"] = r.workers;
  d["interrupted"] = r.interrupted;
  d["figures_ok"] = r.figures_ok;
  d["figures_message"] = r.figures_message;
  return d;
}

py::tuple sweep_figures(const std::string& folder, const std::string& definition) {
  const SweepDefinition d = checked(definition, false);
  const int joints = sweep_joints(d);
  const FiguresResult f = render_sweep_figures(folder, d, joints);
  const HtmlReportResult page = write_sweep_report(folder, d, joints);
  return py::make_tuple(f.ok, f.message, page.notice);
}

}  // namespace

void bind_sweep(py::module_& m) {
  m.def("_sweep_plan", &sweep_plan);
  m.def("_sweep_point", &sweep_point, py::arg("definition"), py::arg("index"));
  m.def("_sweep_run", &sweep_run);
  m.def("_sweep_figures", &sweep_figures);
  m.def(
      "_sweep_header",
      [](const std::string& definition, bool every_point) {
        const SweepDefinition d = checked(definition, every_point);
        return py::make_tuple(sweep_csv_header(d, sweep_joints(d)), sweep_points(d));
      },
      py::arg("definition"), py::arg("every_point") = false);
  m.def("_sweep_default_out", [](const std::string& definition) {
    return default_sweep_folder(parse_sweep_json(definition)).string();
  });
  m.def("_sweep_rows", [](const std::string& text, const std::string& header, std::size_t n) {
    return sweep_rows(text, header, n);
  });
  m.def("_sweep_write_sorted",
        [](const std::string& folder, const std::string& header,
           const std::vector<std::string>& rows) { write_sorted_sweep_csv(folder, header, rows); });
}

}  // namespace cadapt::python
