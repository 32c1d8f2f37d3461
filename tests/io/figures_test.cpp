// The run's figures: the gnuplot script and how gnuplot is run (a stand-in gnuplot on PATH sees
// its arguments and folder), every way gnuplot can fail as a result, not an exception, and
// figures it left empty or cut short while saying nothing as a failed write.

#include "cadapt/io/figures.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "cadapt/io/checked_write.hpp"
#include "io_support.hpp"

namespace cadapt {
namespace {

using test::contains;
using test::read_text;
namespace fs = std::filesystem;

class Figures : public test::TempDirTest {
 protected:
  // A `gnuplot` in `bin/` that runs `body` (a sh script), for PATH = bin/ only.
  fs::path fake_gnuplot(const std::string& body) { return test::fake_gnuplot(dir_ / "bin", body); }
  // The message of the OutputError render_run_figures throws (empty if none).
  std::string output_error(const Metrics& m) {
    try {
      render_run_figures(dir_, m);
    } catch (const OutputError& e) {
      return e.what();
    }
    return "";
  }
  int count(const std::string& text, const std::string& what) {
    int n = 0;
    for (std::size_t at = 0; (at = text.find(what, at)) != std::string::npos; at += what.size()) {
      ++n;
    }
    return n;
  }
};

TEST_F(Figures, TheScriptDrawsFigures4To15FromTheLogAsPngAndSvg) {
  const fs::path bin = fake_gnuplot("printf '%s\\n' \"$(pwd)\" \"$@\" > called.txt; " +
                                    test::for_each_figure(test::kDrawFigure));
  const test::ScopedPath path(bin.string());
  Metrics m;
  m.theta_true = {0.85, 0.18, 0.0358, 2.379};
  const FiguresResult r = render_run_figures(dir_, m);
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.message, "");
  const std::string gp = read_text(dir_ / "figures" / "figures.gp");
  // 12 figures, twice (PNG, SVG); no persistent-excitation report without its numbers.
  EXPECT_EQ(count(gp, "set output '"), 24);
  EXPECT_EQ(count(gp, ".png'\n"), 12);
  EXPECT_TRUE(contains(gp, "set output 'fig04_position_q1.png'"));
  EXPECT_TRUE(contains(gp, "set output 'fig15_viscous.svg'"));
  EXPECT_TRUE(contains(gp, "'../log.csv'"));
  EXPECT_TRUE(contains(gp, "θ_3* = 0.0358"));  // the truth line of Figure 12
  EXPECT_FALSE(contains(gp, "pe_min_eig"));
  // gnuplot ran in figures/ on the script, by its name.
  EXPECT_EQ(read_text(dir_ / "figures" / "called.txt"),
            (dir_ / "figures").string() + "\nfigures.gp\n");

  m.pe_min_eig = 1e-3;
  ASSERT_TRUE(render_run_figures(dir_, m).ok);
  EXPECT_EQ(count(read_text(dir_ / "figures" / "figures.gp"), "set output 'pe_min_eig."), 2);
}

TEST_F(Figures, MissingGnuplotIsAResultAndTheScriptIsKept) {
  const test::ScopedPath path((dir_ / "empty").string());
  const FiguresResult r = render_run_figures(dir_, Metrics{});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.message,
            "gnuplot not found: figures skipped (install it: apt-get install "
            "gnuplot-nox; then cd figures && gnuplot figures.gp in the results folder)");
  EXPECT_TRUE(fs::exists(dir_ / "figures" / "figures.gp"));
}

TEST_F(Figures, AFailingGnuplotLeavesItsOutputInGnuplotLog) {
  const test::ScopedPath path(fake_gnuplot("echo 'line 3: undefined variable'; exit 3").string());
  const FiguresResult r = render_run_figures(dir_, Metrics{});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.message,
            "gnuplot failed: gnuplot exited with status 3; its output is in "
            "figures/gnuplot.log (figures incomplete: 24 of the figures missing or incomplete: "
            "fig04_position_q1.png, fig05_position_q2.png, fig06_error_q1.png, "
            "fig07_error_q2.png, fig08_torque_tau1.png, fig09_torque_tau2.png and 18 more; cd "
            "figures && gnuplot figures.gp in the results folder)");
  EXPECT_TRUE(contains(read_text(dir_ / "figures" / "gnuplot.log"), "line 3: undefined variable"));
}

TEST_F(Figures, ASuccessfulRenderRemovesAnOldGnuplotLog) {
  fs::create_directories(dir_ / "figures");
  test::write_text(dir_ / "figures" / "gnuplot.log", "an old failure");
  const test::ScopedPath path(fake_gnuplot(test::for_each_figure(test::kDrawFigure)).string());
  EXPECT_TRUE(render_run_figures(dir_, Metrics{}).ok);
  EXPECT_FALSE(fs::exists(dir_ / "figures" / "gnuplot.log"));
}

