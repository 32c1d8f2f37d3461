#include "cadapt/config.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace cadapt {
namespace {

// ---------------------------------------------------------------------------------------------
// The one list of keys. Every visitor below (key lister, YAML reader, YAML writer) walks it.
// ---------------------------------------------------------------------------------------------
template <class V>
void visit_config(Config& c, V& v) {
  v.field("scenario.name", c.scenario.name, "", "Scenario name; the default output folder is out/<name>/<date-time>/.");

  v.field("simulation.duration", c.simulation.duration, "s", "Simulated time.");
  v.field("simulation.sample_time", c.simulation.sample_time, "s", "Control period T_s (the paper: 1 ms).");
  v.field("simulation.substeps", c.simulation.substeps, "", "RK4 plant steps per control period (10 = 10 kHz physics).");

  v.field("simulation.pe_window", c.simulation.pe_window, "s", "Sliding window of the persistent-excitation report: smallest eigenvalue of the integral of W^T W over it (log column and metric pe_min_eig).");

  v.choice("robot.model", c.robot.model, {"two_link"}, "Robot model of the plant and the controller.");
  v.field("robot.l1", c.robot.l1, "m", "Length of link 1 (the only geometry the controller knows).");
  v.field("robot.l2", c.robot.l2, "m", "Length of link 2 (drawing only).");
  v.field("robot.lc1", c.robot.lc1, "m", "Joint 1 to the centre of mass of link 1.");
  v.field("robot.lc2", c.robot.lc2, "m", "Joint 2 to the centre of mass of link 2.");
  v.field("robot.m1", c.robot.m1, "kg", "Mass of link 1.");
  v.field("robot.m2", c.robot.m2, "kg", "Mass of link 2.");
  v.field("robot.I1", c.robot.I1, "kg m^2", "Inertia of link 1 about its centre of mass.");
  v.field("robot.I2", c.robot.I2, "kg m^2", "Inertia of link 2 about its centre of mass.");
  v.field("robot.gravity", c.robot.gravity, "m/s^2", "Gravitational acceleration.");
  v.field("robot.torque_limits", c.robot.torque_limits, "N m", "Actuator limits per joint; the controller saturates to them and the plant clips to them.");

  v.choice("plant.backend", c.plant.backend, {"analytic"}, "Physics of the simulated plant.");
  v.field("plant.initial_q", c.plant.initial_q, "rad", "Initial joint positions q(0).");
  v.field("plant.initial_dq", c.plant.initial_dq, "rad/s", "Initial joint velocities dq(0).");
  v.field("plant.payload.mass", c.plant.payload.mass, "kg", "Payload change: mass added to link 2 at plant.payload.at (the plant's m2 becomes m2 + mass; the controller is not told). 0 = none.");
  v.field("plant.payload.at", c.plant.payload.at, "s", "Time of the payload change.");
  v.choice("plant.friction.model", c.plant.friction.model, {"none", "paper", "stribeck", "lugre"}, "Friction truth model of the plant (SPEC 8).");
  v.field("plant.friction.coulomb_pos", c.plant.friction.coulomb_pos, "N m", "Coulomb level F_C+ for positive velocity.");
  v.field("plant.friction.coulomb_neg", c.plant.friction.coulomb_neg, "N m", "Coulomb level F_C- for negative velocity.");
  v.field("plant.friction.viscous", c.plant.friction.viscous, "N m s/rad", "Viscous coefficient F_v.");
  v.field("plant.friction.tanh_slope", c.plant.friction.tanh_slope, "s/rad", "Slope k_p of tanh(k_p dq) in the truth model.");
  v.field("plant.friction.static_level", c.plant.friction.static_level, "N m", "stribeck, lugre: static (breakaway) level F_S.");
  v.field("plant.friction.stribeck_velocity", c.plant.friction.stribeck_velocity, "rad/s", "stribeck, lugre: Stribeck velocity v_s.");
  v.field("plant.friction.stribeck_exponent", c.plant.friction.stribeck_exponent, "", "stribeck: exponent delta of exp(-|dq/v_s|^delta) (lugre uses 2).");
  v.field("plant.friction.lugre_sigma0", c.plant.friction.lugre_sigma0, "N m/rad", "lugre: bristle stiffness sigma0 (viscous is sigma2).");
  v.field("plant.friction.lugre_sigma1", c.plant.friction.lugre_sigma1, "N m s/rad", "lugre: bristle damping sigma1.");
  v.choice("plant.friction.variation.type", c.plant.friction.variation.type, {"none", "drift", "step"}, "Time variation of all friction coefficients.");
  v.field("plant.friction.variation.rate", c.plant.friction.variation.rate, "1/s", "drift: coefficients scale by 1 + rate t.");
  v.field("plant.friction.variation.at", c.plant.friction.variation.at, "s", "step: time of the step.");
  v.field("plant.friction.variation.factor", c.plant.friction.variation.factor, "", "step: scale of the coefficients after the step.");

  v.field("sensors.quantize", c.sensors.quantize, "", "Quantize joint positions to the encoder resolution.");
  v.field("sensors.encoder_counts", c.sensors.encoder_counts, "counts/rev", "Encoder resolution per joint.");
  v.choice("sensors.velocity", c.sensors.velocity, {"filtered", "ideal"}, "filtered: backward difference + first-order low-pass; ideal: true velocity.");
  v.field("sensors.velocity_cutoff", c.sensors.velocity_cutoff, "Hz", "Cut-off of the velocity low-pass.");

  v.choice("controller.type", c.controller.type, {"composite_friction", "composite", "slotine_li", "pd_gravity", "computed_torque", "composite_friction_lumped"}, "composite_friction: the paper's scheme; composite: without friction estimation; slotine_li: kappa = 0, no friction estimation; pd_gravity, computed_torque, composite_friction_lumped: baselines (docs/baselines.md).");
  v.choice("controller.update", c.controller.update, {"implicit", "euler"}, "Discretization of the composite update law (docs/theory.md).");
  v.choice("controller.regressor", c.controller.regressor, {"slotine_li", "paper"}, "slotine_li: Y(q, dq, dq_r, ddq_r); paper: the literal Y(q, dq_r, ddq_r).");
  v.choice("controller.friction_filter_argument", c.controller.friction_filter_argument, {"measured", "reference"}, "Velocity fed to the friction swapping filters W_C, W_v.");
  v.field("controller.tanh_slope", c.controller.tanh_slope, "s/rad", "Slope k of the controller's tanh(k x) regressor.");
  v.field("controller.composite_friction_terms", c.controller.composite_friction_terms, "", "composite_friction: add the composite terms -Gamma2 W_C^T kappa e, -Gamma3 W_v^T kappa e to the friction estimators (SPEC 5 option).");
  v.field("controller.model_error", c.controller.model_error, "", "computed_torque: relative error of its model (masses, inertias and friction scaled by 1 + model_error; 0 = the true model).");
  v.field("controller.gains.Lambda", c.controller.gains.Lambda, "1/s", "Sliding-surface slope (n x n SPD; a list is a diagonal).");
  v.field("controller.gains.K_D", c.controller.gains.K_D, "N m s/rad", "Damping on s (n x n SPD).");
  v.field("controller.gains.lambda_f", c.controller.gains.lambda_f, "rad/s", "Bandwidth of the swapping filter lambda_f/(s + lambda_f).");
  v.field("controller.gains.Gamma1", c.controller.gains.Gamma1, "", "Adaptation gain of theta (p x p SPD).");
  v.field("controller.gains.kappa", c.controller.gains.kappa, "", "Weight of the prediction error in the composite law (n x n SPD).");
  v.field("controller.gains.Gamma2", c.controller.gains.Gamma2, "", "Adaptation gain of the Coulomb estimates (n x n SPD).");
  v.field("controller.gains.Gamma3", c.controller.gains.Gamma3, "", "Adaptation gain of the viscous estimates (n x n SPD).");
  v.field("controller.gains.Kp", c.controller.gains.Kp, "N m/rad", "pd_gravity: position gain K_p (n x n SPD).");
  v.field("controller.gains.Kv", c.controller.gains.Kv, "N m s/rad", "pd_gravity: velocity gain K_v (n x n SPD).");
  v.field("controller.gains.Lambda_ct", c.controller.gains.Lambda_ct, "1/s", "computed_torque: error dynamics poles, nu = ddq_d - 2 Lambda_ct de - Lambda_ct^2 e (n x n SPD).");
  v.field("controller.initial.theta", c.controller.initial.theta, "", "Initial estimate of theta (p).");
  v.field("controller.initial.fc", c.controller.initial.fc, "N m", "Initial Coulomb estimates (n).");
  v.field("controller.initial.fv", c.controller.initial.fv, "N m s/rad", "Initial viscous estimates (n).");

  v.choice("trajectory.type", c.trajectory.type, {"smooth_multisine", "sine"}, "Desired trajectory; smooth_multisine is the paper's (51); sine: the same smooth start with c_i sin(w t) alone (not persistently exciting).");
  v.field("trajectory.b", c.trajectory.b, "rad", "Offset b_i reached after the smooth start.");
  v.field("trajectory.c", c.trajectory.c, "rad", "Amplitude c_i of sin(w t) + cos(3 w t) + sin(5 w t).");
  v.field("trajectory.d", c.trajectory.d, "1/s^3", "Smooth-start rate d_i of 1 - exp(-d t^3).");
  v.field("trajectory.omega", c.trajectory.omega, "rad/s", "Base frequency w_i.");

  v.field("log.decimation", c.log.decimation, "", "Keep every N-th control period in log.csv (metrics use every period).");
}

// --- helpers ---------------------------------------------------------------------------------

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::stringstream ss(path);
  std::string seg;
  while (std::getline(ss, seg, '.')) out.push_back(seg);
  return out;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing (null)";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return fmt::format("a list of {} item(s)", n.size());
  return "a mapping";
}

