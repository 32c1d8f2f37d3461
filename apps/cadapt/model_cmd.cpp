// `cadapt model --urdf FILE`: the chain of a URDF at one state (M, C, g, the standard and base
// parameters, the three regressors) as one JSON object, or a summary table with --summary.

#include "model_cmd.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cadapt/config/factory.hpp"
#include "cadapt/io/checked_write.hpp"
#include "cadapt/model/base_parameters.hpp"
#include "cadapt/model/urdf.hpp"
#include "cli.hpp"

namespace cadapt::app {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// "0.1,0.2" → n finite numbers; UsageError naming the option otherwise.
VectorXd parse_state(const std::string& text, const std::string& option, int n) {
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string item =
        text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    double x = 0.0;
    try {
      std::size_t used = 0;
      x = std::stod(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError(
          fmt::format("{} '{}': expected {} comma-separated numbers", option, text, n));
    }
    if (!std::isfinite(x)) {
      throw UsageError(
          fmt::format("{} '{}': expected finite numbers, found '{}'", option, text, item));
    }
    v.push_back(x);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (static_cast<int>(v.size()) != n) {
    throw UsageError(
        fmt::format("{} '{}': expected {} comma-separated numbers (one per joint), "
                    "found {}",
                    option, text, n, v.size()));
  }
  return Eigen::Map<VectorXd>(v.data(), n);
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
    } else {
      out += c;
    }
  }
  return out + "\"";
}
std::string json_strings(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json_string(v[i]);
  return s + "]";
}
std::string json_vec(const VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", v[i]);
  return s + "]";
}
std::string json_mat(const MatrixXd& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) s += (i ? ", " : "") + json_vec(m.row(i).transpose());
  return s + "]";
}

ChainModel load(const UrdfModelOptions& o) {
  UrdfOptions u;
  u.base_link = o.base_link;
  u.tip_link = o.tip_link;
  u.inertia_check = o.inertia_check == "strict" ? InertiaCheck::strict : InertiaCheck::repair;
  try {
    return load_urdf_file(o.urdf, u);
  } catch (const UrdfError& e) {
    throw UsageError(e.what());
  }
}

std::string state_json(const ChainModel& model, const BaseParameters& base, const VectorXd& q,
                       const VectorXd& dq, const VectorXd& v, const VectorXd& a) {
  ChainData d(model);
  const MatrixXd M = crba(model, d, q);
  const MatrixXd C = coriolis_matrix(model, d, q, dq);
  const VectorXd g = gravity(model, d, q);
  regressors(model, d, q, dq, v, a);
  const int n = model.num_joints();
  MatrixXd Yb_SL(n, base.rank), Yb_p(n, base.rank), Yb_h(n, base.rank);
  base.select(d.Y_SL, Yb_SL);
  base.select(d.Y_p, Yb_p);
  base.select(d.Y_h, Yb_h);
  std::string s = "{\n";
  s += fmt::format("  \"model\": {},\n  \"joints\": {},\n", json_string(model.spec().name),
                   json_strings(model.joint_names()));
  s += fmt::format("  \"q\": {},\n  \"dq\": {},\n  \"v\": {},\n  \"a\": {},\n", json_vec(q),
                   json_vec(dq), json_vec(v), json_vec(a));
  s += fmt::format("  \"M\": {},\n  \"C\": {},\n  \"g\": {},\n", json_mat(M), json_mat(C),
                   json_vec(g));
  s += fmt::format("  \"theta\": {},\n  \"parameter_names\": {},\n", json_vec(model.parameters()),
                   json_strings(model.parameter_names()));
  s += fmt::format("  \"Y_SL\": {},\n  \"Y_p\": {},\n  \"Y_h\": {},\n", json_mat(d.Y_SL),
                   json_mat(d.Y_p), json_mat(d.Y_h));
  s += fmt::format("  \"base\": {{\n    \"rank\": {},\n    \"theta\": {},\n    \"names\": {},\n",
                   base.rank, json_vec(base.beta(model.parameters())), json_strings(base.names));
  s += fmt::format("    \"Y_SL\": {},\n    \"Y_p\": {},\n    \"Y_h\": {}\n  }}\n}}\n",
                   json_mat(Yb_SL), json_mat(Yb_p), json_mat(Yb_h));
  return s;
}

std::string limit_text(bool has, double value) { return has ? fmt::format("{:g}", value) : "-"; }

// The defaults `robot.model: urdf` derives for this arm, each key's rule and numbers (what
// `cadapt config` writes above the key), with every other key at its default.
std::string derived_text(const UrdfModelOptions& o) {
  Config c;
  c.robot.model = Config::Robot::Model::kUrdf;
  c.robot.urdf = std::filesystem::absolute(o.urdf).string();
  c.robot.base_link = o.base_link;
  c.robot.tip_link = o.tip_link;
  c.robot.inertia_check = o.inertia_check == "strict" ? Config::Robot::InertiaCheck::kStrict
                                                      : Config::Robot::InertiaCheck::kRepair;
  std::string s = fmt::format(
      "\nderived defaults (robot.model: urdf with only this file; {:g} s at {:g} Hz; the rule "
      "and its numbers, as cadapt config writes them):\n",
      c.simulation.duration, 1.0 / c.simulation.sample_time);
  try {
    for (const auto& [key, note] : make_robot(c).derivations) {
      s += fmt::format("  {}: {}\n", key, note);
    }
  } catch (const std::exception& e) {
    s += fmt::format("  none: {}\n", e.what());
  }
  return s;
}

