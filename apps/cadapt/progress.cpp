#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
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

std::string bar_text(const std::string& label, double fraction, const std::string& left) {
  const int width = 30;
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
  char pct[16];
  std::snprintf(pct, sizeof pct, "%3.0f%%", 100.0 * fraction);
  std::string s = "\r" + label + " [" + std::string(static_cast<std::size_t>(filled), '#') +
                  std::string(static_cast<std::size_t>(width - filled), '.') + "] " + pct + "  ";
  s += left;
  if (left.size() < 20) s += std::string(20 - left.size(), ' ');  // clears a longer old text
  if (fraction >= 1.0) s += "\n";
  return s;
}

std::string line_text(const std::string& label, double fraction, const std::string& left,
                      double elapsed) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%3.0f%% (", 100.0 * fraction);
  std::string s = label + ": " + buf + left + (left.empty() ? "" : ", ");
  std::snprintf(buf, sizeof buf, "%.0f s so far)\n", elapsed);
  return s + buf;
}

}  // namespace

std::function<void(double)> make_progress(const std::string& label, bool terminal,
                                          std::function<double()> now,
                                          std::function<void(const std::string&)> write) {
  struct State {
    double last_line = 0.0;
    bool shown = false, done = false;
  };
  auto st = std::make_shared<State>();
  return [st, label, terminal, now = std::move(now), write = std::move(write)](double fraction) {
    if (st->done) return;
    const double elapsed = now();
    // Nothing within the first second, not even the end of a command that finished in it.
    if (elapsed < kQuietStart && !st->shown) return;
    const std::string left = fraction < 1.0 ? time_left(elapsed, fraction) : "done";
    if (terminal) {
      write(bar_text(label, fraction, left));
    } else if (fraction >= 1.0 || elapsed - st->last_line >= kLineEvery || !st->shown) {
      write(line_text(label, fraction, left, elapsed));
      st->last_line = elapsed;
    } else {
      return;
    }
    st->shown = true;
    if (fraction >= 1.0) st->done = true;
  };
}

std::function<void(double)> command_progress(const std::string& label, bool quiet) {
  if (quiet) return {};
  const auto start = std::chrono::steady_clock::now();
  return make_progress(
      label, ::isatty(STDERR_FILENO) != 0,
      [start] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      },
      [](const std::string& text) {
        std::fputs(text.c_str(), stderr);
        std::fflush(stderr);
      });
}

}  // namespace cadapt::app
