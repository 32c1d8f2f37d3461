// A sweep run (sweep.hpp): one point as a row of sweep.csv, the rows streamed as points finish
// on worker threads, resumed from what a stopped study left.

#include "cadapt/experiment/sweep.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <mutex>
#include <thread>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/experiment/run_folder.hpp"
#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/input_file.hpp"
#include "cadapt/sim/closed_loop.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

// A number cell: shortest round-trip form, empty for NaN/inf (issue 24's rule: no words in
// numeric columns).
std::string num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }
std::string num_at(const std::vector<double>& v, std::size_t j) {
  return j < v.size() ? num(v[j]) : std::string();
}

// A text cell, quoted when it holds a comma, a quote or a line break.
std::string text_cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"') q += '"';
    q += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return q + "\"";
}

const char* const kJointMetrics[] = {
    "rms_error_tail", "max_abs_error_tail", "rms_error",   "max_abs_error",
    "rms_tau",        "max_abs_tau",        "settle_time", "saturation_time"};

std::vector<std::string> joint_cells(const Metrics& m, int joints) {
  std::vector<std::string> cells;
  const std::vector<double>* v[] = {
      &m.rms_error_tail, &m.max_abs_error_tail, &m.rms_error,   &m.max_abs_error,
      &m.rms_tau,        &m.max_abs_tau,        &m.settle_time, &m.saturation_time};
  for (const auto* series : v) {
    for (int j = 0; j < joints; ++j) cells.push_back(num_at(*series, static_cast<std::size_t>(j)));
  }
  return cells;
}

double theta_rel_error(const Metrics& m) {
  if (m.theta_true.empty() || m.theta_final.size() != m.theta_true.size()) {
    return std::nan("");
  }
  double e = 0.0, t = 0.0;
  for (std::size_t i = 0; i < m.theta_true.size(); ++i) {
    e += (m.theta_final[i] - m.theta_true[i]) * (m.theta_final[i] - m.theta_true[i]);
    t += m.theta_true[i] * m.theta_true[i];
  }
  return t > 0.0 ? std::sqrt(e / t) : std::nan("");
}

// The cells naming the point: its index, the swept values, sample, seed, controller.
std::vector<std::string> point_cells(const SweepDefinition& def, std::size_t index,
                                     const std::string& controller) {
  std::vector<std::string> cells{std::to_string(index)};
  const auto sets = point_overrides(def, index);
  const std::size_t swept = def.grids.size() + def.randoms.size();
  for (std::size_t k = 0; k < swept; ++k) {
    cells.push_back(text_cell(sets[k].substr(sets[k].find('=') + 1)));
  }
  const std::size_t nc = std::max<std::size_t>(def.controllers.size(), 1);
  const std::size_t ns = static_cast<std::size_t>(std::max(def.seeds, 1));
  if (!def.randoms.empty()) cells.push_back(std::to_string(index / nc / ns % def.draws.size()));
  if (def.seeds > 0) cells.push_back(std::to_string(index / nc % ns + 1));
  cells.push_back(text_cell(controller));
  return cells;
}

std::string join(const std::vector<std::string>& cells) {
  std::string s;
  for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
  return s;
}

std::string controller_name(const SweepDefinition& def, std::size_t index, const Config& cfg) {
  if (!def.controllers.empty()) return def.controllers[index % def.controllers.size()];
  std::string name(to_string(cfg.controller.type));
  if (cfg.controller.adaptation != Config::Controller::Adaptation::kGradient) {
    name += "+" + std::string(to_string(cfg.controller.adaptation));
  }
  return name;
}

