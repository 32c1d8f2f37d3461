// `cadapt run` (the controller on hardware, in the real-time loop) and `cadapt plant-server`
// (the simulated twin served over UDP on loopback).

#include <fmt/format.h>

#include <cmath>
#include <csignal>
#include <limits>
#include <memory>
#include <optional>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/experiment/html_reports.hpp"
#include "cadapt/experiment/run_folder.hpp"
#include "cadapt/io/json.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cadapt/io/run_report.hpp"
#include "cadapt/rt/comedi_interface.hpp"
#include "cadapt/rt/hardware.hpp"
#include "cadapt/rt/realtime.hpp"
#include "cli.hpp"

namespace fs = std::filesystem;

namespace cadapt::app {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};  // the first signal received (for the message)
extern "C" void on_signal(int sig) {
  int none = 0;
  g_signal.compare_exchange_strong(none, sig);
  g_stop.store(true);
}

const char* signal_name(int sig) { return sig == SIGINT ? "SIGINT" : "SIGTERM"; }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// Parts of a configuration that only `cadapt simulate` acts on: said once on stderr rather than
// ignored without a word (a configuration written for the twin may well carry them).
void warn_simulation_only(const Config& cfg, const char* command) {
  if (!cfg.faults.empty()) {
    fmt::print(stderr,
               "warning: {}: faults: fault injection belongs to `cadapt simulate`; the {} "
               "configured fault(s) are ignored\n",
               command, cfg.faults.size());
  }
  if (cfg.plant.payload.mass > 0.0) {
    fmt::print(stderr,
               "warning: {}: plant.payload: the payload change belongs to `cadapt "
               "simulate`; ignored\n",
               command);
  }
}

std::string counters_json(const udp::ProtocolCounters& c) {
  return fmt::format(
      "{{\"accepted\": {}, \"short\": {}, \"bad_magic\": {}, \"wrong_version\": {}, "
      "\"malformed\": {}, \"out_of_order\": {}}}",
      c.accepted, c.short_packets, c.bad_magic, c.wrong_version, c.malformed, c.out_of_order);
}

struct HardwareArgs {
  std::string config_path, hardware = "udp", out;
  std::vector<std::string> sets;
  int port = -1;
  double duration = -1.0, idle = 5.0;
  bool force = false, quiet = false;
};

// The configuration of `cadapt run`, with --port and --duration as overrides, checked for what
// the real-time loop needs.
Config run_config(const HardwareArgs& a) {
  std::vector<std::string> all = a.sets;
  if (a.port >= 0) all.push_back(fmt::format("hardware.udp.port={}", a.port));
  if (a.duration >= 0) all.push_back(fmt::format("simulation.duration={}", a.duration));
  const Config cfg = load_config(a.config_path, all);
  if (a.hardware != "udp" && a.hardware != "comedi") {
    throw UsageError(fmt::format("--hardware '{}': expected udp or comedi", a.hardware));
  }
  if (std::abs(cfg.realtime.period - cfg.simulation.sample_time) > 1e-12) {
    throw UsageError(
        fmt::format("realtime.period: expected simulation.sample_time ({} s), the "
                    "period the controller is discretized for, found {} s",
                    cfg.simulation.sample_time, cfg.realtime.period));
  }
  return cfg;
}

// The hardware of --hardware (udp_hw: the UDP interface, for its protocol counters; null for
// Comedi).
struct Hardware {
  std::unique_ptr<ComediApi> comedi_api;
  std::unique_ptr<HardwareInterface> hw;
  UdpHardware* udp_hw = nullptr;
};

Hardware make_hardware(const std::string& hardware, const Config& cfg, int n) {
  Hardware h;
  if (hardware == "udp") {
    UdpOptions uo;
    uo.host = cfg.hardware.udp.host;
    uo.port = cfg.hardware.udp.port;
    uo.timeout = cfg.hardware.udp.timeout;
    uo.stop = &g_stop;  // Ctrl-C ends the wait for the peer's first answer too
    auto u = std::make_unique<UdpHardware>(n, uo);
    h.udp_hw = u.get();
    h.hw = std::move(u);
  } else {
    h.comedi_api = make_comedilib_api();
    h.hw = std::make_unique<ComediHardware>(*h.comedi_api, comedi_options(cfg));
  }
  return h;
}