std::string summary_text(const UrdfModelOptions& o, const ChainModel& model,
                         const BaseParameters& base) {
  const ChainSpec& spec = model.spec();
  std::string s = fmt::format(
      "{} ({}): {} joint{} from {} to {}; gravity ({:g}, {:g}, {:g}) m/s^2 in the base frame\n",
      spec.name, o.urdf, model.num_joints(), model.num_joints() == 1 ? "" : "s", spec.base_link,
      spec.tip_link, spec.gravity.x(), spec.gravity.y(), spec.gravity.z());
  if (!spec.locked_joints.empty()) {
    s += "locked at 0 (off the chain): ";
    for (std::size_t i = 0; i < spec.locked_joints.size(); ++i) {
      s += (i ? ", " : "") + spec.locked_joints[i];
    }
    s += "\n";
  }
  for (const std::string& w : spec.warnings) s += "warning: " + w + "\n";
  s += fmt::format("\n{:>2}  {:<22} {:<10} {:<22} {:>9} {:>9} {:>9} {:>8}  {:<22} {:>9}\n", "#",
                   "joint", "type", "axis", "lower", "upper", "velocity", "effort", "body",
                   "mass[kg]");
  double total = 0.0;
  for (int i = 0; i < model.num_joints(); ++i) {
    const ChainJoint& j = model.joint(i);
    const ChainBody& b = model.body(i);
    static const char* const kType[] = {"revolute", "continuous", "prismatic"};
    const auto& l = j.limits;
    s += fmt::format("{:>2}  {:<22} {:<10} {:<22} {:>9} {:>9} {:>9} {:>8}  {:<22} {:>9.4f}\n",
                     i + 1, j.name, kType[static_cast<int>(j.type)],
                     fmt::format("({:.4g}, {:.4g}, {:.4g})", j.axis.x(), j.axis.y(), j.axis.z()),
                     limit_text(l.has_position, l.lower), limit_text(l.has_position, l.upper),
                     limit_text(l.has_velocity, l.velocity), limit_text(l.has_effort, l.effort),
                     b.link, b.inertia[0]);
    for (const std::string& merged : b.merged_links) s += fmt::format("{:>81}+ {}\n", "", merged);
    total += b.inertia[0];
  }
  s += fmt::format("{:>81}  {:>9.4f} total\n", "", total);
  s += fmt::format(
      "\nbase parameters: {} of {} standard (ordered m, mx, my, mz, Ixx, Ixy, Iyy, "
      "Ixz, Iyz, Izz per body, inertia about the body frame's origin; then the "
      "armatures)\n",
      base.rank, model.num_parameters());
  const VectorXd beta = base.beta(model.parameters());
  s += fmt::format("{:>3}  {:>13}  {}\n", "k", "value", "expression");
  for (int k = 0; k < base.rank; ++k) {
    s += fmt::format("{:>3}  {:>13.6g}  {}\n", k + 1, beta[k],
                     base.names[static_cast<std::size_t>(k)]);
  }
  s += derived_text(o);
  return s;
}

}  // namespace

void add_urdf_model_options(CLI::App& model, UrdfModelOptions& options) {
  model.add_option("--urdf", options.urdf,
                   "Serial arm from a URDF file instead of the 2-DOF twin (JSON adds joints, "
                   "parameter_names and base)");
  model.add_option("--base-link", options.base_link, "With --urdf: first link (default: the root)");
  model.add_option("--tip-link", options.tip_link,
                   "With --urdf: last link (default: follow the moving joints until they branch "
                   "or end)");
  model.add_flag("--summary", options.summary,
                 "With --urdf: print the joints, limits, masses and base parameters as a table "
                 "(no state needed)");
  model
      .add_option("--inertia-check", options.inertia_check,
                  "With --urdf: a link inertia slightly outside the physical set (triangle "
                  "inequality) is repaired with a warning (repair, the default) or refused "
                  "(strict), as robot.inertia_check")
      ->check(CLI::IsMember({"strict", "repair"}));
}

void reject_urdf_only_options(const UrdfModelOptions& o) {
  if (o.summary || !o.base_link.empty() || !o.tip_link.empty() || o.inertia_check != "repair") {
    const char* option = o.summary              ? "--summary"
                         : !o.base_link.empty() ? "--base-link"
                         : !o.tip_link.empty()  ? "--tip-link"
                                                : "--inertia-check";
    throw UsageError(std::string(option) + " needs --urdf FILE");
  }
}

int cmd_model_urdf(const UrdfModelOptions& o, const std::string& q_text, const std::string& dq_text,
                   const std::string& v_text, const std::string& a_text) {
  if (o.summary && !(q_text.empty() && dq_text.empty() && v_text.empty() && a_text.empty())) {
    throw UsageError("--summary prints the model, not a state: drop --q, --dq, --v and --a");
  }
  if (!o.summary && (q_text.empty() || dq_text.empty())) {
    throw UsageError(std::string(q_text.empty() ? "--q" : "--dq") +
                     " is required with --urdf (or --summary)");
  }
  const ChainModel model = load(o);
  const BaseParameters base = base_parameters(model);
  std::string out;
  if (o.summary) {
    out = summary_text(o, model, base);
  } else {
    const int n = model.num_joints();
    const VectorXd q = parse_state(q_text, "--q", n), dq = parse_state(dq_text, "--dq", n);
    const VectorXd v = v_text.empty() ? dq : parse_state(v_text, "--v", n);
    const VectorXd a = a_text.empty() ? VectorXd::Zero(n) : parse_state(a_text, "--a", n);
    out = state_json(model, base, q, dq, v, a);
    for (const std::string& w : model.spec().warnings) fmt::print(stderr, "warning: {}\n", w);
  }
  if (std::fwrite(out.data(), 1, out.size(), stdout) != out.size() || std::fflush(stdout) != 0) {
    throw std::runtime_error("cannot write to standard output");
  }
  return 0;
}

}  // namespace cadapt::app