// Appends lines to sweep.csv, one call at a time, each flushed; a failed write is an
// OutputError naming the file, and every later one too (a line after a half-written one would
// fuse with it).
class RowFile {
 public:
  explicit RowFile(const fs::path& path) : path_(path), f_(std::fopen(path.c_str(), "a")) {
    if (!f_) throw OutputError(path_.string() + ": cannot open for appending");
  }
  ~RowFile() {
    if (f_) std::fclose(f_);
  }
  RowFile(const RowFile&) = delete;
  RowFile& operator=(const RowFile&) = delete;
  void append(const std::string& line) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (failed_) throw OutputError(path_.string() + ": not written after an earlier failed write");
    if (std::fputs((line + "\n").c_str(), f_) == EOF || std::fflush(f_) != 0) {
      failed_ = true;
      throw OutputError(path_.string() + ": write failed");
    }
  }

 private:
  fs::path path_;
  std::FILE* f_;
  std::mutex mutex_;
  bool failed_ = false;
};

// The study's folder held by one process: an exclusive flock on FOLDER/.sweep.lock for the
// whole run (not on sweep.csv, which is renamed over). A second process is refused
// (OutputFolderError: exit 2) naming the folder.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& folder) {
    const fs::path path = folder / kSweepLockName;
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutputFolderError(path.string() + ": cannot open: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd_);
      throw OutputFolderError(folder.string() +
                              (err == EWOULDBLOCK
                                   ? ": another cadapt sweep is running this study"
                                   : std::string(": cannot lock: ") + std::strerror(err)));
    }
  }
  ~FolderLock() { ::close(fd_); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// Cell k of a CSV line, as written (a quoted cell with its quotes).
std::string cell_at(const std::string& line, std::size_t k) {
  std::size_t at = 0;
  bool quoted = false;
  std::string cell;
  for (const char c : line) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) {
      if (at++ == k) return cell;
      cell.clear();
    } else {
      cell += c;
    }
  }
  return at == k ? cell : std::string();
}

// The cells of a CSV line: commas outside quotes, plus one.
std::size_t cell_count(const std::string& line) {
  std::size_t n = 1;
  bool quoted = false;
  for (const char c : line) {
    if (c == '"') quoted = !quoted;
    n += (c == ',' && !quoted) ? 1 : 0;
  }
  return n;
}

}  // namespace

fs::path default_sweep_folder(const SweepDefinition& def) {
  const Config base = load_config(def.config_paths, def.overrides);
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  fs::path p = fs::path("out") / (base.scenario.name + "-sweep") / stamp;
  for (int k = 2; fs::exists(p); ++k) {
    p = fs::path("out") / (base.scenario.name + "-sweep") / fmt::format("{}-{}", stamp, k);
  }
  return p;
}

int sweep_joints(const SweepDefinition& def) {
  return make_robot(load_config(def.config_paths, def.overrides)).truth->num_joints();
}

std::string sweep_csv_header(const SweepDefinition& def, int joints) {
  std::vector<std::string> h{"point"};
  for (const auto& g : def.grids) h.push_back(g.key);
  for (const auto& r : def.randoms) h.push_back(r.key);
  if (!def.randoms.empty()) h.emplace_back("sample");
  if (def.seeds > 0) h.emplace_back("seed");
  for (const char* c : {"controller", "status", "stop_reason", "stop_time", "wall_time"}) {
    h.emplace_back(c);
  }
  for (const char* m : kJointMetrics) {
    for (int j = 1; j <= joints; ++j) h.push_back(fmt::format("{}_{}", m, j));
  }
  for (const char* c :
       {"theta_error_norm_final", "theta_rel_error_final", "theta_learn_time_10pct",
        "theta_learn_time_5pct", "pe_min_eig", "safety_reason", "safety_joint", "safety_time"}) {
    h.emplace_back(c);
  }
  return join(h);
}