std::string where(const std::string& origin, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return origin;
  return fmt::format("{}:{}:{}", origin, m.line + 1, m.column + 1);
}

// --- visitors --------------------------------------------------------------------------------

struct KeyLister {
  std::vector<ConfigKey> keys;
  void add(const std::string& p, const char* type, std::string choices, const char* unit,
           const char* doc) {
    keys.push_back({p, type, std::move(choices), unit, doc});
  }
  void field(const std::string& p, double&, const char* unit, const char* doc) {
    add(p, "number", "", unit, doc);
  }
  void field(const std::string& p, int&, const char* unit, const char* doc) {
    add(p, "integer", "", unit, doc);
  }
  void field(const std::string& p, bool&, const char* unit, const char* doc) {
    add(p, "boolean", "", unit, doc);
  }
  void field(const std::string& p, std::string&, const char* unit, const char* doc) {
    add(p, "string", "", unit, doc);
  }
  void field(const std::string& p, Vec&, const char* unit, const char* doc) {
    add(p, "vector", "", unit, doc);
  }
  void field(const std::string& p, Mat&, const char* unit, const char* doc) {
    add(p, "matrix", "", unit, doc);
  }
  void choice(const std::string& p, std::string&, std::initializer_list<const char*> allowed,
              const char* doc) {
    std::string ch;
    for (const char* a : allowed) ch += (ch.empty() ? "" : " | ") + std::string(a);
    add(p, "string", ch, "", doc);
  }
};

