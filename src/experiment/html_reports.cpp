// The report.html of each kind of results folder, from what the folder holds
// (docs/report.md).

#include "cadapt/experiment/html_reports.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "cadapt/config/factory.hpp"
#include "cadapt/control/trajectory.hpp"
#include "cadapt/experiment/excitation.hpp"
#include "cadapt/ident/report.hpp"
#include "cadapt/io/csv_read.hpp"
#include "cadapt/io/summary.hpp"
#include "cadapt/model/chain.hpp"
#include "cadapt/model/chain_arm.hpp"
#include "cadapt/model/two_link_arm.hpp"
#include "cadapt/model/two_link_urdf.hpp"
#include "cadapt/model/urdf.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string num(double v, const char* spec = "{:.4g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : "-";
}
double at(const std::vector<double>& v, std::size_t i) { return i < v.size() ? v[i] : kNaN; }

std::vector<std::string> joint_names_of(const Metrics& m, int n) {
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    names.push_back(k < m.joint_names.size() && !m.joint_names[k].empty()
                        ? m.joint_names[k]
                        : fmt::format("joint {}", i + 1));
  }
  return names;
}

// The run's status, duration and overall numbers.
ReportTable run_table(const Metrics& m) {
  ReportTable t{"Run", {"quantity", "value"}, {}};
  t.rows.push_back({"status", m.status});
  if (m.status != "completed") {
    t.rows.push_back({"stopped at [s]", num(m.stop_time)});
    t.rows.push_back({"stop reason", m.stop_reason});
  }
  if (!m.safety_reason.empty()) {
    t.rows.push_back(
        {"safety event", fmt::format("{} at t = {} s, joint {}, value {}", m.safety_reason,
                                     num(m.safety_time), m.safety_joint, num(m.safety_value))});
  }
  t.rows.push_back({"duration [s]", num(m.duration)});
  t.rows.push_back({"steps", std::to_string(m.steps)});
  t.rows.push_back({"tail from t [s]", num(m.tail_start)});
  if (!m.theta_final.empty()) {
    t.rows.push_back(
        {"|θ̂ − θ| / |θ| at the end", num(100.0 * m.theta_error_norm_final, "{:.3g} %")});
    t.rows.push_back({"below 10 % from t [s]", num(m.theta_learn_time_10)});
    t.rows.push_back({"below 5 % from t [s]", num(m.theta_learn_time_5)});
  }
  t.rows.push_back({"Lyapunov V initial / final", num(m.V_initial) + " / " + num(m.V_final)});
  if (std::isfinite(m.pe_min_eig)) t.rows.push_back({"PE λ_min at the end", num(m.pe_min_eig)});
  return t;
}

ReportTable joint_table(const Metrics& m, const std::vector<std::string>& names) {
  ReportTable t{"Per joint",
                {"joint", "RMS error [mrad]", "tail RMS [mrad]", "tail max [mrad]", "RMS τ [N m]",
                 "max |τ| [N m]", "saturated [s]", "settled 1 mrad [s]"},
                {}};
  const bool friction = !m.fc_final.empty();
  if (friction) {
    for (const char* h : {"f_C est. [N m]", "f_C true", "f_v est. [N m s/rad]", "f_v true"}) {
      t.header.push_back(h);
    }
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::vector<std::string> row{fmt::format("{} {}", i + 1, names[i]),
                                 num(1e3 * at(m.rms_error, i), "{:.3f}"),
                                 num(1e3 * at(m.rms_error_tail, i), "{:.3f}"),
                                 num(1e3 * at(m.max_abs_error_tail, i), "{:.3f}"),
                                 num(at(m.rms_tau, i), "{:.3f}"),
                                 num(at(m.max_abs_tau, i), "{:.3f}"),
                                 num(at(m.saturation_time, i), "{:.3f}"),
                                 num(at(m.settle_time, i), "{:.2f}")};
    if (friction) {
      row.push_back(num(at(m.fc_final, i)));
      row.push_back(num(at(m.fc_true, i)));
      row.push_back(num(at(m.fv_final, i)));
      row.push_back(num(at(m.fv_true, i)));
    }
    t.rows.push_back(row);
  }
  return t;
}

ReportTable parameter_table(const Metrics& m, const std::vector<std::string>& labels) {
  ReportTable t{"Parameters (k: base parameter as the model names it)",
                {"k", "estimate", "truth", "relative error", "name"},
                {}};
  t.collapsed = m.theta_final.size() > 8;
  for (std::size_t k = 0; k < m.theta_final.size(); ++k) {
    const double truth = at(m.theta_true, k);
    const double rel = std::abs(truth) > 0 ? (m.theta_final[k] - truth) / std::abs(truth) : kNaN;
    t.rows.push_back({labels[k], num(m.theta_final[k], "{:.5g}"), num(truth, "{:.5g}"),
                      num(100.0 * rel, "{:+.1f} %"),
                      k < m.parameter_names.size() ? m.parameter_names[k] : ""});
  }
  return t;
}

