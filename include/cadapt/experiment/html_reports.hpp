#pragma once
/// @file html_reports.hpp
/// The report.html of each kind of results folder (docs/report.md): a run (`cadapt simulate`,
/// `cadapt run`), a comparison, an identification, an excitation, a preview. Each is built from
/// the files the folder already holds (log.csv, metrics.json's numbers, fit.csv, motion.csv …)
/// and written beside them (html_report.hpp).

#include <filesystem>
#include <string>
#include <vector>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/io/html_report.hpp"
#include "cadapt/sim/metrics.hpp"

namespace cadapt {

struct ComparedRun;
struct IdentificationReport;
struct Excitation;

/// The points the 3-D replay draws for joint positions `q` (n): the base origin, the origin of
/// every joint frame, and the tip (the twin: the end of link 2; a URDF arm: the last body's
/// frame origin moved by twice its centre of mass, the fixed tip frames being merged away),
/// x y z each in the base frame [m], appended to `out`.
class ArmSkeleton {
 public:
  /// The kinematics of `config`'s robot (built as make_robot builds it).
  ArmSkeleton(const Config& config, const Robot& robot);
  ~ArmSkeleton();
  ArmSkeleton(const ArmSkeleton&) = delete;
  ArmSkeleton& operator=(const ArmSkeleton&) = delete;
  /// n.
  int joints() const;
  /// Joint names.
  std::vector<std::string> joint_names() const;
  /// Appends the n + 2 points for `q` to `out`.
  void points(const std::vector<double>& q, std::vector<double>& out);

 private:
  struct Impl;
  Impl* impl_;
};

/// The replay of a motion sampled at `t` (q[i][k]: joint i at t[k]; qd likewise, may be empty),
/// with at most `max_frames` frames (evenly spaced samples).
ReportScene arm_scene(const Config& config, const Robot& robot, const std::vector<double>& t,
                      const std::vector<std::vector<double>>& q,
                      const std::vector<std::vector<double>>& qd, std::size_t max_frames = 1500);

/// The page of the run in `dir` (its log.csv; `metrics` as in metrics.json).
HtmlReport run_report(const Config& config, const std::filesystem::path& dir,
                      const Metrics& metrics);

/// Writes `dir`/report.html for the run there. Never throws for a missing library (the result
/// says so); throws OutputError if the file cannot be written, CsvError if log.csv is unreadable.
HtmlReportResult write_run_report(const Config& config, const std::filesystem::path& dir,
                                  const Metrics& metrics);

/// Writes `dir`/report.html of a comparison whose runs are in `runs` (their folders under
/// `dir`), the tables from summary.csv.
HtmlReportResult write_compare_report(const Config& base, const std::filesystem::path& dir,
                                      const std::vector<ComparedRun>& runs,
                                      const std::vector<std::string>& frictions);

/// Writes `dir`/report.html of an identification (fit.csv, estimates, validation.csv).
HtmlReportResult write_identification_report(const std::filesystem::path& dir,
                                             const IdentificationReport& r);

/// Writes `dir`/report.html of an excitation: the optimized motion (motion.csv) in 3-D and its
/// positions, velocities and accelerations against the limits.
HtmlReportResult write_excitation_report(const std::filesystem::path& dir, const Excitation& e,
                                         const Config& config);

/// `cadapt preview`: the configuration's desired motion over `duration` [s] sampled every `dt`
/// [s], in 3-D and against the joint limits, with no controller run: `dir`/report.html.
HtmlReportResult write_preview_report(const Config& config, const std::filesystem::path& dir,
                                      double dt = 0.01);

}  // namespace cadapt
