#include "cadapt/experiment/run_folder.hpp"

#include <functional>

#include "cadapt/config/factory.hpp"
#include "cadapt/experiment/html_reports.hpp"
#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/figures.hpp"
#include "cadapt/io/metrics_json.hpp"

namespace cadapt {

bool uses_paper_layout(const Config& config) {
  return config.robot.model == Config::Robot::Model::kTwoLink;
}

namespace {

// Writes every row to both sinks (the file and the caller's).
class TeeLog final : public LogSink {
 public:
  TeeLog(LogSink& a, LogSink& b) : a_(a), b_(b) {}
  void begin(const std::vector<std::string>& columns) override {
    a_.begin(columns);
    b_.begin(columns);
  }
  void row(const double* values, std::size_t n) override {
    a_.row(values, n);
    b_.row(values, n);
  }
  void end() override {
    a_.end();
    b_.end();
  }

 private:
  LogSink &a_, &b_;
};

}  // namespace

RunResult run_into(const Config& config, const std::filesystem::path& dir, bool figures,
                   const ProgressFn& progress, const std::atomic<bool>* stop_request,
                   const ProgressFn& figures_progress) {
  Scenario sc = build_scenario(config);
  return run_into(config, sc, dir, figures, nullptr, progress, stop_request, figures_progress);
}

RunResult run_into(const Config& config, Scenario& scenario, const std::filesystem::path& dir,
                   bool figures, LogSink* also_log, const ProgressFn& progress,
                   const std::atomic<bool>* stop_request, const ProgressFn& figures_progress) {
  write_text_file(dir / "config.yaml", to_yaml(config));
  RunResult r;
  r.folder = dir;
  CheckedLog log(dir / "log.csv");
  if (also_log) {
    TeeLog tee(log, *also_log);
    r.metrics = simulate(scenario, &tee, progress, stop_request);
  } else {
    r.metrics = simulate(scenario, &log, progress, stop_request);
  }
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
        stop_request, figures_progress);
    r.figures_ok = f.ok;
    r.figures_message = f.message;
  }
  // The interactive report, from the files just written (docs/report.md).
  try {
    r.report_notice = write_run_report(config, dir, r.metrics).notice;
  } catch (const OutputError&) {
    throw;
  } catch (const std::exception& e) {  // e.g. a log cut short: the run's results stand
    r.report_notice = std::string("report.html not written: ") + e.what();
  }
  return r;
}

RunResult run_to_folder(const Config& config, const RunOptions& options) {
  OutputDir dir(options.out, config.scenario.name, options.force, options.notice);
  RunResult r = dir.writing([&] {
    return run_into(config, dir.staging(), options.figures, options.progress, options.stop_request,
                    options.figures_progress);
  });
  dir.commit();
  r.folder = dir.final_path();
  return r;
}

}  // namespace cadapt