std::string read_text_or_empty(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  if (in) ss << in.rdbuf();
  return ss.str();
}

// The PNG figures of `dir`/figures, as relative paths (the page without scripts shows them).
std::vector<std::string> figure_images(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "figures", ec)) {
    if (e.path().extension() == ".png") out.push_back("figures/" + e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

const std::vector<double>* column(const CsvColumns& c, const std::string& name) {
  const long k = c.find(name);
  return k < 0 ? nullptr : &c.data[static_cast<std::size_t>(k)];
}

// The joint-frame origins of a ChainModel, from its forward kinematics.
struct ChainSkeleton {
  ChainModel model;
  ChainData data;
  Eigen::Vector3d tip_offset = Eigen::Vector3d::Zero();  // in the last body's frame
  explicit ChainSkeleton(ChainModel m) : model(std::move(m)), data(model) {}
};

}  // namespace

struct ArmSkeleton::Impl {
  std::unique_ptr<ChainSkeleton> chain;
  std::vector<std::string> names;
};

ArmSkeleton::ArmSkeleton(const Config& config, const Robot& robot) : impl_(new Impl) {
  (void)config;
  if (const auto* arm = dynamic_cast<const ChainArm*>(robot.truth.get())) {
    impl_->chain = std::make_unique<ChainSkeleton>(arm->chain());
    // The last body to twice its centre of mass: its fixed tip frames are merged into it.
    const ChainModel& cm = impl_->chain->model;
    const auto& pi = cm.body(cm.num_joints() - 1).inertia;
    if (pi[0] > 0.0) impl_->chain->tip_offset = 2.0 * pi.segment<3>(1) / pi[0];
  } else if (const auto* twin = dynamic_cast<const TwoLinkArm*>(robot.truth.get())) {
    impl_->chain =
        std::make_unique<ChainSkeleton>(load_urdf_string(urdf_two_link(twin->physical())));
    impl_->chain->tip_offset = Eigen::Vector3d(0.0, 0.0, -twin->physical().l2);  // links along −z
  } else {
    throw std::invalid_argument("3-D replay: no kinematics for robot " + robot.truth->name());
  }
  impl_->names = impl_->chain->model.joint_names();
}

ArmSkeleton::~ArmSkeleton() { delete impl_; }

int ArmSkeleton::joints() const { return impl_->chain->model.num_joints(); }

std::vector<std::string> ArmSkeleton::joint_names() const { return impl_->names; }

void ArmSkeleton::points(const std::vector<double>& q, std::vector<double>& out) {
  ChainSkeleton& c = *impl_->chain;
  const int n = c.model.num_joints();
  Eigen::VectorXd qv(n);
  for (int i = 0; i < n; ++i) qv[i] = q[static_cast<std::size_t>(i)];
  const auto& X0 = forward_kinematics(c.model, c.data, qv);
  out.insert(out.end(), {0.0, 0.0, 0.0});
  for (int i = 0; i < n; ++i) {
    const auto& r = X0[static_cast<std::size_t>(i)].r;
    out.insert(out.end(), {r[0], r[1], r[2]});
  }
  const auto& last = X0[static_cast<std::size_t>(n - 1)];
  const Eigen::Vector3d tip = last.r + last.E.transpose() * c.tip_offset;
  out.insert(out.end(), {tip[0], tip[1], tip[2]});
}

ReportScene arm_scene(const Config& config, const Robot& robot, const std::vector<double>& t,
                      const std::vector<std::vector<double>>& q,
                      const std::vector<std::vector<double>>& qd, std::size_t max_frames) {
  ArmSkeleton sk(config, robot);
  ReportScene s;
  const int n = sk.joints();
  s.joints = n;
  s.joint_names = sk.joint_names();
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    double lo = kNaN, hi = kNaN;
    if (k < robot.limits.size() && robot.limits[k].has_position) {
      lo = robot.limits[k].lower;
      hi = robot.limits[k].upper;
    }
    // The supervisor's band where the configuration sets one.
    if (config.safety.position_min.size() > i && std::isfinite(config.safety.position_min[i])) {
      lo = std::isfinite(lo) ? std::max(lo, config.safety.position_min[i])
                             : config.safety.position_min[i];
    }
    if (config.safety.position_max.size() > i && std::isfinite(config.safety.position_max[i])) {
      hi = std::isfinite(hi) ? std::min(hi, config.safety.position_max[i])
                             : config.safety.position_max[i];
    }
    s.lower.push_back(lo);
    s.upper.push_back(hi);
  }
  if (t.empty()) return s;
  const std::size_t step = std::max<std::size_t>(1, (t.size() + max_frames - 1) / max_frames);
  std::vector<double> qa(static_cast<std::size_t>(n)), qb(static_cast<std::size_t>(n));
  const bool desired = qd.size() == static_cast<std::size_t>(n);
  for (std::size_t k = 0; k < t.size(); k += step) {
    for (std::size_t i = 0; i < qa.size(); ++i) qa[i] = q[i][k];
    s.t.push_back(t[k]);
    sk.points(qa, s.actual);
    s.q.insert(s.q.end(), qa.begin(), qa.end());
    if (desired) {
      for (std::size_t i = 0; i < qb.size(); ++i) qb[i] = qd[i][k];
      sk.points(qb, s.desired);
      s.qd.insert(s.qd.end(), qb.begin(), qb.end());
    }
  }
  return s;
}

