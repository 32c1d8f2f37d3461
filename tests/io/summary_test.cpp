// The report of a comparison: each run's row from its metrics (scaled, blank where a value does
// not apply), one Markdown table per friction truth, and overlays of the runs that have results.

#include "cadapt/io/summary.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <set>
#include <sstream>

#include "io_support.hpp"

namespace cadapt {
namespace {

using test::contains;
using test::read_text;
namespace fs = std::filesystem;

ComparedRun completed(const std::string& friction, const std::string& controller) {
  ComparedRun r;
  r.friction = friction;
  r.controller = controller;
  r.outcome = RunOutcome::kCompleted;
  Metrics& m = r.metrics;
  m.rms_error_tail = {0.0012341, 0.0005};
  m.max_abs_error_tail = {0.004, 0.002};
  m.rms_tau = {12.3456, 1.5};
  m.settle_time = {3.25, std::nan("")};
  m.theta_final = {1.0, 0.2, 0.04, 2.0};
  m.theta_true = {3.0, 0.0, 4.0, 0.0};  // ‖θ*‖ = 5
  m.theta_error_norm_final = 0.5;       // 10 %
  m.fc_rel_error = {0.052, -0.1};
  m.fv_rel_error = {std::nan(""), 0.25};
  return r;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) v.push_back(line);
  return v;
}

TEST(Summary, OutcomesHaveStableNames) {
  EXPECT_EQ(to_string(RunOutcome::kCompleted), "completed");
  EXPECT_EQ(to_string(RunOutcome::kStopped), "stopped");
  EXPECT_EQ(to_string(RunOutcome::kFailed), "failed");
  EXPECT_EQ(to_string(RunOutcome::kNotRun), "not_run");
  Metrics m;
  EXPECT_EQ(outcome_of(m), RunOutcome::kCompleted);
  m.status = "stopped";
  EXPECT_EQ(outcome_of(m), RunOutcome::kStopped);
}

TEST(Summary, ARowPerRunFromItsMetrics) {
  ComparedRun failed;
  failed.friction = "paper";
  failed.controller = "slotine_li";
  failed.outcome = RunOutcome::kFailed;
  failed.error = "boom";
  ComparedRun not_run = failed;
  not_run.controller = "pd_gravity";
  not_run.outcome = RunOutcome::kNotRun;
  const std::vector<ComparedRun> runs = {completed("paper", "composite_friction"),
                                         completed("paper", "composite"), failed, not_run};
  const SummaryTables t = summary_tables(runs, {"paper"}, 2, 60.0);
  const auto csv = lines(t.csv);
  ASSERT_EQ(csv.size(), 5u);
  EXPECT_EQ(csv[0],
            "friction,controller,status,tail_rms_err1_mrad,tail_rms_err2_mrad,tail_max_err1_mrad,"
            "tail_max_err2_mrad,rms_tau1_Nm,rms_tau2_Nm,settle1_1mrad_s,settle2_1mrad_s,"
            "theta_rel_err_pct,fc1_rel_err_pct,fc2_rel_err_pct,fv1_rel_err_pct,fv2_rel_err_pct");
  // Errors in mrad, ‖θ̃‖/‖θ*‖ = 0.5/5, friction errors; every cell a number or empty (the
  // 1 mrad band never entered is empty: status says the run has results).
  EXPECT_EQ(csv[1],
            "paper,composite_friction,completed,1.234,0.500,4.000,2.000,12.35,1.50,3.25,"
            ",10.0,5.2,-10.0,,25.0");
  // A controller that does not estimate friction has no friction errors.
  EXPECT_EQ(csv[2],
            "paper,composite,completed,1.234,0.500,4.000,2.000,12.35,1.50,3.25,,"
            "10.0,,,,");
  // The Markdown table is for people: "never" and signed friction errors.
  EXPECT_TRUE(contains(t.markdown, "| 3.25 | never | 10.0 | +5.2 | -10.0 |  | +25.0 |"))
      << t.markdown;
  // A run that failed or was not run has no metrics: every cell empty, the 1 mrad band's too
  // ("never" would read as a measurement).
  EXPECT_EQ(csv[3], "paper,slotine_li,failed" + std::string(13, ',')) << csv[3];
  EXPECT_EQ(csv[4], "paper,pd_gravity,not run" + std::string(13, ',')) << csv[4];
}

// A row of compare's `type+law` form (controller.adaptation) is its type's: composite_friction
// with another adaptation law still has friction errors.
TEST(Summary, AnAdaptationLawRowKeepsItsTypesColumns) {
  const SummaryTables t = summary_tables({completed("paper", "composite_friction+least_squares"),
                                          completed("paper", "composite+memory")},
                                         {"paper"}, 2, 60.0);
  const auto csv = lines(t.csv);
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_EQ(csv[1],
            "paper,composite_friction+least_squares,completed,1.234,0.500,4.000,2.000,12.35,1.50,"
            "3.25,,10.0,5.2,-10.0,,25.0");
  EXPECT_TRUE(csv[2].ends_with(",10.0,,,,")) << csv[2];
}

TEST(Summary, OneMarkdownTablePerFrictionTruth) {
  const std::vector<ComparedRun> runs = {completed("paper", "composite"),
                                         completed("lugre", "composite"),
                                         completed("paper", "slotine_li")};
  const SummaryTables t = summary_tables(runs, {"paper", "lugre"}, 2, 30.0);
  const auto md = lines(t.markdown);
  ASSERT_EQ(md.size(), 13u) << t.markdown;
  EXPECT_EQ(md[0], "Friction truth `paper`, 30 s, tail t ≥ 20 s:");
  EXPECT_TRUE(md[2].starts_with("| controller | status | tail RMS q̃1 [mrad] |")) << md[2];
  EXPECT_TRUE(md[3].starts_with("|---|---:|---:|")) << md[3];
  EXPECT_TRUE(md[4].starts_with("| composite | completed | ")) << md[4];
  EXPECT_TRUE(md[5].starts_with("| slotine_li | completed | ")) << md[5];
  EXPECT_EQ(md[7], "Friction truth `lugre`, 30 s, tail t ≥ 20 s:");
  EXPECT_TRUE(md[11].starts_with("| composite | completed | ")) << md[11];
  // The CSV is grouped the same way: by friction truth, in the order of `frictions`.
  const auto csv = lines(t.csv);
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_TRUE(csv[2].starts_with("paper,slotine_li,")) << csv[2];
  EXPECT_TRUE(csv[3].starts_with("lugre,composite,")) << csv[3];
}

class Overlays : public test::TempDirTest {};

TEST_F(Overlays, OnlyRunsWithResultsAreDrawn) {
  const fs::path bin = test::fake_gnuplot(dir_ / "bin", test::for_each_figure(test::kDrawFigure));
  const test::ScopedPath path(bin.string());
  std::vector<ComparedRun> runs = {completed("paper", "composite"),
                                   completed("paper", "slotine_li"),
                                   completed("paper", "pd_gravity")};
  runs[1].outcome = RunOutcome::kFailed;
  runs[2].outcome = RunOutcome::kStopped;
  for (auto& r : runs) r.folder = dir_ / "runs" / r.friction / r.controller;
  const FiguresResult f = render_overlay_figures(dir_, runs, {"paper"}, 2);
  EXPECT_TRUE(f.ok) << f.message;
  const std::string gp = read_text(dir_ / "figures" / "compare.gp");
  for (const char* file : {"paper_error_q1.png", "paper_error_q2.png", "paper_torque_tau1.png",
                           "paper_torque_tau2.png"}) {
    EXPECT_TRUE(contains(gp, std::string("set output '") + file + "'")) << file;
  }
  EXPECT_TRUE(contains(gp, "'../runs/paper/composite/log.csv'"));
  EXPECT_TRUE(contains(gp, "'../runs/paper/pd_gravity/log.csv'"));  // stopped: up to the stop
  EXPECT_FALSE(contains(gp, "slotine_li"));                         // failed: nothing to draw
  // The bars of the tail RMS error: one cluster per joint, one bar per run with results.
  EXPECT_TRUE(contains(gp, "set output 'paper_tail_rms.png'")) << gp;
  const std::string bars = read_text(dir_ / "figures" / "data" / "paper_tail_rms.csv");
  EXPECT_EQ(bars, "joint,composite,pd_gravity\nq1,1.2341,1.2341\nq2,0.5,0.5\n") << bars;
}

// The paper's scheme is drawn last and in black, on top of the others; no two runs share a colour.
TEST_F(Overlays, ThePapersSchemeIsOnTopInBlack) {
  const fs::path bin = test::fake_gnuplot(dir_ / "bin", test::for_each_figure(test::kDrawFigure));
  const test::ScopedPath path(bin.string());
  std::vector<ComparedRun> runs;
  for (const char* c :
       {"composite_friction", "composite_friction+least_squares", "composite_friction+memory",
        "composite_friction_lumped", "composite", "slotine_li", "computed_torque", "pd_gravity"}) {
    runs.push_back(completed("paper", c));
    runs.back().folder = dir_ / "runs" / "paper" / c;
  }
  ASSERT_TRUE(render_overlay_figures(dir_, runs, {"paper"}, 2).ok);
  const std::string gp = read_text(dir_ / "figures" / "compare.gp");
  const std::size_t plot = gp.find("set output 'paper_error_q1.png'");
  ASSERT_NE(plot, std::string::npos);
  const std::string line = gp.substr(
      gp.find("plot ", plot), gp.find('\n', gp.find("plot ", plot)) - gp.find("plot ", plot));
  const std::size_t paper = line.find("runs/paper/composite_friction/log.csv");
  ASSERT_NE(paper, std::string::npos);
  EXPECT_EQ(line.find("log.csv", paper + 40), std::string::npos) << "the paper's scheme is last";
  EXPECT_TRUE(contains(line.substr(paper), "lc rgb '#000000'")) << line;
  std::set<std::string> colours;
  for (std::size_t at = line.find("lc rgb '"); at != std::string::npos;
       at = line.find("lc rgb '", at + 1)) {
    colours.insert(line.substr(at + 8, 7));
  }
  EXPECT_EQ(colours.size(), runs.size()) << line;
}

}  // namespace
}  // namespace cadapt