// Reads values from a YAML tree, then from `--set` overrides (which win).
struct Reader {
  YAML::Node root;
  std::string origin;
  std::map<std::string, std::pair<YAML::Node, std::string>> overrides;  // path -> (value, origin)

  // The node for a path, or an undefined node. Recursion avoids yaml-cpp's Node assignment trap.
  static YAML::Node lookup(const YAML::Node& node, const std::vector<std::string>& segs,
                           std::size_t i) {
    if (i == segs.size()) return node;
    if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node child = node[segs[i]];
    if (!child.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    return lookup(child, segs, i + 1);
  }

  bool find(const std::string& path, YAML::Node& out, std::string& from) const {
    if (auto it = overrides.find(path); it != overrides.end()) {
      out = it->second.first;
      from = it->second.second;
      return true;
    }
    if (!root.IsDefined() || root.IsNull()) return false;
    const YAML::Node n = lookup(root, split_path(path), 0);
    if (!n.IsDefined()) return false;
    out = n;
    from = where(origin, n);
    return true;
  }

  [[noreturn]] static void fail(const std::string& from, const std::string& path,
                                const std::string& expected, const YAML::Node& n) {
    // "file:line:col: key: ..." for a file, "--set key: ..." for an override.
    const std::string source = from == "--set" ? "--set " + path : from + ": " + path;
    throw ConfigError(path, fmt::format("{}: expected {}, found {}", source, expected, describe(n)));
  }

  static double number(const YAML::Node& n, const std::string& from, const std::string& path,
                       const std::string& expected) {
    if (!n.IsScalar()) fail(from, path, expected, n);
    double v = 0.0;
    if (!YAML::convert<double>::decode(n, v)) fail(from, path, expected, n);
    if (!std::isfinite(v)) fail(from, path, "a finite number", n);
    return v;
  }

  void field(const std::string& p, double& x, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (find(p, n, from)) x = number(n, from, p, "a number");
  }
  void field(const std::string& p, int& x, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (!find(p, n, from)) return;
    const double v = number(n, from, p, "an integer");
    if (v != std::floor(v) || std::abs(v) > 1e9) fail(from, p, "an integer", n);
    x = static_cast<int>(v);
  }
  void field(const std::string& p, bool& x, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (!find(p, n, from)) return;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, x)) fail(from, p, "true or false", n);
  }
  void field(const std::string& p, std::string& x, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (!find(p, n, from)) return;
    if (!n.IsScalar()) fail(from, p, "a string", n);
    x = n.Scalar();
  }
  void field(const std::string& p, Vec& x, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (!find(p, n, from)) return;
    if (!n.IsSequence()) fail(from, p, "a list of numbers, e.g. [1.0, 2.0]", n);
    Vec v(static_cast<Eigen::Index>(n.size()));
    for (std::size_t i = 0; i < n.size(); ++i) {
      v[static_cast<Eigen::Index>(i)] =
          number(n[i], from, fmt::format("{}[{}]", p, i), "a number");
    }
    x = v;
  }
  void field(const std::string& p, Mat& x, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (!find(p, n, from)) return;
    const char* expected = "a list of numbers (the diagonal) or a list of rows, e.g. [[1, 0], [0, 1]]";
    if (!n.IsSequence() || n.size() == 0) fail(from, p, expected, n);
    const auto rows = static_cast<Eigen::Index>(n.size());
    if (n[0].IsSequence()) {
      const auto cols = static_cast<Eigen::Index>(n[0].size());
      Mat m(rows, cols);
      for (Eigen::Index i = 0; i < rows; ++i) {
        const YAML::Node row = n[static_cast<std::size_t>(i)];
        if (!row.IsSequence() || static_cast<Eigen::Index>(row.size()) != cols) {
          fail(from, fmt::format("{}[{}]", p, i), fmt::format("a row of {} numbers", cols), row);
        }
        for (Eigen::Index j = 0; j < cols; ++j) {
          m(i, j) = number(row[static_cast<std::size_t>(j)], from,
                           fmt::format("{}[{}][{}]", p, i, j), "a number");
        }
      }
      x = m;
    } else {
      Vec d(rows);
      for (Eigen::Index i = 0; i < rows; ++i) {
        d[i] = number(n[static_cast<std::size_t>(i)], from, fmt::format("{}[{}]", p, i),
                      "a number");
      }
      x = d.asDiagonal();
    }
  }
  void choice(const std::string& p, std::string& x, std::initializer_list<const char*> allowed,
              const char*) {
    YAML::Node n;
    std::string from;
    if (!find(p, n, from)) return;
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : " | ") + std::string(a);
    if (!n.IsScalar()) fail(from, p, "one of " + list, n);
    const std::string v = n.Scalar();
    if (std::find_if(allowed.begin(), allowed.end(), [&](const char* a) { return v == a; }) ==
        allowed.end()) {
      fail(from, p, "one of " + list, n);
    }
    x = v;
  }
};