HtmlReport run_report(const Config& config, const fs::path& dir, const Metrics& m) {
  const Robot robot = make_robot(config);
  const int n = robot.truth->num_joints();
  const int p = static_cast<int>(m.theta_final.size());
  const CsvColumns log = read_csv(dir / "log.csv", [](const std::string& name) {
    for (const char* skip : {"dq", "dqd", "qm", "dqm", "s", "e"}) {
      const std::size_t len = std::char_traits<char>::length(skip);
      if (name.rfind(skip, 0) == 0 && name.size() > len &&
          std::isdigit(static_cast<unsigned char>(name[len])))
        return false;
    }
    return true;
  });
  HtmlReport r;
  const std::vector<std::string> names = joint_names_of(m, n);
  r.title = fmt::format("cadapt run: {} ({}, {} on {})", config.scenario.name, robot.truth->name(),
                        to_string(config.controller.type), to_string(config.plant.friction.model));
  r.notes.push_back(fmt::format("{}; {:.4g} s at {:.0f} Hz, {} joints, {} parameters.", m.status,
                                m.duration, 1.0 / config.simulation.sample_time, n, p));
  r.notes.push_back(
      "Files beside this page: log.csv (every period), metrics.json, config.yaml, figures/.");
  r.joint_names = names;
  r.tables.push_back(run_table(m));
  r.tables.push_back(joint_table(m, names));
  std::vector<std::string> labels;
  for (int k = 1; k <= p; ++k) labels.push_back(fmt::format("k{}", k));
  if (p > 0) {
    r.tables.push_back(parameter_table(m, labels));
    for (int k = 0; k < p; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      r.parameter_names.push_back(labels[kk] +
                                  (kk < m.parameter_names.size() && !m.parameter_names[kk].empty()
                                       ? ": " + m.parameter_names[kk].substr(0, 80)
                                       : ""));
    }
  }
  const std::vector<double>* tp = column(log, "t");
  if (!tp || log.rows == 0) return r;
  const std::vector<double>& t = *tp;
  auto per_joint = [&](ReportChart& c, const std::string& base, const std::string& label,
                       double scale, bool dashed) {
    for (int i = 1; i <= n; ++i) {
      const auto* y = column(log, fmt::format("{}{}", base, i));
      if (!y) continue;
      std::vector<double> v(*y);
      if (scale != 1.0) {
        for (double& x : v) x *= scale;
      }
      ReportSeries s = thinned_series(
          fmt::format("{}{} {}", label, i, names[static_cast<std::size_t>(i - 1)]), t, v);
      s.joint = i;
      s.dashed = dashed;
      c.series.push_back(std::move(s));
    }
  };
  ReportChart pos{"Joint positions q and desired q_d (dashed)", "q [rad]", {}, false};
  per_joint(pos, "q", "q", 1.0, false);
  per_joint(pos, "qd", "q_d", 1.0, true);
  r.charts.push_back(std::move(pos));
  ReportChart err{"Tracking error q − q_d", "q̃ [mrad]", {}, false};
  for (int i = 1; i <= n; ++i) {
    const auto* q = column(log, fmt::format("q{}", i));
    const auto* qd = column(log, fmt::format("qd{}", i));
    if (!q || !qd) continue;
    std::vector<double> e(q->size());
    for (std::size_t k = 0; k < e.size(); ++k) e[k] = 1e3 * ((*q)[k] - (*qd)[k]);
    ReportSeries s =
        thinned_series(fmt::format("q̃{} {}", i, names[static_cast<std::size_t>(i - 1)]), t, e);
    s.joint = i;
    err.series.push_back(std::move(s));
  }
  r.charts.push_back(std::move(err));
  ReportChart tau{"Torques applied", "τ [N m]", {}, false};
  per_joint(tau, "tau", "τ", 1.0, false);
  r.charts.push_back(std::move(tau));
  if (p > 0) {
    ReportChart th{"Estimate θ̂_k against the truth (dashed); pick k above", "θ_k", {}, false};
    for (int k = 1; k <= p; ++k) {
      const auto* y = column(log, fmt::format("theta{}", k));
      if (!y) continue;
      ReportSeries s = thinned_series(fmt::format("θ̂ k{}", k), t, *y);
      s.parameter = k;
      th.series.push_back(std::move(s));
      const double truth = at(m.theta_true, static_cast<std::size_t>(k - 1));
      if (std::isfinite(truth)) {
        ReportSeries tr;
        tr.name = fmt::format("θ k{} truth", k);
        tr.parameter = k;
        tr.dashed = true;
        tr.t = {t.front(), t.back()};
        tr.y = {truth, truth};
        th.series.push_back(std::move(tr));
      }
    }
    r.charts.push_back(std::move(th));
    if (const auto* en = column(log, "theta_err_norm")) {
      ReportChart c{"Relative parameter error |θ̂ − θ| / |θ|", "relative error", {}, true};
      c.series.push_back(thinned_series("|θ̂ − θ| / |θ|", t, *en));
      r.charts.push_back(std::move(c));
    }
  }
  if (column(log, "fc1")) {
    ReportChart fc{"Coulomb friction estimates f̂_C and truths (dashed)", "f_C [N m]", {}, false};
    per_joint(fc, "fc", "f̂_C", 1.0, false);
    per_joint(fc, "fc_true", "f_C true ", 1.0, true);
    r.charts.push_back(std::move(fc));
    ReportChart fv{
        "Viscous friction estimates f̂_v and truths (dashed)", "f_v [N m s/rad]", {}, false};
    per_joint(fv, "fv", "f̂_v", 1.0, false);
    per_joint(fv, "fv_true", "f_v true ", 1.0, true);
    r.charts.push_back(std::move(fv));
  }
  if (const auto* pe = column(log, "pe_min_eig")) {
    if (std::any_of(pe->begin(), pe->end(), [](double v) { return std::isfinite(v) && v > 0; })) {
      ReportChart c{"Persistent excitation: λ_min of the windowed ∫ WᵀW dt", "λ_min", {}, true};
      c.series.push_back(thinned_series("λ_min", t, *pe));
      r.charts.push_back(std::move(c));
    }
  }
  if (const auto* V = column(log, "V")) {
    ReportChart c{"Lyapunov function V", "V", {}, false};
    c.series.push_back(thinned_series("V", t, *V));
    r.charts.push_back(std::move(c));
  }
  // The replay, from the log's positions.
  std::vector<std::vector<double>> q, qd;
  for (int i = 1; i <= n; ++i) {
    const auto* a = column(log, fmt::format("q{}", i));
    const auto* b = column(log, fmt::format("qd{}", i));
    if (!a || !b) return r;
    q.push_back(*a);
    qd.push_back(*b);
  }
  r.scene = arm_scene(config, robot, t, q, qd);
  return r;
}

