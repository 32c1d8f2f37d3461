#include "run.hpp"

#include <fstream>

#include "figures.hpp"

namespace cadapt::app {

RunOutput run_into(const Config& cfg, const std::filesystem::path& dir, bool no_plots,
                   const ProgressFn& progress, const std::atomic<bool>* stop_request) {
  {
    std::ofstream f(dir / "config.yaml");
    f << to_yaml(cfg);
  }
  RunOutput r;
  {
    CsvLogWriter log((dir / "log.csv").string());
    r.metrics = simulate(cfg, &log, progress, stop_request);
  }
  {
    std::ofstream f(dir / "metrics.json");
    f << to_json(r.metrics);
  }
  if (!no_plots) r.figures_ok = render_figures(dir, r.metrics, r.figures_message);
  return r;
}

}  // namespace cadapt::app