// Writes YAML with one comment per key, sections nested by the dotted paths.
struct Writer {
  std::ostringstream out;
  std::vector<std::string> open;  // currently open section path segments

  static std::string num(double v) { return fmt::format("{}", v); }
  static std::string vec(const Vec& v) {
    std::string s = "[";
    for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
    return s + "]";
  }
  static std::string mat(const Mat& m) {
    if (m.rows() == m.cols() && m.isDiagonal(0.0)) return vec(m.diagonal());
    std::string s = "[";
    for (Eigen::Index i = 0; i < m.rows(); ++i) s += (i ? ", " : "") + vec(m.row(i).transpose());
    return s + "]";
  }
  static std::string str(const std::string& v) {
    YAML::Emitter e;
    e << v;
    return e.c_str();
  }

  void emit(const std::string& path, const std::string& value, const std::string& unit,
            const std::string& doc) {
    const auto segs = split_path(path);
    // Close sections that differ, open new ones.
    std::size_t common = 0;
    while (common < open.size() && common + 1 < segs.size() && open[common] == segs[common]) {
      ++common;
    }
    open.resize(common);
    if (common == 0 && out.tellp() > 0) out << "\n";
    for (std::size_t i = common; i + 1 < segs.size(); ++i) {
      out << std::string(2 * i, ' ') << segs[i] << ":\n";
      open.push_back(segs[i]);
    }
    out << std::string(2 * (segs.size() - 1), ' ') << segs.back() << ": " << value;
    out << "  # " << doc;
    if (!unit.empty()) out << " [" << unit << "]";
    out << "\n";
  }
  void field(const std::string& p, double& x, const char* u, const char* d) { emit(p, num(x), u, d); }
  void field(const std::string& p, int& x, const char* u, const char* d) {
    emit(p, std::to_string(x), u, d);
  }
  void field(const std::string& p, bool& x, const char* u, const char* d) {
    emit(p, x ? "true" : "false", u, d);
  }
  void field(const std::string& p, std::string& x, const char* u, const char* d) {
    emit(p, str(x), u, d);
  }
  void field(const std::string& p, Vec& x, const char* u, const char* d) { emit(p, vec(x), u, d); }
  void field(const std::string& p, Mat& x, const char* u, const char* d) { emit(p, mat(x), u, d); }
  void choice(const std::string& p, std::string& x, std::initializer_list<const char*> allowed,
              const char* d) {
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : " | ") + std::string(a);
    emit(p, str(x), "", std::string(d) + " (" + list + ")");
  }
};

