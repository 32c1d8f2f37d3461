#include "signals.hpp"

#include <fmt/format.h>

#include <csignal>
#include <cstdio>

#include "cli.hpp"

namespace cadapt::app {
namespace {
std::atomic<bool> g_stop_requested{false};
extern "C" void request_stop(int) { g_stop_requested.store(true); }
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

int status_after_writing(const std::filesystem::path& folder) {
  if (!g_stop_requested.load()) return kExitOk;
  fmt::print(stderr,
             "cadapt: stopped by a signal while the results were written (the figures may be "
             "incomplete; everything else is complete in {})\n",
             folder.string());
  return kExitStopped;
}

}  // namespace cadapt::app