HardwareRunOptions hardware_run_options(const Config& cfg) {
  HardwareRunOptions ro;
  ro.realtime.period = cfg.realtime.period;
  ro.realtime.priority = cfg.realtime.priority;
  ro.realtime.lock_memory = cfg.realtime.lock_memory;
  ro.realtime.cpu = cfg.realtime.cpu;
  ro.duration = cfg.simulation.duration;
  ro.max_missed = cfg.hardware.udp.max_missed;
  ro.safety = safety_limits(cfg);  // the configuration's safety.* (docs/safety.md)
  ro.log_ring_rows = static_cast<std::size_t>(cfg.realtime.log_ring);
  return ro;
}

// timing.json: the loop's timing statistics, then how the run ended and the link's counters.
std::string timing_json(const HardwareRunResult& r, const Hardware& h,
                        const HardwareRunOptions& ro) {
  std::string t = to_json(r.timing);
  t.resize(t.rfind('}'));
  while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
  t += fmt::format(
      ",\n  \"hardware\": {},\n  \"status\": {},\n  \"stop_reason\": {},\n"
      "  \"stop_detail\": {},\n  \"stop_period\": {},\n  \"last_fresh_period\": {},\n"
      "  \"missed_replies\": {},\n  \"max_missed\": {},\n  \"log_dropped\": {}",
      json_string(h.hw->name()), json_string(r.metrics.status), json_string(r.metrics.stop_reason),
      json_string(r.stop_detail), r.stop_period, r.last_fresh_period, r.missed_replies,
      ro.max_missed, r.log_dropped);
  if (h.udp_hw) t += fmt::format(",\n  \"protocol\": {}", counters_json(h.udp_hw->counters()));
  return t + "\n}\n";
}

// Runs the loop on the hardware into `dir`: config.yaml, log.csv, metrics.json, timing.json.
HardwareRunResult run_into_dir(OutputDir& dir, Scenario& sc, const Config& cfg, Hardware& h,
                               const HardwareRunOptions& ro, bool quiet) {
  const fs::path stage = dir.staging();
  dir.writing([&] { write_text_file(stage / "config.yaml", to_yaml(cfg)); });
  install_signal_handlers();
  HardwareRunResult r;
  // A failed write of the log is reported after the run (the hardware is never left mid-run).
  std::optional<CheckedLog> log;
  dir.writing([&] { log.emplace(stage / "log.csv"); });
  if (!quiet) {
    fmt::print("cadapt run: scenario '{}', controller {}, hardware {}, {:g} s at {:g} Hz\n",
               cfg.scenario.name, to_string(cfg.controller.type), h.hw->name(), ro.duration,
               1.0 / ro.realtime.period);
    std::fflush(stdout);
  }
  try {
    r = run_on_hardware(sc, *h.hw, ro, &*log, &g_stop);
  } catch (const StartInterrupted&) {
    throw;  // a signal before the hardware answered: cmd_run says so (exit status 3)
  } catch (const std::runtime_error& e) {
    // The hardware did not start (no answer, no device): not a bug, exit status 2.
    throw UsageError(e.what());
  }
  // Every file is attempted and every failure named (on a full disk log.csv is cut short and
  // metrics.json and timing.json fail alike): one message, what was written is kept.
  std::string failed;
  const auto attempt = [&failed](const auto& write) {
    try {
      write();
    } catch (const OutputError& e) {
      failed += (failed.empty() ? "" : "; ") + std::string(e.what());
    }
  };
  attempt([&] { log->check(); });
  attempt([&] { write_text_file(stage / "metrics.json", to_json(r.metrics)); });
  attempt([&] { write_text_file(stage / "timing.json", timing_json(r, h, ro)); });
  if (!failed.empty()) dir.writing([&] { throw OutputError(failed); });
  // The interactive report (docs/report.md); a log it cannot read leaves it out, with a notice.
  try {
    const std::string notice = write_run_report(cfg, stage, r.metrics).notice;
    if (!notice.empty()) print_notice(notice);
  } catch (const std::exception& e) {
    print_notice(std::string("report.html not written: ") + e.what());
  }
  return r;
}