std::string run_sweep_point(const SweepDefinition& def, std::size_t index, const fs::path& run_dir,
                            const std::atomic<bool>* stop, bool* interrupted) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::string> sets = def.overrides;
  for (auto& s : point_overrides(def, index)) sets.push_back(std::move(s));
  Metrics m;
  std::string failure, controller;
  int joints = 0;
  // Everything the point builds is in the try: a point that cannot run is a "failed" row, not
  // the end of the study.
  try {
    const Config cfg = load_config(def.config_paths, sets);
    controller = controller_name(def, index, cfg);
    if (run_dir.empty()) {
      Scenario sc = build_scenario(cfg);
      joints = sc.model->num_joints();
      m = simulate(sc, nullptr, {}, stop);
    } else {
      joints = make_robot(cfg).truth->num_joints();
      m = run_into(cfg, run_dir, false, {}, stop).metrics;
    }
  } catch (const OutputError&) {
    throw;
  } catch (const std::exception& e) {
    failure = e.what();
    if (controller.empty() && !def.controllers.empty()) {
      controller = def.controllers[index % def.controllers.size()];
    }
    joints = sweep_joints(def);  // the header's (the study's configuration was checked)
  }
  std::vector<std::string> cells = point_cells(def, index, controller);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (interrupted)
    *interrupted = stop && stop->load() && (failure.empty() && m.status != "completed");
  if (!failure.empty()) {
    cells.insert(cells.end(), {"failed", text_cell(failure), "", num(wall)});
    const std::size_t rest = std::size(kJointMetrics) * static_cast<std::size_t>(joints) + 8;
    cells.insert(cells.end(), rest, "");
    return join(cells);
  }
  cells.insert(cells.end(), {m.status, text_cell(m.stop_reason),
                             m.status == "completed" ? "" : num(m.stop_time), num(wall)});
  for (auto& c : joint_cells(m, joints)) cells.push_back(std::move(c));
  cells.insert(cells.end(),
               {num(m.theta_final.empty() ? std::nan("") : m.theta_error_norm_final),
                num(theta_rel_error(m)), num(m.theta_learn_time_10), num(m.theta_learn_time_5),
                num(m.pe_min_eig), text_cell(m.safety_reason),
                m.safety_reason.empty() ? "" : std::to_string(m.safety_joint),
                m.safety_reason.empty() ? "" : num(m.safety_time)});
  return join(cells);
}

std::vector<std::string> sweep_rows(const std::string& text, const std::string& header,
                                    std::size_t points) {
  std::vector<std::string> rows(points);
  const std::size_t width = cell_count(header);
  std::size_t pos = 0;
  bool first = true;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // torn: the point runs again
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (first) {
      if (line != header) {
        throw ConfigError("sweep.csv", "sweep.csv: its header is not the study's (sweep.json)");
      }
      first = false;
      continue;
    }
    if (line.empty()) continue;
    std::size_t used = 0;
    unsigned long long i = 0;
    try {
      i = std::stoull(line.substr(0, line.find(',')), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || i >= points) {
      throw ConfigError("sweep.csv", fmt::format("sweep.csv: a row of no point of the study: '{}'",
                                                 line.substr(0, 60)));
    }
    if (cell_count(line) != width) {
      throw ConfigError("sweep.csv", fmt::format("sweep.csv: the row of point {} has {} cells, "
                                                 "the header {} (a damaged line): '{}'",
                                                 i, cell_count(line), width, line.substr(0, 60)));
    }
    if (!rows[i].empty()) {
      throw ConfigError("sweep.csv", fmt::format("sweep.csv: point {} twice", i));
    }
    rows[i] = line;
  }
  return rows;
}

void write_sorted_sweep_csv(const fs::path& folder, const std::string& header,
                            const std::vector<std::string>& rows) {
  std::string text = header + "\n";
  for (const auto& r : rows) {
    if (!r.empty()) text += r + "\n";
  }
  const fs::path tmp = folder / ".sweep.csv.tmp";
  write_text_file(tmp, text);
  std::error_code ec;
  fs::rename(tmp, folder / "sweep.csv", ec);
  if (ec) throw OutputError((folder / "sweep.csv").string() + ": " + ec.message());
}

