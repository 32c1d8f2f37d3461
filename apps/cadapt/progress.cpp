#include "progress.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

namespace cadapt::app {
namespace {

constexpr double kQuietStart = 1.0;  // [s] before anything is shown
constexpr double kLineEvery = 5.0;   // [s] between lines when not a terminal

std::string time_left(double elapsed, double fraction) {
  if (fraction <= 0.0) return "";
  const double left = elapsed * (1.0 - fraction) / fraction;
  char buf[48];
  if (left >= 60.0) {
    std::snprintf(buf, sizeof buf, "%d min %02d s left", static_cast<int>(left / 60.0),
                  static_cast<int>(std::fmod(left, 60.0)));
  } else {
    std::snprintf(buf, sizeof buf, "%.0f s left", std::ceil(left));
  }
  return buf;
}

}  // namespace

std::function<void(double)> command_progress(const std::string& label, bool quiet) {
  if (quiet) return {};
  struct State {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    double last_line = 0.0;
    bool shown = false, done = false;
  };
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  auto st = std::make_shared<State>();
  return [st, label, terminal](double fraction) {
    if (st->done) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - st->start).count();
    if (elapsed < kQuietStart && fraction < 1.0) return;
    if (elapsed < kQuietStart && !st->shown) return;  // finished within the first second
    const std::string left = fraction < 1.0 ? time_left(elapsed, fraction) : "done";
    if (terminal) {
      const int width = 30;
      const int filled = static_cast<int>(std::min(1.0, fraction) * width);
      std::fprintf(stderr, "\r%s [%s%s] %3.0f%%  %-20s", label.c_str(),
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - filled), '.').c_str(),
                   100.0 * fraction, left.c_str());
      if (fraction >= 1.0) std::fprintf(stderr, "\n");
    } else if (fraction >= 1.0 || elapsed - st->last_line >= kLineEvery || !st->shown) {
      std::fprintf(stderr, "%s: %3.0f%% (%s, %.0f s so far)\n", label.c_str(), 100.0 * fraction,
                   left.c_str(), elapsed);
      st->last_line = elapsed;
    }
    std::fflush(stderr);
    st->shown = true;
    if (fraction >= 1.0) st->done = true;
  };
}

}  // namespace cadapt::app
