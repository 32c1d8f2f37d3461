// The subcommands that print and write nothing else: `cadapt model` (the model at one state as
// JSON), `cadapt config` (the resolved configuration, or its keys), `cadapt bench` (timings).

#include <fmt/format.h>

#include <cmath>
#include <memory>

#include "cadapt/config/benchmark.hpp"
#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cli.hpp"
#include "model_cmd.hpp"

namespace cadapt::app {
namespace {

// "0.1,0.2" -> vector; UsageError naming the option otherwise.
Vec parse_list(const std::string& text, const std::string& option, Eigen::Index n) {
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string item =
        text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError(
          fmt::format("{} '{}': expected {} comma-separated numbers", option, text, n));
    }
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (static_cast<Eigen::Index>(v.size()) != n) {
    throw UsageError(fmt::format("{} '{}': expected {} comma-separated numbers, found {}", option,
                                 text, n, v.size()));
  }
  return Eigen::Map<Vec>(v.data(), n);
}

std::string json_vec(const Vec& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", v[i]);
  return s + "]";
}
std::string json_mat(const Mat& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += (i ? ", " : "") + json_vec(m.row(i).transpose());
  }
  return s + "]";
}

struct ModelArgs {
  std::string config_path, q, dq, v, a;
  std::vector<std::string> sets;
  UrdfModelOptions urdf;  // --urdf and its options (model_cmd.hpp)
};

int cmd_model(const ModelArgs& args) {
  if (!args.urdf.urdf.empty()) {
    if (!args.config_path.empty() || !args.sets.empty()) {
      throw UsageError("--urdf: a configuration file or --set does not apply");
    }
    return cmd_model_urdf(args.urdf, args.q, args.dq, args.v, args.a);
  }
  reject_urdf_only_options(args.urdf);
  if (args.q.empty() || args.dq.empty()) {
    throw UsageError(std::string(args.q.empty() ? "--q" : "--dq") + " is required");
  }
  const Config cfg = load_config(args.config_path, args.sets);
  const Scenario sc = build_scenario(cfg);
  const RobotModel& model = *sc.model;
  const auto n = model.num_joints();
  const auto p = model.num_parameters();
  const Vec q = parse_list(args.q, "--q", n);
  const Vec dq = parse_list(args.dq, "--dq", n);
  const Vec v = args.v.empty() ? dq : parse_list(args.v, "--v", n);
  const Vec a = args.a.empty() ? Vec::Zero(n) : parse_list(args.a, "--a", n);
  Mat M(n, n), C(n, n), Yp(n, p), Yh(n, p), Y(n, p);
  Vec g(n);
  const auto data = model.make_data();
  model.mass_matrix(*data, q, M);
  model.coriolis_matrix(*data, q, dq, C);
  model.gravity(*data, q, g);
  model.momentum_regressor(*data, q, dq, Yp);
  model.remainder_regressor(*data, q, dq, Yh);
  model.regressor(*data, q, dq, v, a, Y);
  fmt::print("{{\n  \"model\": \"{}\",\n  \"q\": {},\n  \"dq\": {},\n  \"v\": {},\n  \"a\": {},\n",
             model.name(), json_vec(q), json_vec(dq), json_vec(v), json_vec(a));
  fmt::print("  \"M\": {},\n  \"C\": {},\n  \"g\": {},\n  \"theta\": {},\n", json_mat(M),
             json_mat(C), json_vec(g), json_vec(model.parameters()));
  fmt::print("  \"Y_p\": {},\n  \"Y_h\": {},\n  \"Y_SL\": {}\n}}\n", json_mat(Yp), json_mat(Yh),
             json_mat(Y));
  return kExitOk;
}

struct ConfigArgs {
  std::string config_path;
  std::vector<std::string> sets;
  bool keys = false;
};

int cmd_config(const ConfigArgs& args) {
  if (args.keys) {
    fmt::print("| key | type | unit | description |\n|---|---|---|---|\n");
    for (const auto& k : config_keys()) {
      const std::string doc = k.choices.empty() ? k.doc : k.doc + " One of: " + k.choices + ".";
      fmt::print("| `{}` | {} | {} | {} |\n", k.path, k.type, k.unit, doc);
    }
    return kExitOk;
  }
  const Config c = load_config(args.config_path, args.sets);
  fmt::print("{}", to_yaml(c, derivations(c)));
  return kExitOk;
}

