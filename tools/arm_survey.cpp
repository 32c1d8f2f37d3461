// arm_survey: the derived defaults on N seeded random arms (tools/random_arm.hpp), each run with
// only robot.urdf set, as a user who brings an arm would: completed or where and why it stopped,
// the tail RMS of the worst joint, and the time the defaults took to derive. Writes the table and
// a histogram as Markdown (docs/arms.md quotes one).
//
//   arm_survey [--count N] [--first SEED] [--duration S] [--jobs J] [--out DIR]

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "random_arm.hpp"

namespace {

namespace fs = std::filesystem;

struct Row {
  std::uint64_t seed = 0;
  int joints = 0;
  bool completed = false;
  std::string stop;         // reason (empty if completed)
  double stop_time = 0.0;   // [s]
  int stop_joint = 0;       // the supervisor's joint (1-based, 0: none)
  double stop_value = 0.0;  // and the offending value [SI]
  double tail_max = 0.0;    // largest tail RMS over the joints [rad]
  int worst = 0;            // its joint (1-based)
  double derive = 0.0;      // wall time of loading + deriving the defaults [s]
  std::string error;        // a configuration the defaults could not make
};

Row survey_one(std::uint64_t seed, double duration, const fs::path& dir) {
  Row row;
  row.seed = seed;
  try {
    const cadapt::tools::RandomArm arm = cadapt::tools::random_arm(seed);
    row.joints = arm.joints;
    const fs::path file = dir / fmt::format("arm_{}.urdf", seed);
    {
      std::ofstream f(file);
      f << arm.urdf;
      if (!f) throw std::runtime_error("cannot write " + file.string());
    }
    const auto t0 = std::chrono::steady_clock::now();
    const cadapt::Config c =
        cadapt::parse_config("", {"robot.model=urdf", "robot.urdf=" + fs::absolute(file).string(),
                                  fmt::format("simulation.duration={}", duration)});
    row.derive = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const cadapt::Metrics m = cadapt::simulate(c);
    row.completed = m.status == "completed";
    row.stop = m.stop_reason;
    row.stop_time = m.stop_time;
    row.stop_joint = m.safety_joint;
    row.stop_value = m.safety_value;
    for (std::size_t i = 0; i < m.rms_error_tail.size(); ++i) {
      const double e = m.rms_error_tail[i];
      if (!(e <= row.tail_max)) {
        row.tail_max = e;
        row.worst = static_cast<int>(i) + 1;
      }
    }
  } catch (const std::exception& e) {
    row.error = e.what();
  }
  return row;
}

std::string markdown(const std::vector<Row>& rows, double duration) {
  const auto count = static_cast<double>(rows.size());
  int completed = 0, within3 = 0, within16 = 0, early = 0, errors = 0;
  std::vector<double> tails;
  double derive_max = 0.0;
  for (const Row& r : rows) {
    if (!r.error.empty()) {
      ++errors;
      continue;
    }
    derive_max = std::max(derive_max, r.derive);
    if (r.completed) {
      ++completed;
      tails.push_back(r.tail_max);
      within3 += r.tail_max <= 3e-3;
      within16 += r.tail_max <= 1.6e-3;
    } else if (r.stop_time < 1.0) {
      ++early;
    }
  }
  std::sort(tails.begin(), tails.end());
  const double median = tails.empty() ? NAN : tails[tails.size() / 2];
  std::string s = fmt::format(
      "{} arms (seeds {} to {}), {} s each, only robot.urdf set.\n\n"
      "- completed: {} ({:.1f} %); stopped: {} ({} in the first second); no configuration: {}\n"
      "- completed with tail RMS <= 3 mrad on every joint: {} ({:.1f} %); <= 1.6 mrad: {} "
      "({:.1f} %)\n"
      "- tail RMS of the worst joint, completed runs: median {:.2f} mrad, range {:.2f} to "
      "{:.2f}\n- deriving the defaults: at most {:.3f} s per arm (wall time, this machine)\n\n",
      rows.size(), rows.empty() ? 0 : rows.front().seed, rows.empty() ? 0 : rows.back().seed,
      duration, completed, 100.0 * completed / count, count - completed - errors, early, errors,
      within3, 100.0 * within3 / count, within16, 100.0 * within16 / count, 1e3 * median,
      tails.empty() ? NAN : 1e3 * tails.front(), tails.empty() ? NAN : 1e3 * tails.back(),
      derive_max);
  // The histogram of the worst joint's tail RMS (stopped runs in their own bar).
  const double edges[] = {0.0, 1e-3, 1.6e-3, 3e-3, 5e-3, 1e-2, INFINITY};
  const char* labels[] = {"< 1", "1 - 1.6", "1.6 - 3", "3 - 5", "5 - 10", ">= 10"};
  s += "| tail RMS, worst joint [mrad] | arms | |\n|---|---:|---|\n";
  for (int b = 0; b < 6; ++b) {
    const auto k = std::count_if(tails.begin(), tails.end(),
                                 [&](double t) { return t >= edges[b] && t < edges[b + 1]; });
    s += fmt::format("| {} | {} | {} |\n", labels[b], k,
                     std::string(static_cast<std::size_t>(k), '#'));
  }
  const auto stopped = static_cast<std::size_t>(count - completed - errors);
  s += fmt::format("| stopped | {} | {} |\n\n", stopped, std::string(stopped, '#'));
  s += "| seed | joints | completed | stop (t [s]: reason) | tail RMS max [mrad] | joint | "
       "derive [s] |\n|---:|---:|---|---|---:|---:|---:|\n";
  for (const Row& r : rows) {
    if (!r.error.empty()) {
      s += fmt::format("| {} | {} | error | {} | | | |\n", r.seed, r.joints, r.error);
      continue;
    }
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {:.3f} |\n", r.seed, r.joints,
                     r.completed ? "yes" : "no",
                     r.completed ? ""
                                 : fmt::format("{:.3f}: {} (joint {}, {:.3g})", r.stop_time, r.stop,
                                               r.stop_joint, r.stop_value),
                     r.completed ? fmt::format("{:.3f}", 1e3 * r.tail_max) : "-",
                     r.completed ? std::to_string(r.worst) : "-", r.derive);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int count = 50, jobs = 1;
  std::uint64_t first = 1;
  double duration = 20.0;
  fs::path out = "arm_survey";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--count") {
      count = std::stoi(v);
    } else if (a == "--first") {
      first = std::stoull(v);
    } else if (a == "--duration") {
      duration = std::stod(v);
    } else if (a == "--jobs") {
      jobs = std::max(1, std::stoi(v));
    } else if (a == "--out") {
      out = v;
    } else {
      std::fprintf(stderr, "arm_survey: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (argc % 2 == 0 || count < 1) {
    std::fprintf(stderr,
                 "usage: arm_survey [--count N] [--first SEED] [--duration S] [--jobs J] "
                 "[--out DIR]\n");
    return 2;
  }
  fs::create_directories(out);
  std::vector<Row> rows(static_cast<std::size_t>(count));
  std::atomic<int> next{0};
  std::mutex print;
  const auto work = [&] {
    for (int k; (k = next++) < count;) {
      rows[static_cast<std::size_t>(k)] =
          survey_one(first + static_cast<std::uint64_t>(k), duration, out);
      const Row& r = rows[static_cast<std::size_t>(k)];
      const std::lock_guard<std::mutex> lock(print);
      std::fprintf(stderr, "arm %llu (%d joints): %s, tail max %.3f mrad %s",
                   static_cast<unsigned long long>(r.seed), r.joints,
                   !r.error.empty() ? "error" : (r.completed ? "completed" : "stopped"),
                   1e3 * r.tail_max,
                   r.completed ? "" : (r.error.empty() ? r.stop : r.error).c_str());
      if (!r.completed && r.error.empty()) {
        std::fprintf(stderr, " at %.3f s, joint %d, %.3g", r.stop_time, r.stop_joint, r.stop_value);
      }
      std::fprintf(stderr, "\n");
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < jobs; ++j) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  const std::string md = markdown(rows, duration);
  std::ofstream f(out / "survey.md");
  f << md;
  if (!f) {
    std::fprintf(stderr, "arm_survey: cannot write %s\n", (out / "survey.md").c_str());
    return 4;
  }
  std::fwrite(md.data(), 1, md.size(), stdout);
  return 0;
}
