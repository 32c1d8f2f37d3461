#include "output.hpp"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <ctime>
#include <fmt/format.h>

namespace fs = std::filesystem;

namespace cadapt::app {
namespace {
std::atomic<bool> g_stop_requested{false};
extern "C" void request_stop(int) { g_stop_requested.store(true); }

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}
}  // namespace

StopOnSignals::StopOnSignals() {
  g_stop_requested = false;
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
}

StopOnSignals::~StopOnSignals() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

const std::atomic<bool>* StopOnSignals::flag() { return &g_stop_requested; }

OutputDir::OutputDir(const std::string& out, const std::string& scenario, bool force) {
  if (out.empty()) {
    // A new folder per run: running the main job twice never fails and never overwrites.
    const fs::path base = fs::path("out") / (scenario.empty() ? "run" : scenario);
    stamp_ = timestamp();
    final_ = base / stamp_;
    while (fs::exists(final_)) final_ = base / fmt::format("{}-{}", stamp_, next_suffix_++);
    is_default_ = true;
  } else {
    force_ = force;
    final_ = fs::path(out);
    if (fs::exists(final_)) {
      if (!fs::is_directory(final_)) {
        throw UsageError(fmt::format("--out {}: exists and is not a folder", out));
      }
      if (!fs::is_empty(final_) && !force) {
        throw UsageError(fmt::format(
            "--out {}: folder exists and is not empty; choose another folder or pass --force "
            "to replace it",
            out));
      }
    }
  }
  const fs::path parent = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  fs::create_directories(parent);
  staging_ = parent / fmt::format(".{}.tmp-{}", final_.filename().string(), ::getpid());
  fs::remove_all(staging_);
  fs::create_directories(staging_);
}

OutputDir::~OutputDir() {
  if (!committed_ && !keep_staging_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void OutputDir::commit() {
  if (force_ && fs::is_directory(final_) && !fs::is_empty(final_)) {
    // --force: move the old folder aside first so a failure leaves either the old or the new
    // results, never neither.
    const fs::path old = staging_.string() + ".old";
    fs::rename(final_, old);
    fs::rename(staging_, final_);
    fs::remove_all(old);
  } else {
    // rename(2) moves a folder onto a missing or an empty folder only, atomically: whatever
    // another run put at final_ in the meantime is never replaced.
    for (;;) {
      std::error_code ec;
      fs::rename(staging_, final_, ec);
      if (!ec) break;
      const bool taken = ec == std::errc::directory_not_empty || ec == std::errc::file_exists;
      if (!is_default_ || !taken) {
        keep_staging_ = true;
        throw std::runtime_error(fmt::format(
            "{}: cannot move the results into place ({}); they are kept in {}", final_.string(),
            taken ? "another run wrote there meanwhile" : ec.message(), staging_.string()));
      }
      final_ = final_.parent_path() / fmt::format("{}-{}", stamp_, next_suffix_++);
    }
  }
  committed_ = true;
  if (is_default_) {
    const fs::path link = final_.parent_path() / "latest";
    std::error_code ec;
    fs::remove(link, ec);
    fs::create_directory_symlink(final_.filename(), link, ec);  // best effort
  }
}

}  // namespace cadapt::app
