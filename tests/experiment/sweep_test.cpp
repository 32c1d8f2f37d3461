// The sweep's definition (sweep.hpp): the grid syntax, the points' order, the draws (seeded,
// in their bounds, their law's moments), sweep.json read back to the same study, sweep.csv's
// rows read back (a torn line dropped, a point twice refused).

#include "cadapt/experiment/sweep.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>
#include <set>

#include "cadapt/config/config.hpp"

namespace cadapt {
namespace {

TEST(sweep, GridValuesSplitAtTopLevelCommas) {
  const SweepGrid g = parse_sweep_grid("plant.initial_q=[0, 0.1],[0.2,0], \"a,b\" ,3");
  EXPECT_EQ(g.key, "plant.initial_q");
  EXPECT_EQ(g.values, (std::vector<std::string>{"[0, 0.1]", "[0.2,0]", "\"a,b\"", "3"}));
  EXPECT_THROW(parse_sweep_grid("k=1,,2"), ConfigError);
  EXPECT_THROW(parse_sweep_grid("k="), ConfigError);
  EXPECT_THROW(parse_sweep_grid("=1"), ConfigError);
}

TEST(sweep, PointsRunTheProductControllerFastest) {
  SweepDefinition d;
  d.grids = {{"plant.payload.mass", {"0", "1", "2"}}, {"controller.gains.lambda_f", {"20", "40"}}};
  d.seeds = 2;
  d.seed_key = "controller.initial.nominal_seed";
  d.controllers = {"slotine_li", "composite_friction+memory"};
  ASSERT_EQ(sweep_points(d), 24u);
  EXPECT_EQ(point_overrides(d, 0),
            (std::vector<std::string>{"plant.payload.mass=0", "controller.gains.lambda_f=20",
                                      "controller.initial.nominal_seed=1",
                                      "controller.type=slotine_li"}));
  EXPECT_EQ(point_overrides(d, 23),
            (std::vector<std::string>{"plant.payload.mass=2", "controller.gains.lambda_f=40",
                                      "controller.initial.nominal_seed=2",
                                      "controller.type=composite_friction",
                                      "controller.adaptation=memory"}));
  // Every point distinct.
  std::set<std::vector<std::string>> all;
  for (std::size_t i = 0; i < 24; ++i) all.insert(point_overrides(d, i));
  EXPECT_EQ(all.size(), 24u);
}

TEST(sweep, DrawsAreSeededInBoundsAndFollowTheirLaw) {
  SweepDefinition d;
  d.randoms = {parse_sweep_random("plant.payload.mass=uniform(1,3)"),
               parse_sweep_random("controller.gains.lambda_f=log_uniform(10,1000)"),
               parse_sweep_random("plant.payload.at=normal(30,2)")};
  d.samples = 1000;
  d.random_seed = 7;
  d.overrides = {"simulation.duration=0.01"};
  prepare_sweep(d, false);
  ASSERT_EQ(d.draws.size(), 1000u);
  double su = 0, sl = 0, sn = 0, sn2 = 0;
  for (const auto& s : d.draws) {
    const double u = std::stod(s[0]), l = std::stod(s[1]), n = std::stod(s[2]);
    ASSERT_TRUE(u > 1 && u < 3);
    ASSERT_TRUE(l > 10 && l < 1000);
    su += u;
    sl += std::log10(l);
    sn += n;
    sn2 += n * n;
  }
  const double N = 1000;
  // Means within 4 standard errors: uniform(1,3) 2 (sd 0.577), log10 of log_uniform 2
  // (sd 0.577), normal 30 (sd 2).
  EXPECT_NEAR(su / N, 2.0, 4 * 0.577 / std::sqrt(N));
  EXPECT_NEAR(sl / N, 2.0, 4 * 0.577 / std::sqrt(N));
  EXPECT_NEAR(sn / N, 30.0, 4 * 2.0 / std::sqrt(N));
  EXPECT_NEAR(std::sqrt(sn2 / N - (sn / N) * (sn / N)), 2.0, 0.2);
  // The same seed draws the same; sweep.json holds the draws.
  SweepDefinition again = d;
  again.draws.clear();
  prepare_sweep(again, false);
  EXPECT_EQ(again.draws, d.draws);
  const SweepDefinition back = parse_sweep_json(sweep_json(d));
  ASSERT_EQ(sweep_points(back), sweep_points(d));
  for (std::size_t i : {0u, 1u, 567u, 999u}) {
    EXPECT_EQ(point_overrides(back, i), point_overrides(d, i));
  }
  EXPECT_EQ(sweep_json(back), sweep_json(d));
}

// sweep.json is input: what it holds is checked as a new study's options are before a resume
// or a worker uses it (parse_sweep_json alone reads it as written).
TEST(sweep, ReadBackDefinitionsAreChecked) {
  SweepDefinition d;
  d.randoms = {parse_sweep_random("plant.payload.mass=uniform(1,3)")};
  d.samples = 2;
  d.overrides = {"simulation.duration=0.01"};
  prepare_sweep(d, false);
  const std::string good = sweep_json(d);
  EXPECT_EQ(sweep_json(read_sweep_json(good)), good);  // the draws kept
  // Random keys with no samples (no draws): a point would read past the draws.
  std::string bad = good;
  bad.replace(bad.find("\"samples\": 2"), 12, "\"samples\": 0");
  bad.replace(bad.find("\"draws\": ["), bad.find("],\n  \"seeds\"") - bad.find("\"draws\": [") + 1,
              "\"draws\": []");
  (void)parse_sweep_json(bad);
  EXPECT_THROW(read_sweep_json(bad), ConfigError);
  EXPECT_THROW(read_sweep_json(bad, false), ConfigError);
  // A study past the bound without --force; with it recorded, the bound is lifted.
  SweepDefinition big;
  big.grids = {{"plant.payload.mass", std::vector<std::string>(1001, "0")}};
  big.seeds = 1000;
  big.seed_key = "controller.initial.nominal_seed";
  EXPECT_THROW(read_sweep_json(sweep_json(big), false), ConfigError);
  big.force = true;
  EXPECT_NO_THROW(read_sweep_json(sweep_json(big), false));
  // A key swept twice, a bad value of a point.
  SweepDefinition twice;
  twice.grids = {{"plant.payload.mass", {"0"}}, {"plant.payload.mass", {"1"}}};
  EXPECT_THROW(read_sweep_json(sweep_json(twice), false), ConfigError);
  SweepDefinition value;
  value.grids = {{"plant.payload.mass", {"0", "-1"}}};
  EXPECT_NO_THROW(read_sweep_json(sweep_json(value), false));
  EXPECT_THROW(read_sweep_json(sweep_json(value)), ConfigError);
}

// A point that cannot be built (here its value is refused by load_config: a configuration
// that changed between the check and the run) is a "failed" row of the header's width, not an
// exception that ends the study.
TEST(sweep, APointThatCannotBeBuiltIsAFailedRow) {
  SweepDefinition d;
  d.grids = {{"plant.payload.mass", {"0", "-1"}}};
  d.overrides = {"simulation.duration=0.01"};
  const std::string header = sweep_csv_header(d, sweep_joints(d));
  const std::string row = run_sweep_point(d, 1);
  const auto cells = [](const std::string& line) {
    std::size_t n = 1;
    bool quoted = false;
    for (const char c : line) {
      if (c == '"') quoted = !quoted;
      n += (c == ',' && !quoted) ? 1 : 0;
    }
    return n;
  };
  EXPECT_EQ(cells(row), cells(header)) << row;
  EXPECT_NE(row.find(",failed,"), std::string::npos) << row;
  EXPECT_NE(row.find("plant.payload.mass"), std::string::npos) << row;
  EXPECT_EQ(run_sweep_point(d, 0).find(",failed,"), std::string::npos);
}

TEST(sweep, RowsReadBack) {
  const std::string h = "point,x";
  const auto rows = sweep_rows(h + "\n2,b\n0,a\n1,c", h, 3);  // the last line torn
  EXPECT_EQ(rows, (std::vector<std::string>{"0,a", "", "2,b"}));
  EXPECT_THROW(sweep_rows(h + "\n0,a\n0,a\n", h, 3), ConfigError);
  EXPECT_THROW(sweep_rows(h + "\n3,a\n", h, 3), ConfigError);
  EXPECT_THROW(sweep_rows("point,y\n", h, 3), ConfigError);
  // A damaged row (a half line fused with the next) has not the header's cells: refused.
  EXPECT_THROW(sweep_rows(h + "\n0,a\n1,b2,c\n", h, 3), ConfigError);
  EXPECT_THROW(sweep_rows(h + "\n0\n", h, 3), ConfigError);
  EXPECT_EQ(sweep_rows(h + "\n1,\"b,c\"\n", h, 3)[1], "1,\"b,c\"");  // a quoted comma
}

// One process per study folder: a second one on a locked folder is refused, naming it.
TEST(sweep, AStudysFolderIsLocked) {
  const auto folder =
      std::filesystem::temp_directory_path() / ("cadapt-sweep-lock-" + std::to_string(::getpid()));
  std::filesystem::remove_all(folder);
  SweepOptions o;
  o.definition.overrides = {"simulation.duration=0.01"};
  prepare_sweep(o.definition, false);
  o.out = folder;
  o.figures = false;
  o.workers = 1;
  ASSERT_EQ(run_sweep(o).ran, 1u);
  o.resume = true;
  EXPECT_EQ(run_sweep(o).ran, 0u);  // the lock is released at the end
  const int fd = ::open((folder / kSweepLockName).c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // another process's run
  try {
    (void)run_sweep(o);
    ADD_FAILURE() << "a locked study was resumed";
  } catch (const OutputFolderError& e) {
    EXPECT_NE(std::string(e.what()).find(folder.string()), std::string::npos) << e.what();
  }
  ::close(fd);
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace cadapt

namespace cadapt {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), {}};
}

// The figures and the page read sweep.csv and sweep.json, which are input: a metric cell that
// is empty or not a number leaves its point out (counted, not plotted as 0, no exception), and
// a key or value with a line break cannot add a line to the gnuplot script.
TEST(sweep, FiguresTakeDamagedCellsAndValuesSafely) {
  const auto folder = std::filesystem::temp_directory_path() /
                      ("cadapt-sweep-figures-" + std::to_string(::getpid()));
  std::filesystem::remove_all(folder);
  SweepOptions o;
  o.definition.grids = {{"plant.payload.mass", {"0", "0.5", "1"}}};
  o.definition.overrides = {"simulation.duration=0.01"};
  prepare_sweep(o.definition, false);
  o.out = folder;
  o.figures = false;
  o.workers = 1;
  ASSERT_EQ(run_sweep(o).ran, 3u);
  // Points 0 and 1: completed, their first joint's tail RMS error empty and damaged.
  std::string csv = slurp(folder / "sweep.csv");
  std::vector<std::string> lines;
  for (std::size_t a = 0, b; (b = csv.find('\n', a)) != std::string::npos; a = b + 1) {
    lines.push_back(csv.substr(a, b - a));
  }
  ASSERT_EQ(lines.size(), 4u);
  std::size_t col = 0;
  for (std::size_t a = 0; lines[0].compare(a, 17, "rms_error_tail_1,") != 0; ++a) {
    col += lines[0][a] == ',';
  }
  for (std::size_t l : {1u, 2u}) {
    std::size_t a = 0;
    for (std::size_t k = 0; k < col; ++k) a = lines[l].find(',', a) + 1;
    lines[l].replace(a, lines[l].find(',', a) - a, l == 1 ? "" : "x1");
  }
  csv.clear();
  for (const auto& l : lines) csv += l + "\n";
  std::ofstream(folder / "sweep.csv") << csv;
  const int joints = sweep_joints(o.definition);
  (void)write_sweep_report(folder, o.definition, joints);
  EXPECT_NE(slurp(folder / "report.html").find("(2 without a finite metric, left out)"),
            std::string::npos);
  // A value of a grid key (as a hand-edited sweep.json could hold it) with a line break.
  SweepDefinition injected = o.definition;
  injected.grids[0].values[2] = "1\nsystem('touch pwned')";
  (void)render_sweep_figures(folder, injected, joints);
  const std::string gp = slurp(folder / "figures/sweep.gp");
  ASSERT_FALSE(gp.empty());
  EXPECT_EQ(gp.find("\nsystem("), std::string::npos) << gp;
  EXPECT_EQ(gp.find("pwned'"), std::string::npos) << gp;
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace cadapt