int cmd_run(const HardwareArgs& a) {
  const Config cfg = run_config(a);
  Scenario sc = build_scenario(cfg);
  warn_simulation_only(cfg, "run");
  Hardware h;
  try {
    h = make_hardware(a.hardware, cfg, sc.model->num_joints());
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());  // no socket, no route, no Comedi in this build: not a bug
  }
  const HardwareRunOptions ro = hardware_run_options(cfg);
  OutputDir dir(a.out, cfg.scenario.name, a.force, print_notice);
  HardwareRunResult r;
  try {
    r = run_into_dir(dir, sc, cfg, h, ro, a.quiet);
  } catch (const StartInterrupted& e) {
    fmt::print(stderr,
               "cadapt: run stopped by {} before the hardware answered ({}); nothing was run, no "
               "results\n",
               signal_name(g_signal.load()), e.what());
    return kExitStopped;
  }
  dir.commit();
  for (const auto& w : r.timing.warnings) fmt::print(stderr, "warning: {}\n", w);
  if (!a.quiet) {
    const auto& m = r.metrics;
    if (uses_paper_layout(cfg)) {
      fmt::print("  tracking error RMS [mrad]  {:8.3f}  {:8.3f}   max |.| {:8.3f}  {:8.3f}\n",
                 m.rms_error[0] * 1e3, m.rms_error[1] * 1e3, m.max_abs_error[0] * 1e3,
                 m.max_abs_error[1] * 1e3);
    } else {
      fmt::print("{}", joint_table(m));
    }
    fmt::print("  missed replies {}, log rows dropped {}\n{}", r.missed_replies, r.log_dropped,
               timing_table(r.timing));
    fmt::print("  results: {}\n", dir.final_path().string());
  }
  if (r.metrics.status != "completed") {
    const std::string by =
        r.safety.reason == SafetyReason::kInterrupted
            ? fmt::format("by {} (stop_reason interrupted)", signal_name(g_signal.load()))
            : fmt::format("by the safety supervisor: {}", r.stop_detail);
    fmt::print(stderr,
               "cadapt: run stopped at t = {:.3f} s {}; safe torque written, hardware stopped "
               "(results up to the stop are kept)\n",
               r.metrics.stop_time, by);
    return kExitStopped;
  }
  return kExitOk;
}

int cmd_plant_server(const HardwareArgs& a) {
  std::vector<std::string> all = a.sets;
  if (a.port >= 0) all.push_back(fmt::format("hardware.udp.port={}", a.port));
  const Config cfg = load_config(a.config_path, all);
  Scenario sc = build_scenario(cfg);
  warn_simulation_only(cfg, "plant-server");
  PlantServerOptions po;
  po.port = cfg.hardware.udp.port;
  po.idle_timeout = a.idle;
  UdpPlantServer server(*sc.plant, cfg.plant.initial_q, cfg.plant.initial_dq,
                        cfg.simulation.sample_time, cfg.simulation.substeps, po);
  install_signal_handlers();
  RealtimeOptions rt;
  rt.priority = cfg.realtime.priority;
  rt.lock_memory = cfg.realtime.lock_memory;
  rt.cpu = cfg.realtime.cpu;
  for (const auto& w : apply_realtime_settings(rt)) fmt::print(stderr, "warning: {}\n", w);
  // The first line is the address (scripts and tests read it to learn the port).
  fmt::print(
      "plant-server: listening on 127.0.0.1:{} ({} twin, {:g} ms period, {} RK4 "
      "substeps; idle timeout {:g} s)\n",
      server.port(), to_string(cfg.plant.backend), cfg.simulation.sample_time * 1e3,
      cfg.simulation.substeps, a.idle);
  std::fflush(stdout);
  const PlantServerReport rep = server.serve(&g_stop);
  if (!a.quiet) {
    const auto& c = rep.counters;
    fmt::print(
        "plant-server: session ended ({}): client {}, {} commands, {} packets accepted, {} "
        "rejected (short {}, bad magic {}, wrong version {}, malformed {}, out of order {}), "
        "{} from other senders ignored\n",
        rep.end_reason, rep.client.empty() ? "none" : rep.client, rep.commands, c.accepted,
        c.rejected(), c.short_packets, c.bad_magic, c.wrong_version, c.malformed, c.out_of_order,
        rep.foreign);
  }
  if (rep.end_reason == "joint_mismatch") {  // bad input: the two sides model different arms
    throw UsageError(fmt::format(
        "plant-server: the client {} asked for an arm of {} joints, this configuration's arm has "
        "{}: run `cadapt run` with the same robot.* as the plant server",
        rep.client, rep.requested_joints, sc.plant->num_joints()));
  }
  if (rep.foreign > 0) {  // said even with --quiet: someone else tried to use the twin
    fmt::print(stderr,
               "plant-server: warning: {} datagram(s) from senders other than the "
               "session's client {} were ignored\n",
               rep.foreign, rep.client);
  }
  return kExitOk;
}
// A time option [s]: a finite number in (0, hi] (CLI::PositiveNumber lets nan through: it fails
// no comparison).
CLI::Validator time_in(double hi) {
  return CLI::Validator(
      [hi](const std::string& text) -> std::string {
        double v = 0.0;
        if (CLI::detail::lexical_cast(text, v) && v > 0.0 && v <= hi) return {};
        return hi == std::numeric_limits<double>::max()
                   ? fmt::format("expected a time > 0 s, found '{}'", text)
                   : fmt::format("expected a time in (0, {}] s, found '{}'", hi, text);
      },
      "TIME", "time_in");
}

}  // namespace