HtmlReportResult write_run_report(const Config& config, const fs::path& dir, const Metrics& m) {
  HtmlReport r = run_report(config, dir, m);
  r.configuration = read_text_or_empty(dir / "config.yaml");
  r.images = figure_images(dir);
  return write_html_report(dir / "report.html", r);
}

}  // namespace cadapt

namespace cadapt {

HtmlReportResult write_compare_report(const Config& base, const fs::path& dir,
                                      const std::vector<ComparedRun>& runs,
                                      const std::vector<std::string>& frictions) {
  HtmlReport r;
  const Robot robot = make_robot(base);
  const int n = robot.truth->num_joints();
  const bool several = frictions.size() > 1;
  auto run_name = [&](const ComparedRun& c) {
    return several ? c.friction + " / " + c.controller : c.controller;
  };
  std::vector<std::string> names;
  for (const auto& c : runs) {
    if (c.outcome == RunOutcome::kCompleted || c.outcome == RunOutcome::kStopped) {
      names = joint_names_of(c.metrics, n);
      break;
    }
  }
  if (names.empty()) names = joint_names_of(Metrics{}, n);
  r.title = fmt::format("cadapt compare: {} ({}, {} run(s))", base.scenario.name,
                        robot.truth->name(), runs.size());
  r.notes.push_back(
      "Files beside this page: summary.csv, summary.md, runs/<friction>/<controller>/ (each with "
      "its own report.html and 3-D replay).");
  r.joint_names = names;
  ReportTable t{"Tail RMS tracking error per joint [mrad] (t ≥ tail start)", {"run", "status"}, {}};
  for (const auto& jn : names) t.header.push_back(jn);
  t.header.push_back("max |τ| [N m]");
  t.header.push_back("|θ̂ − θ| / |θ| end");
  for (const auto& c : runs) {
    std::vector<std::string> row{run_name(c), c.outcome == RunOutcome::kFailed ? "failed"
                                              : c.outcome == RunOutcome::kNotRun
                                                  ? "not run"
                                                  : c.metrics.status};
    const Metrics& m = c.metrics;
    double tau = 0.0;
    for (int i = 0; i < n; ++i) {
      row.push_back(num(1e3 * at(m.rms_error_tail, static_cast<std::size_t>(i)), "{:.3f}"));
      tau = std::max(tau, at(m.max_abs_tau, static_cast<std::size_t>(i)));
    }
    row.push_back(num(tau, "{:.2f}"));
    row.push_back(m.theta_final.empty() ? "-" : num(100.0 * m.theta_error_norm_final, "{:.3g} %"));
    t.rows.push_back(row);
  }
  r.tables.push_back(t);
  // Small multiples: per joint, its error (linear and |.| on a log axis) and torque, a curve per
  // run; the joint selector shows or hides a joint's charts.
  std::vector<ReportChart> err, abs_err, tau;
  for (int i = 0; i < n; ++i) {
    const std::string jn = fmt::format("joint {} {}", i + 1, names[static_cast<std::size_t>(i)]);
    err.push_back({jn + ": tracking error q − q_d", "q̃ [mrad]", {}, false});
    abs_err.push_back(
        {jn + ": |q − q_d| on a log axis (the small errors stay visible)", "|q̃| [mrad]", {}, true});
    tau.push_back({jn + ": torque", "τ [N m]", {}, false});
  }
  for (const auto& c : runs) {
    if (c.outcome != RunOutcome::kCompleted && c.outcome != RunOutcome::kStopped) continue;
    const std::string rn = run_name(c);
    r.run_names.push_back(rn);
    r.links.emplace_back(rn + ": its report",
                         fs::relative(c.folder / "report.html", dir).generic_string());
    CsvColumns log;
    try {
      log = read_csv(c.folder / "log.csv", [](const std::string& name) {
        return name == "t" || name.rfind("q", 0) == 0 || name.rfind("tau", 0) == 0;
      });
    } catch (const CsvError&) {
      continue;
    }
    const auto* tp = column(log, "t");
    if (!tp) continue;
    for (int i = 1; i <= n; ++i) {
      const auto* q = column(log, fmt::format("q{}", i));
      const auto* qd = column(log, fmt::format("qd{}", i));
      const auto* tq = column(log, fmt::format("tau{}", i));
      const std::string jn = names[static_cast<std::size_t>(i - 1)];
      if (q && qd) {
        std::vector<double> e(q->size()), a(q->size());
        for (std::size_t k = 0; k < e.size(); ++k) {
          e[k] = 1e3 * ((*q)[k] - (*qd)[k]);
          a[k] = std::abs(e[k]);
        }
        const auto u = static_cast<std::size_t>(i - 1);
        ReportSeries s = thinned_series(fmt::format("{} q̃{}", rn, i), *tp, e);
        s.joint = i;
        s.run = rn;
        err[u].series.push_back(std::move(s));
        ReportSeries sa = thinned_series(fmt::format("{} |q̃{}|", rn, i), *tp, a);
        sa.joint = i;
        sa.run = rn;
        abs_err[u].series.push_back(std::move(sa));
      }
      if (tq) {
        ReportSeries s = thinned_series(fmt::format("{} τ{}", rn, i), *tp, *tq);
        s.joint = i;
        s.run = rn;
        tau[static_cast<std::size_t>(i - 1)].series.push_back(std::move(s));
      }
    }
  }
  for (auto* group : {&err, &abs_err, &tau}) {
    for (auto& c : *group) r.charts.push_back(std::move(c));
  }
  r.configuration = to_yaml(base);
  r.configuration_title =
      "Configuration shared by the runs (each run's config.yaml sets its controller)";
  r.images = figure_images(dir);
  return write_html_report(dir / "report.html", r);
}

HtmlReportResult write_identification_report(const fs::path& dir, const IdentificationReport& id) {
  const IdentificationResult& x = id.result;
  HtmlReport r;
  r.title = fmt::format("cadapt identify: {} ({})", id.log_file, id.model);
  r.notes.push_back(fmt::format(
      "{} samples at {:g} s from {} ({}); condition number {:.4g}, rank {} of {}.", x.samples,
      x.sample_time, id.log_file, id.signals, x.condition_number, x.rank, x.parameters.size()));
  r.notes.push_back(
      "Files beside this page: identified.json, identified.yaml, report.md, fit.csv, "
      "estimates.csv, figures/.");
  const int n = x.joints;
  for (int i = 1; i <= n; ++i) r.joint_names.push_back(fmt::format("joint {}", i));
  ReportTable est{"Estimates (k: short name; the expression in the last column)",
                  {"k", "estimate", "std", "± 2σ relative", "excited", "name"},
                  {}};
  ReportChart bars{"Estimates ± 2σ, relative to |estimate| (k on the horizontal axis)",
                   "(estimate ± 2σ) / |estimate|",
                   {},
                   false};
  bars.xlabel = "k (parameter, as in the table)";
  bars.linked = false;
  bars.points = true;
  ReportSeries lo, mid, hi;
  lo.name = "− 2σ";
  hi.name = "+ 2σ";
  mid.name = "estimate";
  for (std::size_t k = 0; k < x.parameters.size(); ++k) {
    const ParameterEstimate& p = x.parameters[k];
    est.rows.push_back({fmt::format("k{}", k + 1), num(p.value, "{:.5g}"), num(p.std, "{:.3g}"),
                        num(200.0 * p.rel_std, "{:.3g} %"), p.excited ? "yes" : "no", p.name});
    const double rel = std::abs(p.value) > 0 ? 2.0 * p.std / std::abs(p.value) : kNaN;
    lo.t.push_back(static_cast<double>(k + 1));
    mid.t.push_back(static_cast<double>(k + 1));
    hi.t.push_back(static_cast<double>(k + 1));
    const double sign = p.value < 0 ? -1.0 : 1.0;
    mid.y.push_back(sign);
    lo.y.push_back(sign - rel);
    hi.y.push_back(sign + rel);
  }
  lo.dashed = hi.dashed = true;
  bars.series = {mid, lo, hi};
  est.collapsed = est.rows.size() > 12;
  r.tables.push_back(est);
  ReportTable fit{"Residuals per joint [N m]", {"joint", "residual RMS", "validation RMS"}, {}};
  for (int i = 0; i < n; ++i) {
    fit.rows.push_back({fmt::format("{}", i + 1), num(x.residual_rms[i]),
                        id.validation ? num(id.validation->rms[i]) : "-"});
  }
  r.tables.push_back(fit);
  if (!x.warnings.empty()) {
    ReportTable w{fmt::format("Warnings ({})", x.warnings.size()), {"warning"}, {}};
    for (const auto& s : x.warnings) w.rows.push_back({s});
    w.collapsed = w.rows.size() > 3;
    r.tables.push_back(w);
  }
  auto prediction = [&](const TorquePrediction& tp, const std::string& what) {
    std::vector<double> t(tp.t.data(), tp.t.data() + tp.t.size());
    ReportChart c{what + ": filtered torque y (dashed) and its prediction ŷ", "y [N m]", {}, false};
    ReportChart res{what + ": residual y − ŷ", "y − ŷ [N m]", {}, false};
    for (int i = 0; i < n; ++i) {
      std::vector<double> y(t.size()), yh(t.size()), e(t.size());
      for (std::size_t k = 0; k < t.size(); ++k) {
        y[k] = tp.y(i, static_cast<Eigen::Index>(k));
        yh[k] = tp.y_hat(i, static_cast<Eigen::Index>(k));
        e[k] = y[k] - yh[k];
      }
      ReportSeries a = thinned_series(fmt::format("y{}", i + 1), t, y);
      a.joint = i + 1;
      a.dashed = true;
      ReportSeries b = thinned_series(fmt::format("ŷ{}", i + 1), t, yh);
      b.joint = i + 1;
      ReportSeries d = thinned_series(fmt::format("y{0} − ŷ{0}", i + 1), t, e);
      d.joint = i + 1;
      c.series.push_back(std::move(a));
      c.series.push_back(std::move(b));
      res.series.push_back(std::move(d));
    }
    r.charts.push_back(std::move(c));
    r.charts.push_back(std::move(res));
  };
  prediction(id.fit, "Fit");
  if (id.validation) prediction(*id.validation, "Validation");
  r.charts.push_back(std::move(bars));
  r.configuration = read_text_or_empty(dir / "report.md");
  r.configuration_title = "report.md";
  r.images = figure_images(dir);
  return write_html_report(dir / "report.html", r);
}

namespace {

// A motion sampled every `dt` over [0, duration]: q, dq, ddq per joint.
struct SampledMotion {
  std::vector<double> t;
  std::vector<std::vector<double>> q, dq, ddq;
};

SampledMotion sample(const Trajectory& traj, double duration, double dt) {
  SampledMotion s;
  const int n = traj.num_joints();
  s.q.assign(static_cast<std::size_t>(n), {});
  s.dq = s.ddq = s.q;
  TrajectoryPoint p(n);
  for (long k = 0; static_cast<double>(k) * dt <= duration + 1e-9; ++k) {
    const double t = static_cast<double>(k) * dt;
    traj.evaluate(t, p);
    s.t.push_back(t);
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      s.q[u].push_back(p.q[i]);
      s.dq[u].push_back(p.dq[i]);
      s.ddq[u].push_back(p.ddq[i]);
    }
  }
  return s;
}

// Charts of a desired motion against its limits (NaN limits are left out), and its replay.
void motion_charts(HtmlReport& r, const SampledMotion& m, const std::vector<std::string>& names,
                   const Vec& q_min, const Vec& q_max, const Vec& dq_max, const Vec& ddq_max,
                   const std::string& what) {
  const int n = static_cast<int>(names.size());
  auto chart = [&](const std::string& title, const std::string& unit,
                   const std::vector<std::vector<double>>& v, const Vec* lower, const Vec* upper,
                   bool symmetric) {
    ReportChart c{title, unit, {}, false};
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      ReportSeries s = thinned_series(fmt::format("{}{} {}", what, i + 1, names[u]), m.t, v[u]);
      s.joint = i + 1;
      c.series.push_back(std::move(s));
      auto limit = [&](double value, const char* label) {
        if (!std::isfinite(value)) return;
        ReportSeries l;
        l.name = fmt::format("{} {}", label, i + 1);
        l.joint = i + 1;
        l.dashed = true;
        l.t = {m.t.front(), m.t.back()};
        l.y = {value, value};
        c.series.push_back(std::move(l));
      };
      if (upper && upper->size() > i) {
        limit((*upper)[i], "limit");
        if (symmetric) limit(-(*upper)[i], "−limit");
      }
      if (lower && lower->size() > i) limit((*lower)[i], "lower limit");
    }
    r.charts.push_back(std::move(c));
  };
  if (m.t.empty()) return;
  chart("Desired positions and their limits (dashed)", "q_d [rad]", m.q, &q_min, &q_max, false);
  chart("Desired velocities and their bound (dashed)", "q̇_d [rad/s]", m.dq, nullptr, &dq_max, true);
  chart("Desired accelerations and their bound (dashed)", "q̈_d [rad/s²]", m.ddq, nullptr, &ddq_max,
        true);
}

}  // namespace

