#include "cadapt/experiment/run_folder.hpp"

#include <functional>

#include "cadapt/config/factory.hpp"
#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/figures.hpp"
#include "cadapt/io/metrics_json.hpp"

namespace cadapt {

bool uses_paper_layout(const Config& config) {
  return config.robot.model == Config::Robot::Model::kTwoLink;
}

RunResult run_into(const Config& config, const std::filesystem::path& dir, bool figures,
                   const ProgressFn& progress, const std::atomic<bool>* stop_request) {
  write_text_file(dir / "config.yaml", to_yaml(config));
  RunResult r;
  r.folder = dir;
  CheckedLog log(dir / "log.csv");
  r.metrics = simulate(config, &log, progress, stop_request);
  r.outcome = outcome_of(r.metrics);
  // The metrics are written even if the log could not be (they are complete); every failure is
  // reported, the log's first.
  std::string failed;
  auto attempt = [&failed](const std::function<void()>& step) {
    try {
      step();
    } catch (const OutputError& e) {
      failed += (failed.empty() ? "" : "; ") + std::string(e.what());
    }
  };
  attempt([&] { log.check(); });
  attempt([&] { write_text_file(dir / "metrics.json", to_json(r.metrics)); });
  if (!failed.empty()) throw OutputError(failed);
  if (figures) {
    const FiguresResult f = render_run_figures(
        dir, r.metrics, uses_paper_layout(config) ? FigureLayout::kPaper : FigureLayout::kJoints,
        stop_request);
    r.figures_ok = f.ok;
    r.figures_message = f.message;
  }
  return r;
}

RunResult run_to_folder(const Config& config, const RunOptions& options) {
  OutputDir dir(options.out, config.scenario.name, options.force, options.notice);
  RunResult r = dir.writing([&] {
    return run_into(config, dir.staging(), options.figures, options.progress, options.stop_request);
  });
  dir.commit();
  r.folder = dir.final_path();
  return r;
}

}  // namespace cadapt
