#include "cadapt/io/run_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace cadapt {
namespace {

constexpr std::size_t kNameWidth = 22;  // joint names are cut to this
constexpr std::size_t kParamNameWidth = 60;

double at(const std::vector<double>& v, std::size_t i) {
  return i < v.size() ? v[i] : std::nan("");
}

// `v` in `spec`, right-aligned in `width`; blank where it does not apply (NaN).
std::string cell(double v, const char* spec, int width) {
  const std::string s = std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : "-";
  return fmt::format("{:>{}}", s, width);
}

// A name on one terminal line: control characters replaced, cut to `width` bytes (at a UTF-8
// character boundary) with "..." when longer.
std::string shorten(const std::string& name, std::size_t width) {
  std::string s;
  for (const char ch : name) s += static_cast<unsigned char>(ch) < 0x20 ? '?' : ch;
  if (s.size() <= width) return s;
  std::size_t cut = width - 3;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
  return s.substr(0, cut) + "...";
}

}  // namespace

bool relative_error_applies(const Metrics& m, std::size_t k) {
  double largest = 0.0;
  for (const double v : m.theta_true) largest = std::max(largest, std::abs(v));
  return k < m.theta_true.size() && k < m.theta_final.size() && largest > 0.0 &&
         std::abs(m.theta_true[k]) >= kRelativeErrorFloor * largest;
}

std::string joint_table(const Metrics& m) {
  const std::size_t n = m.rms_error.size();
  std::vector<std::string> names;
  std::size_t w = 5;  // "joint"
  for (std::size_t i = 0; i < n; ++i) {
    const std::string name = i < m.joint_names.size() ? shorten(m.joint_names[i], kNameWidth) : "";
    names.push_back(fmt::format("{} {}", i + 1, name));
    w = std::max(w, names.back().size());
  }
  const bool friction = !m.fc_final.empty();
  std::string s = fmt::format("  {:<{}}  {:>8}{:>10}{:>10}{:>10}{:>10}{:>8}", "joint", w, "RMS err",
                              "tail RMS", "tail max", "RMS tau", "max|tau|", "settle");
  if (friction)
    s += fmt::format("{:>10}{:>9}{:>10}{:>9}", "fc est", "fc true", "fv est", "fv true");
  s += fmt::format("\n  {:<{}}  {:>8}{:>10}{:>10}{:>10}{:>10}{:>8}", "", w, "[mrad]", "[mrad]",
                   "[mrad]", "[N m]", "[N m]", "[s]");
  if (friction) s += fmt::format("{:>10}{:>9}{:>19}", "[N m]", "[N m]", "[N m s/rad]");
  s += '\n';
  for (std::size_t i = 0; i < n; ++i) {
    s += fmt::format("  {:<{}}  ", names[i], w);
    s += cell(1e3 * at(m.rms_error, i), "{:.3f}", 8) +
         cell(1e3 * at(m.rms_error_tail, i), "{:.3f}", 10) +
         cell(1e3 * at(m.max_abs_error_tail, i), "{:.3f}", 10) +
         cell(at(m.rms_tau, i), "{:.2f}", 10) + cell(at(m.max_abs_tau, i), "{:.2f}", 10) +
         cell(at(m.settle_time, i), "{:.2f}", 8);
    if (friction) {
      s += cell(at(m.fc_final, i), "{:.4g}", 10) + cell(at(m.fc_true, i), "{:.4g}", 9) +
           cell(at(m.fv_final, i), "{:.4g}", 10) + cell(at(m.fv_true, i), "{:.4g}", 9);
    }
    s += '\n';
  }
  return s;
}

std::string parameter_digest(const Metrics& m, int worst) {
  const std::size_t p = m.theta_final.size();
  if (p == 0 || m.theta_true.size() != p) return "";
  double norm_true = 0.0, norm_err = 0.0;
  for (std::size_t k = 0; k < p; ++k) {
    norm_true += m.theta_true[k] * m.theta_true[k];
    norm_err += std::pow(m.theta_final[k] - m.theta_true[k], 2);
  }
  std::vector<std::size_t> kept;
  std::vector<double> rel(p, std::nan(""));
  for (std::size_t k = 0; k < p; ++k) {
    if (!relative_error_applies(m, k)) continue;
    rel[k] = (m.theta_final[k] - m.theta_true[k]) / m.theta_true[k];
    if (std::isfinite(rel[k])) kept.push_back(k);
  }
  std::string s = fmt::format("  theta: {} parameters, |est - truth| / |truth| = {:.1f} %", p,
                              100.0 * std::sqrt(norm_err / norm_true));
  // Measured learning: when the relative error entered each band for good.
  const auto since = [](double t) {
    return std::isfinite(t) ? fmt::format("from t = {:.2f} s", t) : std::string("never");
  };
  const std::string learned =
      fmt::format("  theta learned: below 10 % {}, below 5 % {}\n", since(m.theta_learn_time_10),
                  since(m.theta_learn_time_5));
  if (kept.empty()) return s + '\n' + learned;
  std::vector<double> mags;
  for (const std::size_t k : kept) mags.push_back(std::abs(rel[k]));
  std::sort(mags.begin(), mags.end());
  const std::size_t h = mags.size() / 2;
  const double median = mags.size() % 2 ? mags[h] : 0.5 * (mags[h - 1] + mags[h]);
  s += fmt::format("; per parameter: median {:.1f} %, max {:.1f} %", 100.0 * median,
                   100.0 * mags.back());
  if (kept.size() < p) {
    s += fmt::format(" ({} with |truth| below {:g} of the largest left out)", p - kept.size(),
                     kRelativeErrorFloor);
  }
  s += '\n' + learned;
  std::sort(kept.begin(), kept.end(),
            [&](std::size_t a, std::size_t b) { return std::abs(rel[a]) > std::abs(rel[b]); });
  const std::size_t shown = std::min(kept.size(), static_cast<std::size_t>(std::max(worst, 0)));
  if (shown > 0) {
    s += fmt::format("  {:>9}{:>12}{:>12}{:>12}  {}\n", "worst", "rel. err", "estimate", "truth",
                     "name");
  }
  for (std::size_t j = 0; j < shown; ++j) {
    const std::size_t k = kept[j];
    const std::string name =
        k < m.parameter_names.size() ? shorten(m.parameter_names[k], kParamNameWidth) : "";
    s += fmt::format("  {:>9}{:>12}{:>12.5g}{:>12.5g}  {}\n", fmt::format("theta{}", k + 1),
                     fmt::format("{:+.1f} %", 100.0 * rel[k]), m.theta_final[k], m.theta_true[k],
                     name);
  }
  return s;
}

}  // namespace cadapt
