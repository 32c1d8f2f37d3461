#pragma once
// `cadapt run` (the controller on hardware, in the real-time loop) and `cadapt plant-server`
// (the simulated twin served over UDP on loopback).

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>

namespace cadapt::app {

/// The two subcommands and their options.
class HardwareCommands {
 public:
  /// Adds `run` and `plant-server` to `app`.
  explicit HardwareCommands(CLI::App& app);
  /// Runs the selected one; nullopt if neither was selected. Throws what the commands throw.
  std::optional<int> dispatch();

 private:
  CLI::App* run_ = nullptr;
  CLI::App* server_ = nullptr;
  std::string config_path_, hardware_ = "udp", out_;
  std::vector<std::string> sets_;
  int port_ = -1;
  double duration_ = -1.0, idle_ = 5.0;
  bool force_ = false, quiet_ = false;
};

}  // namespace cadapt::app