Subcommand add_run(CLI::App& app) {
  auto a = std::make_shared<HardwareArgs>();
  auto* run = app.add_subcommand(
      "run",
      "Run the paper's controller on hardware (udp or comedi) in the real-time loop with "
      "the safety supervisor; write log.csv, metrics.json, timing.json, config.yaml "
      "(docs/hardware.md)");
  run->add_option("config", a->config_path, "YAML configuration (default: built-in)")
      ->check(CLI::ExistingFile);
  run->add_option("--hardware", a->hardware, "Hardware interface: udp | comedi")
      ->check(CLI::IsMember({"udp", "comedi"}))
      ->capture_default_str();
  run->add_option("--port", a->port, "UDP port of the robot or plant-server (hardware.udp.port)")
      ->check(CLI::Range(0, 65535));
  run->add_option("--duration", a->duration, "Run time [s] (simulation.duration)")
      ->check(time_in(std::numeric_limits<double>::max()));  // the configuration bounds it
  run->add_option("--out,-o", a->out, "Output folder (default: a new out/<scenario>/<date-time>/)");
  run->add_option("--set,-s", a->sets, "Override one configuration key (repeatable)")
      ->allow_extra_args(false);
  run->add_flag("--force", a->force, "Replace the --out folder if it exists and is not empty");
  run->add_flag("--quiet,-q", a->quiet, "Print nothing but warnings and errors");
  return {run, [a] { return cmd_run(*a); }};
}

Subcommand add_plant_server(CLI::App& app) {
  auto a = std::make_shared<HardwareArgs>();
  auto* server =
      app.add_subcommand("plant-server",
                         "Serve the simulated twin over the UDP protocol on 127.0.0.1, one period "
                         "of physics per command (for cadapt run --hardware udp); applies "
                         "realtime.priority, lock_memory and cpu as run does");
  server->add_option("config", a->config_path, "YAML configuration (default: built-in)")
      ->check(CLI::ExistingFile);
  server->add_option("--port", a->port, "UDP port on 127.0.0.1; 0 picks a free one")
      ->check(CLI::Range(0, 65535));
  server->add_option("--idle", a->idle, "End when nothing arrives for this long [s], at most a day")
      ->check(time_in(PlantServerOptions::kMaxIdle))
      ->capture_default_str();
  server->add_option("--set,-s", a->sets, "Override one configuration key (repeatable)")
      ->allow_extra_args(false);
  server->add_flag("--quiet,-q", a->quiet, "Print only the listening address");
  return {server, [a] { return cmd_plant_server(*a); }};
}

}  // namespace cadapt::app