std::string suggest(const std::string& key, const std::vector<ConfigKey>& keys) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& k : keys) {
    const std::size_t d = edit_distance(key, k.path);
    if (d < best_d) {
      best_d = d;
      best = k.path;
    }
  }
  return best;
}

// Rejects any key in the tree that the configuration does not have.
void check_unknown(const YAML::Node& node, const std::string& prefix,
                   const std::set<std::string>& leaves, const std::set<std::string>& sections,
                   const std::vector<ConfigKey>& keys, const std::string& origin) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar()) {
      throw ConfigError(prefix, fmt::format("{}: expected a key name, found {}",
                                            where(origin, it->first), describe(it->first)));
    }
    const std::string name = it->first.Scalar();
    const std::string path = prefix.empty() ? name : prefix + "." + name;
    if (name.find('.') != std::string::npos) {
      // A dotted name in a file would otherwise be silently ignored by the nested reader.
      throw ConfigError(path, fmt::format("{}: {}: dotted key names are for --set; in a file, "
                                          "nest the sections ({}:\n  {}: ...)",
                                          where(origin, it->first), path,
                                          name.substr(0, name.find('.')),
                                          name.substr(name.find('.') + 1)));
    }
    if (leaves.count(path)) continue;
    if (sections.count(path)) {
      if (it->second.IsNull()) continue;  // a section whose keys are all commented out
      if (!it->second.IsMap()) {
        throw ConfigError(path, fmt::format("{}: {}: expected a mapping of keys, found {}",
                                            where(origin, it->second), path,
                                            describe(it->second)));
      }
      check_unknown(it->second, path, leaves, sections, keys, origin);
      continue;
    }
    throw ConfigError(path, fmt::format("{}: {}: unknown key (did you mean '{}'?)",
                                        where(origin, it->first), path, suggest(path, keys)));
  }
}

