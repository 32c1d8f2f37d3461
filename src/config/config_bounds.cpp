#include "config/config_bounds.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "cadapt/io/input_file.hpp"

namespace cadapt::detail {
namespace {

[[noreturn]] void too_big(const std::string& origin, const std::string& what) {
  throw ConfigError("", fmt::format("{}: {}", origin, what));
}

struct TreeCounter {
  std::string origin;
  std::size_t nodes = 0;

  void walk(const YAML::Node& n, int depth) {
    if (++nodes > limits::kConfigNodes) {
      too_big(origin, fmt::format("more than {} values once YAML aliases are expanded (a "
                                  "configuration has at most {})",
                                  limits::kConfigNodes, limits::kConfigNodes));
    }
    if (depth > limits::kConfigDepth) {
      too_big(origin, fmt::format("nested deeper than {} levels (a configuration is nested at "
                                  "most {} deep; a YAML alias to itself?)",
                                  limits::kConfigDepth, limits::kConfigDepth));
    }
    if (n.IsSequence()) {
      for (const YAML::Node& child : n) walk(child, depth + 1);
    } else if (n.IsMap()) {
      for (auto it = n.begin(); it != n.end(); ++it) {
        walk(it->first, depth + 1);
        walk(it->second, depth + 1);
      }
    }
  }
};

void scenario_name(const std::string& s) {
  const char* key = "scenario.name";
  const auto bad = [&](const std::string& expected) {
    throw ConfigError(key, fmt::format("{}: expected {} (it names the output folder "
                                       "out/<name>/), found '{}'",
                                       key, expected, printable_name(s)));
  };
  if (s.size() > limits::kScenarioName) {
    throw ConfigError(key, fmt::format("{}: expected at most {} characters (it names the output "
                                       "folder out/<name>/), found {}",
                                       key, limits::kScenarioName, s.size()));
  }
  if (s == "." || s == "..") bad("a folder name");
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '/') bad("a name without '/'");
    if (u < 0x20 || u == 0x7f) bad("a name without control characters");
  }
}

}  // namespace

std::string read_config_file(const std::string& path) {
  try {
    return read_input_file(path, "configuration file", limits::kConfigBytes);
  } catch (const InputFileError& e) {
    throw ConfigError("", e.what());
  }
}

void check_text_size(const std::string& text, const std::string& origin) {
  if (text.size() > limits::kConfigBytes) {
    too_big(origin, fmt::format("{} bytes; a configuration is at most {} bytes ({} KiB)",
                                text.size(), limits::kConfigBytes, limits::kConfigBytes / 1024));
  }
}

std::size_t check_tree_size(const YAML::Node& root, const std::string& origin) {
  if (!root.IsDefined()) return 0;
  TreeCounter counter{origin};
  counter.walk(root, 0);
  return counter.nodes;
}

void check_list_length(std::size_t count, std::size_t bound, const std::string& key,
                       const std::string& from, const char* what) {
  if (count <= bound) return;
  const std::string source = from == "--set" ? "--set " + key : from + ": " + key;
  throw ConfigError(
      key, fmt::format("{}: expected at most {} {}, found {}", source, bound, what, count));
}

void validate_bounds(const Config& c, long joints, long parameters) {
  scenario_name(c.scenario.name);
  const auto& s = c.simulation;
  if (s.sample_time < limits::kSampleTimeMin) {
    throw ConfigError(
        "simulation.sample_time",
        fmt::format("simulation.sample_time: expected at least {:g} s (a {:g} MHz "
                    "control loop), found {:g} s",
                    limits::kSampleTimeMin, 1e-6 / limits::kSampleTimeMin, s.sample_time));
  }
  const double periods = s.duration / s.sample_time;
  if (!(periods <= limits::kControlPeriods)) {
    throw ConfigError("simulation.duration",
                      fmt::format("simulation.duration: {:g} s at simulation.sample_time {:g} s "
                                  "is {:.3g} control periods; expected at most {:g} (a duration "
                                  "of at most {:g} s at this sample time)",
                                  s.duration, s.sample_time, periods, limits::kControlPeriods,
                                  limits::kControlPeriods * s.sample_time));
  }
  if (s.substeps > limits::kSubsteps) {
    throw ConfigError("simulation.substeps",
                      fmt::format("simulation.substeps: expected an integer in [1, {}], found {}",
                                  limits::kSubsteps, s.substeps));
  }
  // The persistent-excitation report keeps the filter output W (n x p) of every period of its
  // window (the window is never longer than the run).
  constexpr double kMiB = 1024.0 * 1024.0;
  const double per_period = 8.0 * static_cast<double>(joints * parameters);
  const double window = std::min(s.pe_window, s.duration) / s.sample_time;
  if (window * per_period > limits::kBufferBytes) {
    throw ConfigError(
        "simulation.pe_window",
        fmt::format("simulation.pe_window: a window of {:g} s keeps {:.3g} periods "
                    "of W ({:.0f} MiB); expected at most {:.0f} MiB, a window "
                    "of at most {:.4g} s at simulation.sample_time {:g} s",
                    s.pe_window, window, window * per_period / kMiB, limits::kBufferBytes / kMiB,
                    limits::kBufferBytes / per_period * s.sample_time, s.sample_time));
  }
  // The log ring of `cadapt run`: one row of 3 + 13 n + p numbers per slot (log_columns).
  const double row_bytes = 8.0 * static_cast<double>(3 + 13 * joints + parameters);
  const double ring = static_cast<double>(c.realtime.log_ring) * row_bytes;
  if (ring > limits::kBufferBytes) {
    throw ConfigError("realtime.log_ring",
                      fmt::format("realtime.log_ring: {} rows take {:.0f} MiB; expected at most "
                                  "{:.0f} MiB ({} rows)",
                                  c.realtime.log_ring, ring / kMiB, limits::kBufferBytes / kMiB,
                                  static_cast<long>(limits::kBufferBytes / row_bytes)));
  }
}

}  // namespace cadapt::detail