HtmlReportResult write_excitation_report(const fs::path& dir, const Excitation& e,
                                         const Config& config) {
  const Robot robot = make_robot(config);
  HtmlReport r;
  const ExciteResult& x = e.result;
  r.title = fmt::format("cadapt excite: {} ({})", config.scenario.name, robot.truth->name());
  r.notes.push_back(fmt::format(
      "Optimized {}: condition number {:.4g} → {:.4g}, log det {:.4g} → {:.4g} ({} evaluations: "
      "{}).",
      to_string(x.criterion), x.condition_initial, x.condition_optimized, x.logdet_initial,
      x.logdet_optimized, x.evaluations, x.stop_reason));
  r.notes.push_back(
      "See the motion before running it on the robot: the 3-D replay below is the optimized "
      "desired motion (nothing was run to draw it). Files beside this page: excitation.yaml, "
      "excitation.json, report.md, motion.csv, figures/.");
  if (e.check.run) r.notes.push_back("Trackability check: " + e.check.verdict);
  const SmoothMultisineTrajectory traj(x.optimized);
  const SampledMotion m = sample(traj, e.options.duration, 0.01);
  ArmSkeleton sk(config, robot);
  const std::vector<std::string> names = sk.joint_names();
  r.joint_names = names;
  ReportTable lim{"Bounds of the optimized motion against the limits",
                  {"joint", "q min [rad]", "q max [rad]", "limit min", "limit max", "max |q̇|",
                   "bound", "max |q̈|", "bound"},
                  {}};
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto& q = m.q[i];
    double dqm = 0, ddqm = 0;
    for (double v : m.dq[i]) dqm = std::max(dqm, std::abs(v));
    for (double v : m.ddq[i]) ddqm = std::max(ddqm, std::abs(v));
    const auto ii = static_cast<Eigen::Index>(i);
    auto lim_at = [&](const Vec& v) { return v.size() > ii ? v[ii] : kNaN; };
    lim.rows.push_back({fmt::format("{} {}", i + 1, names[i]),
                        num(*std::min_element(q.begin(), q.end())),
                        num(*std::max_element(q.begin(), q.end())), num(lim_at(e.limits.q_min)),
                        num(lim_at(e.limits.q_max)), num(dqm), num(lim_at(e.limits.dq_max)),
                        num(ddqm), num(lim_at(e.limits.ddq_max))});
  }
  r.tables.push_back(lim);
  motion_charts(r, m, names, e.limits.q_min, e.limits.q_max, e.limits.dq_max, e.limits.ddq_max,
                "q_d");
  // The nominal torque the motion needs (inverse dynamics of the truth model).
  if (e.check.run) {
    const Metrics& cm = e.check.metrics;
    ReportTable c{"Trackability check (the configured controller on this motion)",
                  {"joint", "tail RMS [mrad]", "max |τ| [N m]", "saturated [s]"},
                  {}};
    for (std::size_t i = 0; i < names.size(); ++i) {
      c.rows.push_back({fmt::format("{} {}", i + 1, names[i]), num(1e3 * at(cm.rms_error_tail, i)),
                        num(at(cm.max_abs_tau, i)), num(at(cm.saturation_time, i))});
    }
    r.tables.push_back(c);
  }
  r.scene = arm_scene(config, robot, m.t, m.q, {});
  // The limits the motion was optimized within colour the joints.
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    if (e.limits.q_min.size() > ii) r.scene->lower[i] = e.limits.q_min[ii];
    if (e.limits.q_max.size() > ii) r.scene->upper[i] = e.limits.q_max[ii];
  }
  r.configuration = read_text_or_empty(dir / "excitation.yaml");
  r.configuration_title = "excitation.yaml (use: cadapt simulate CONFIG excitation.yaml)";
  r.images = figure_images(dir);
  return write_html_report(dir / "report.html", r);
}