Config read(const YAML::Node& root, const std::vector<std::string>& overrides,
            const std::string& origin) {
  const auto keys = config_keys();
  std::set<std::string> leaves, sections;
  for (const auto& k : keys) {
    leaves.insert(k.path);
    const auto segs = split_path(k.path);
    std::string s;
    for (std::size_t i = 0; i + 1 < segs.size(); ++i) {
      s += (i ? "." : "") + segs[i];
      sections.insert(s);
    }
  }
  if (root.IsDefined() && !root.IsNull()) {
    if (!root.IsMap()) {
      throw ConfigError("", fmt::format("{}: expected a mapping of configuration keys, found {}",
                                        where(origin, root), describe(root)));
    }
    check_unknown(root, "", leaves, sections, keys, origin);
  }
  Reader reader;
  reader.root = root;
  reader.origin = origin;
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ConfigError("", fmt::format("--set '{}': expected key=value, e.g. "
                                        "simulation.duration=10",
                                        o));
    }
    const std::string key = o.substr(0, eq);
    const std::string value = o.substr(eq + 1);
    if (!leaves.count(key)) {
      throw ConfigError(key, fmt::format("--set {}: unknown key (did you mean '{}'?)", key,
                                         suggest(key, keys)));
    }
    YAML::Node v;
    try {
      v = YAML::Load(value);
    } catch (const YAML::Exception& e) {
      throw ConfigError(key, fmt::format("--set {}: value '{}' is not valid YAML ({})", key,
                                         value, e.msg));
    }
    reader.overrides[key] = {v, "--set"};
  }
  Config c;
  visit_config(c, reader);
  validate(c);
  return c;
}

}  // namespace

std::vector<ConfigKey> config_keys() {
  Config c;
  KeyLister lister;
  visit_config(c, lister);
  return lister.keys;
}

Config parse_config(const std::string& yaml_text, const std::vector<std::string>& overrides,
                    const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError("", fmt::format("{}:{}:{}: malformed YAML: {}", origin, e.mark.line + 1,
                                      e.mark.column + 1, e.msg));
  }
  return read(root, overrides, origin);
}

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty()) return read(YAML::Node(), overrides, "<defaults>");
  if (std::filesystem::is_directory(path)) {
    throw ConfigError("", fmt::format("{}: is a folder, not a configuration file", path));
  }
  std::ifstream in(path);
  if (!in) {
    throw ConfigError("", fmt::format("{}: cannot open the configuration file", path));
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str(), overrides, path);
}