struct BenchArgs {
  std::string config_path;
  std::vector<std::string> sets;
  bool json = false, quick = false;
};

int cmd_bench(const BenchArgs& args) {
  BenchmarkOptions o;
  o.config = load_config(args.config_path, args.sets);
  o.quick = args.quick;
  const BenchmarkResult r = run_benchmark(o);
  if (args.json) {
    fmt::print("{}", to_json(r));
    return kExitOk;
  }
  fmt::print("cadapt bench: {}, T_s = {:g} ms, {} RK4 substeps (medians)\n", r.controller,
             r.sample_time_s * 1e3, o.config.simulation.substeps);
  fmt::print("  control_step_ns      {:10.1f}   ({} batches, {} steps; {:.3g} % of the period)\n",
             r.control_step_ns, r.repetitions, r.control_steps, 100.0 * r.control_period_share);
  if (std::isfinite(r.gradient_control_step_ns)) {
    fmt::print(
        "  gradient_control_step_ns {:6.1f}   (the gradient law on the same states, same run)\n",
        r.gradient_control_step_ns);
  }
  fmt::print("  plant_substep_ns     {:10.1f}   ({} batches, {} substeps)\n", r.plant_substep_ns,
             r.repetitions, r.plant_substeps);
  fmt::print(
      "  sim_realtime_factor  {:10.0f}   ({:g} s simulated in {:.1f} ms, log.csv {}, {} runs)\n",
      r.sim_realtime_factor, r.sim_duration_s, r.sim_wall_s * 1e3, r.log_to_csv ? "on" : "off",
      r.sim_runs);
  fmt::print("  control_period_share {:10.3g}\n", r.control_period_share);
  return kExitOk;
}

}  // namespace

Subcommand add_model(CLI::App& app) {
  auto a = std::make_shared<ModelArgs>();
  auto* mdl = app.add_subcommand(
      "model",
      "Print M, C, g, theta, Y_p, Y_h and Y_SL at one state as JSON (to check the "
      "model against another engine)");
  mdl->add_option("config", a->config_path, "YAML configuration (default: built-in)")
      ->check(CLI::ExistingFile);
  mdl->add_option("--q", a->q,
                  "Joint positions, comma-separated [rad] (required but with --summary)");
  mdl->add_option("--dq", a->dq,
                  "Joint velocities, comma-separated [rad/s] (required but with --summary)");
  mdl->add_option("--v", a->v, "Velocity argument v of Y_SL (default: dq) [rad/s]");
  mdl->add_option("--a", a->a, "Acceleration argument a of Y_SL (default: 0) [rad/s^2]");
  mdl->add_option("--set,-s", a->sets, "Override one configuration key (repeatable)")
      ->allow_extra_args(false);
  add_urdf_model_options(*mdl, a->urdf);
  return {mdl, [a] { return cmd_model(*a); }};
}

Subcommand add_config(CLI::App& app) {
  auto a = std::make_shared<ConfigArgs>();
  auto* cfg =
      app.add_subcommand("config",
                         "Print the resolved configuration as YAML (the defaults, a file, --set "
                         "overrides), or the list of keys");
  cfg->add_option("config", a->config_path, "YAML configuration (default: built-in)")
      ->check(CLI::ExistingFile);
  cfg->add_option("--set,-s", a->sets, "Override one configuration key (repeatable)")
      ->allow_extra_args(false);
  cfg->add_flag("--keys", a->keys, "Print every key with its type, unit and meaning (Markdown)");
  return {cfg, [a] { return cmd_config(*a); }};
}

Subcommand add_bench(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  auto* bench = app.add_subcommand(
      "bench",
      "Time the control step, one RK4 plant substep and the whole simulation with "
      "log.csv (medians of repeated batches)");
  bench->add_option("config", a->config_path, "YAML configuration (default: built-in)")
      ->check(CLI::ExistingFile);
  bench->add_option("--set,-s", a->sets, "Override one configuration key (repeatable)");
  bench->add_flag("--json", a->json, "Print the figures as JSON");
  bench->add_flag("--quick", a->quick, "Fewer repetitions and a 10 s simulation (a smoke run)");
  return {bench, [a] { return cmd_bench(*a); }};
}

}  // namespace cadapt::app