// gnuplot exits 0 when its writes fail (a full disk): the files it was asked for tell.
TEST_F(Figures, FiguresLeftEmptyOrCutShortAreAFailedWrite) {
  {
    const test::ScopedPath path(fake_gnuplot(test::for_each_figure(": > \"$f\"")).string());
    EXPECT_EQ(output_error(Metrics{}),
              (dir_ / "figures").string() +
                  ": 24 of the figures missing or incomplete: fig04_position_q1.png, "
                  "fig05_position_q2.png, fig06_error_q1.png, fig07_error_q2.png, "
                  "fig08_torque_tau1.png, fig09_torque_tau2.png and 18 more after gnuplot ended "
                  "without an error (the disk is full or failing, or a file-size limit was "
                  "reached)");
  }
  fs::remove_all(dir_ / "figures");
  {
    // Cut short: a PNG without its IEND chunk, an SVG without </svg>.
    const test::ScopedPath path(
        fake_gnuplot(
            test::for_each_figure(R"(case "$f" in fig04*.png) printf '\211PNG\r\n' > "$f";; )"
                                  R"(fig15*.svg) printf '<svg>\n<path d=' > "$f";; )"
                                  R"(*) )" +
                                  test::kDrawFigure + ";; esac"))
            .string());
    const std::string e = output_error(Metrics{});
    EXPECT_TRUE(contains(e,
                         ": 2 of the figures missing or incomplete: fig04_position_q1.png, "
                         "fig15_viscous.svg after gnuplot"))
        << e;
  }
  fs::remove_all(dir_ / "figures");
  {
    // One missing, the others complete.
    const test::ScopedPath path(
        fake_gnuplot(test::for_each_figure("[ \"$f\" = fig10_theta1.svg ] || { " +
                                           test::kDrawFigure + "; }"))
            .string());
    EXPECT_TRUE(contains(output_error(Metrics{}),
                         ": 1 of the figures missing or incomplete: fig10_theta1.svg after"));
  }
}

// A gnuplot that stops (a script error, Ctrl-C: gnuplot then exits 1) is a result that names
// the figures it did not make.
TEST_F(Figures, AnInterruptedGnuplotNamesTheFiguresItDidNotMake) {
  const test::ScopedPath path(fake_gnuplot("n=0; " +
                                           test::for_each_figure("n=$((n+1)); [ $n -gt 22 ] || { " +
                                                                 test::kDrawFigure + "; }") +
                                           "; exit 1")
                                  .string());
  const FiguresResult r = render_run_figures(dir_, Metrics{});
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.message, "gnuplot exited with status 1"));
  EXPECT_TRUE(contains(r.message,
                       "2 of the figures missing or incomplete: fig14_coulomb.svg, "
                       "fig15_viscous.svg; cd figures"))
      << r.message;
}

TEST_F(Figures, AScriptThatCannotBeWrittenIsAnOutputError) {
  test::write_text(dir_ / "figures", "a file where the folder goes");
  EXPECT_THROW(render_run_figures(dir_, Metrics{}), OutputError);
}

// The progress of the figures: gnuplot (the stand-in) draws a figure and waits until the test's
// progress callback has seen it, so every step is told, in order, and the end once, as 1.
TEST_F(Figures, ProgressTellsTheFiguresDoneInOrderAndTheEnd) {
  const std::string wait_for_ack =
      R"(i=0; while [ ! -e "ack.$f" ] && [ $i -lt 3000000 ]; do i=$((i+1)); done)";
  const fs::path bin = fake_gnuplot(test::for_each_figure(test::kDrawFigure + "; " + wait_for_ack));
  const test::ScopedPath path(bin.string());
  const fs::path fig = dir_ / "figures";
  std::vector<double> told;
  const auto progress = [&](double fraction) {
    if (told.empty() || told.back() != fraction) told.push_back(fraction);
    for (const auto& e : fs::directory_iterator(fig)) {
      const std::string name = e.path().filename().string();
      if (!name.starts_with("ack.") && (name.ends_with(".png") || name.ends_with(".svg"))) {
        std::ofstream(fig / ("ack." + name)) << "";
      }
    }
  };
  Metrics m;
  m.theta_true = {0.85, 0.18, 0.0358, 2.379};
  const FiguresResult r = render_run_figures(dir_, m, FigureLayout::kPaper, nullptr, progress);
  EXPECT_TRUE(r.ok) << r.message;
  ASSERT_EQ(told.size(), 25u);  // 0/24 … 23/24 while it draws, then 1
  for (std::size_t k = 0; k < 24; ++k) EXPECT_DOUBLE_EQ(told[k], static_cast<double>(k) / 24.0);
  EXPECT_EQ(told.back(), 1.0);
}

}  // namespace
}  // namespace cadapt