std::string to_yaml(const Config& config) {
  Config c = config;
  Writer w;
  w.out << "# cadapt configuration (every key; see docs/configuration.md)\n";
  visit_config(c, w);
  return w.out.str();
}

// --- validation ------------------------------------------------------------------------------

namespace {
void positive(double v, const std::string& key) {
  if (!(v > 0.0)) throw ConfigError(key, fmt::format("{}: expected a number > 0, found {}", key, v));
}
void size_is(const Vec& v, Eigen::Index n, const std::string& key) {
  if (v.size() != n) {
    throw ConfigError(key, fmt::format("{}: expected {} values (one per {}), found {}", key, n,
                                       n == 4 ? "parameter" : "joint", v.size()));
  }
}
void all_positive(const Vec& v, const std::string& key) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!(v[i] > 0.0)) {
      throw ConfigError(key, fmt::format("{}[{}]: expected a number > 0, found {}", key, i, v[i]));
    }
  }
}
void all_nonnegative(const Vec& v, const std::string& key) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!(v[i] >= 0.0)) {
      throw ConfigError(key, fmt::format("{}[{}]: expected a number >= 0, found {}", key, i, v[i]));
    }
  }
}
void spd(const Mat& m, Eigen::Index n, const std::string& key) {
  if (m.rows() != n || m.cols() != n) {
    throw ConfigError(key, fmt::format("{}: expected a {}x{} matrix (or {} diagonal values), "
                                       "found {}x{}",
                                       key, n, n, n, m.rows(), m.cols()));
  }
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    throw ConfigError(key, fmt::format("{}: expected a symmetric matrix", key));
  }
  Eigen::LLT<Mat> llt(m);
  if (llt.info() != Eigen::Success) {
    throw ConfigError(key, fmt::format("{}: expected a positive definite matrix", key));
  }
}
}  // namespace