HtmlReportResult write_preview_report(const Config& config, const fs::path& dir, double dt) {
  const Robot robot = make_robot(config);
  HtmlReport r;
  r.title = fmt::format("cadapt preview: {} ({})", config.scenario.name, robot.truth->name());
  r.notes.push_back(fmt::format(
      "The configuration's desired motion over {:.4g} s, drawn from the trajectory alone: no "
      "controller and no plant were run. Joints are coloured against the tighter of the URDF "
      "limits and safety.position_min/max.",
      config.simulation.duration));
  const SmoothMultisineTrajectory traj(
      trajectory_parameters(config.trajectory, config.plant.initial_q));
  const SampledMotion m = sample(traj, config.simulation.duration, dt);
  ArmSkeleton sk(config, robot);
  const std::vector<std::string> names = sk.joint_names();
  r.joint_names = names;
  r.scene = arm_scene(config, robot, m.t, m.q, {});
  const int n = static_cast<int>(names.size());
  Vec lo(n), hi(n), vmax = Vec::Constant(n, kNaN);
  for (int i = 0; i < n; ++i) {
    lo[i] = r.scene->lower[static_cast<std::size_t>(i)];
    hi[i] = r.scene->upper[static_cast<std::size_t>(i)];
    if (config.safety.velocity_max.size() > i) vmax[i] = config.safety.velocity_max[i];
  }
  ReportTable t{"Range of the desired motion",
                {"joint", "q min [rad]", "q max [rad]", "lower limit", "upper limit",
                 "max |q̇_d| [rad/s]", "velocity limit", "max |q̈_d| [rad/s²]"},
                {}};
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    double dqm = 0, ddqm = 0;
    for (double v : m.dq[u]) dqm = std::max(dqm, std::abs(v));
    for (double v : m.ddq[u]) ddqm = std::max(ddqm, std::abs(v));
    t.rows.push_back({fmt::format("{} {}", i + 1, names[u]),
                      num(*std::min_element(m.q[u].begin(), m.q[u].end())),
                      num(*std::max_element(m.q[u].begin(), m.q[u].end())), num(lo[i]), num(hi[i]),
                      num(dqm), num(vmax[i]), num(ddqm)});
  }
  r.tables.push_back(t);
  motion_charts(r, m, names, lo, hi, vmax, Vec::Constant(n, kNaN), "q_d");
  r.configuration = to_yaml(config);
  return write_html_report(dir / "report.html", r);
}

}  // namespace cadapt