SweepResult run_sweep(const SweepOptions& o) {
  const SweepDefinition& def = o.definition;
  SweepResult res;
  res.folder = o.out.empty() ? default_sweep_folder(def) : o.out;
  res.points = sweep_points(def);
  const int joints = sweep_joints(def);
  const std::string header = sweep_csv_header(def, joints);
  std::vector<std::string> rows(res.points);
  const fs::path csv = res.folder / "sweep.csv";
  std::unique_ptr<FolderLock> held;
  if (o.resume) {
    held = std::make_unique<FolderLock>(res.folder);
    std::error_code ec;
    if (fs::exists(csv, ec))
      rows = sweep_rows(read_input_file(csv, "sweep.csv", std::uintmax_t{1} << 34), header,
                        res.points);
    write_sorted_sweep_csv(res.folder, header, rows);  // the torn line, if any, gone
  } else {
    std::error_code ec;
    if (fs::exists(res.folder, ec) && !fs::is_directory(res.folder, ec)) {
      throw OutputFolderError(res.folder.string() + ": exists and is not a folder");
    }
    if (fs::exists(res.folder, ec) && !fs::is_empty(res.folder, ec)) {
      throw OutputFolderError(res.folder.string() +
                              ": not empty (continue a stopped study with --resume, or choose "
                              "another --out)");
    }
    create_folder(res.folder);
    held = std::make_unique<FolderLock>(res.folder);
    write_text_file(res.folder / "sweep.json", sweep_json(def));
    write_text_file(csv, header + "\n");
  }
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < res.points; ++i) {
    if (rows[i].empty()) todo.push_back(i);
  }
  res.already = res.points - todo.size();
  RowFile file(csv);
  const std::atomic<bool> never{false};
  const std::atomic<bool>* stop = o.stop_request ? o.stop_request : &never;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  res.workers = std::max<std::size_t>(
      1, std::min<std::size_t>(o.workers > 0 ? static_cast<std::size_t>(o.workers) : cores,
                               todo.size()));
  std::atomic<std::size_t> next{0};
  std::mutex told;
  std::size_t done = res.already;
  std::exception_ptr error;
  auto work = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < todo.size();) {
      if (stop->load()) return;
      const std::size_t i = todo[k];
      try {
        fs::path run_dir;
        if (def.keep_runs) {
          run_dir = res.folder / "runs" / std::to_string(i);
          std::error_code ec;
          fs::remove_all(run_dir, ec);  // what an interrupted run left
          create_folder(run_dir);
        }
        bool interrupted = false;
        std::string row = run_sweep_point(def, i, run_dir, stop, &interrupted);
        if (interrupted) {
          if (!run_dir.empty()) {
            std::error_code ec;
            fs::remove_all(run_dir, ec);
          }
          return;
        }
        file.append(row);
        const std::lock_guard<std::mutex> lock(told);
        rows[i] = std::move(row);
        ++res.ran;
        if (o.progress) o.progress(++done, res.points, res.already);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(told);
        if (!error) error = std::current_exception();
        next.store(todo.size());
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < res.workers; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  res.interrupted = std::any_of(rows.begin(), rows.end(), [](const auto& r) { return r.empty(); });
  // The status column's cell (a swept text value or a message may hold ",completed,").
  const std::size_t status = def.grids.size() + def.randoms.size() + 2 +
                             (def.randoms.empty() ? 0 : 1) + (def.seeds > 0 ? 1 : 0);
  for (const auto& r : rows) {
    if (!r.empty() && cell_at(r, status) != "completed") ++res.stopped;
  }
  if (!res.interrupted) {
    write_sorted_sweep_csv(res.folder, header, rows);
    if (o.figures) {
      const FiguresResult f = render_sweep_figures(res.folder, def, joints);
      res.figures_ok = f.ok;
      res.figures_message = f.message;
    }
    // The page is a view of the table: its failure (but a failed write) is a notice.
    try {
      res.report_notice = write_sweep_report(res.folder, def, joints).notice;
    } catch (const OutputError&) {
      throw;
    } catch (const std::exception& e) {
      res.report_notice = std::string("report.html not written: ") + e.what();
    }
  }
  return res;
}

}  // namespace cadapt