void validate(const Config& c) {
  constexpr Eigen::Index n = 2, p = 4;  // the two-link arm is the only robot model so far
  positive(c.simulation.duration, "simulation.duration");
  positive(c.simulation.sample_time, "simulation.sample_time");
  positive(c.simulation.pe_window, "simulation.pe_window");
  if (c.simulation.substeps < 1) {
    throw ConfigError("simulation.substeps", fmt::format("simulation.substeps: expected an integer "
                                                         ">= 1, found {}",
                                                         c.simulation.substeps));
  }
  if (c.simulation.sample_time > c.simulation.duration) {
    throw ConfigError("simulation.sample_time",
                      fmt::format("simulation.sample_time: expected at most simulation.duration "
                                  "({} s), found {} s",
                                  c.simulation.duration, c.simulation.sample_time));
  }
  for (const auto& [v, key] : {std::pair{c.robot.l1, "robot.l1"}, {c.robot.l2, "robot.l2"},
                               {c.robot.m1, "robot.m1"}, {c.robot.m2, "robot.m2"},
                               {c.robot.I1, "robot.I1"}, {c.robot.I2, "robot.I2"}}) {
    positive(v, key);
  }
  for (const auto& [v, key] : {std::pair{c.robot.lc1, "robot.lc1"}, {c.robot.lc2, "robot.lc2"},
                               {c.robot.gravity, "robot.gravity"}}) {
    if (!(v >= 0.0)) throw ConfigError(key, fmt::format("{}: expected a number >= 0, found {}", key, v));
  }
  size_is(c.robot.torque_limits, n, "robot.torque_limits");
  all_positive(c.robot.torque_limits, "robot.torque_limits");
  size_is(c.plant.initial_q, n, "plant.initial_q");
  size_is(c.plant.initial_dq, n, "plant.initial_dq");
  if (!(c.plant.payload.mass >= 0.0) || !(c.robot.m2 + c.plant.payload.mass > 0.0)) {
    throw ConfigError("plant.payload.mass",
                      fmt::format("plant.payload.mass: expected a number >= 0, found {}",
                                  c.plant.payload.mass));
  }
  if (!std::isfinite(c.plant.payload.at)) {
    throw ConfigError("plant.payload.at", "plant.payload.at: expected a finite number");
  }
  const auto& f = c.plant.friction;
  size_is(f.coulomb_pos, n, "plant.friction.coulomb_pos");
  size_is(f.coulomb_neg, n, "plant.friction.coulomb_neg");
  size_is(f.viscous, n, "plant.friction.viscous");
  all_nonnegative(f.coulomb_pos, "plant.friction.coulomb_pos");
  all_nonnegative(f.coulomb_neg, "plant.friction.coulomb_neg");
  all_nonnegative(f.viscous, "plant.friction.viscous");
  positive(f.tanh_slope, "plant.friction.tanh_slope");
  size_is(f.static_level, n, "plant.friction.static_level");
  all_nonnegative(f.static_level, "plant.friction.static_level");
  size_is(f.stribeck_velocity, n, "plant.friction.stribeck_velocity");
  all_positive(f.stribeck_velocity, "plant.friction.stribeck_velocity");
  positive(f.stribeck_exponent, "plant.friction.stribeck_exponent");
  size_is(f.lugre_sigma0, n, "plant.friction.lugre_sigma0");
  all_positive(f.lugre_sigma0, "plant.friction.lugre_sigma0");
  size_is(f.lugre_sigma1, n, "plant.friction.lugre_sigma1");
  all_nonnegative(f.lugre_sigma1, "plant.friction.lugre_sigma1");
  if (!(f.variation.factor >= 0.0)) {
    throw ConfigError("plant.friction.variation.factor",
                      fmt::format("plant.friction.variation.factor: expected a number >= 0, "
                                  "found {}",
                                  f.variation.factor));
  }
  size_is(c.sensors.encoder_counts, n, "sensors.encoder_counts");
  all_positive(c.sensors.encoder_counts, "sensors.encoder_counts");
  positive(c.sensors.velocity_cutoff, "sensors.velocity_cutoff");
  const auto& g = c.controller.gains;
  positive(c.controller.tanh_slope, "controller.tanh_slope");
  positive(g.lambda_f, "controller.gains.lambda_f");
  spd(g.Lambda, n, "controller.gains.Lambda");
  spd(g.K_D, n, "controller.gains.K_D");
  spd(g.Gamma1, p, "controller.gains.Gamma1");
  spd(g.kappa, n, "controller.gains.kappa");
  spd(g.Gamma2, n, "controller.gains.Gamma2");
  spd(g.Gamma3, n, "controller.gains.Gamma3");
  spd(g.Kp, n, "controller.gains.Kp");
  spd(g.Kv, n, "controller.gains.Kv");
  spd(g.Lambda_ct, n, "controller.gains.Lambda_ct");
  if (!(c.controller.model_error > -1.0)) {
    throw ConfigError("controller.model_error",
                      fmt::format("controller.model_error: expected a number > -1, found {}",
                                  c.controller.model_error));
  }
  size_is(c.controller.initial.theta, p, "controller.initial.theta");
  size_is(c.controller.initial.fc, n, "controller.initial.fc");
  size_is(c.controller.initial.fv, n, "controller.initial.fv");
  size_is(c.trajectory.b, n, "trajectory.b");
  size_is(c.trajectory.c, n, "trajectory.c");
  size_is(c.trajectory.d, n, "trajectory.d");
  size_is(c.trajectory.omega, n, "trajectory.omega");
  all_nonnegative(c.trajectory.d, "trajectory.d");
  if (c.log.decimation < 1) {
    throw ConfigError("log.decimation", fmt::format("log.decimation: expected an integer >= 1, "
                                                    "found {}",
                                                    c.log.decimation));
  }
}

}  // namespace cadapt
