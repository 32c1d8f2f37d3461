// Writing a configuration (YAML with one comment per key) and listing its keys (config --keys):
// two visitors of the key list in config_visit.hpp.

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <set>
#include <sstream>
#include <stdexcept>

#include "cadapt/config/config.hpp"
#include "config/config_visit.hpp"

namespace cadapt {
namespace {

using detail::Size;

struct KeyLister {
  std::vector<ConfigKey> keys;
  void add(const std::string& p, const char* type, std::string choices, const char* unit,
           const char* doc, std::string size = "") {
    keys.push_back({p, type, std::move(choices), unit, doc, std::move(size)});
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
  void field(const std::string& p, Vec&, Size s, const char* unit, const char* doc) {
    add(p, "vector", "", unit, doc, s == Size::kJoints ? "n" : "p");
  }
  void field(const std::string& p, Mat&, Size s, const char* unit, const char* doc) {
    add(p, "matrix", "", unit, doc, s == Size::kJoints ? "n x n" : "p x p");
  }
  void field(const std::string& p, std::vector<Config::Fault>&, const char* unit, const char* doc) {
    add(p, "list", "", unit, doc);
  }
  template <class E>
  void choice(const std::string& p, E&, const char* doc) {
    add(p, "string", choice_list<E>(), "", doc);
  }
};

// Writes YAML with one comment per key, sections nested by the dotted paths.
struct Writer {
  std::ostringstream out;
  std::vector<std::string> open;  // currently open section path segments
  std::set<std::string> done;     // sections already closed
  const std::map<std::string, std::string>* notes = nullptr;  // "# derived:" lines, by path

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
    const auto segs = detail::split_path(path);
    // Close sections that differ, open new ones.
    std::size_t common = 0;
    while (common < open.size() && common + 1 < segs.size() && open[common] == segs[common]) {
      ++common;
    }
    for (std::size_t i = common; i < open.size(); ++i) {
      std::string closed;
      for (std::size_t j = 0; j <= i; ++j) closed += (j ? "." : "") + open[j];
      done.insert(closed);
    }
    open.resize(common);
    if (common == 0 && out.tellp() > 0) out << "\n";
    for (std::size_t i = common; i + 1 < segs.size(); ++i) {
      std::string section;
      for (std::size_t j = 0; j <= i; ++j) section += (j ? "." : "") + segs[j];
      // The keys of a section must be visited together: a reopened section is a duplicate
      // mapping key, which YAML readers resolve differently (a bug of the visit order).
      if (done.count(section))
        throw std::logic_error("config writer: section reopened: " + section);
      out << std::string(2 * i, ' ') << segs[i] << ":\n";
      open.push_back(segs[i]);
    }
    if (notes) {
      if (const auto it = notes->find(path); it != notes->end()) {
        out << std::string(2 * (segs.size() - 1), ' ') << "# derived: " << it->second << "\n";
      }
    }
    out << std::string(2 * (segs.size() - 1), ' ') << segs.back() << ": " << value;
    out << "  # " << doc;
    if (!unit.empty()) out << " [" << unit << "]";
    out << "\n";
  }
  void field(const std::string& p, double& x, const char* u, const char* d) {
    emit(p, num(x), u, d);
  }
  void field(const std::string& p, int& x, const char* u, const char* d) {
    emit(p, std::to_string(x), u, d);
  }
  void field(const std::string& p, bool& x, const char* u, const char* d) {
    emit(p, x ? "true" : "false", u, d);
  }
  void field(const std::string& p, std::string& x, const char* u, const char* d) {
    emit(p, str(x), u, d);
  }
  void field(const std::string& p, Vec& x, Size, const char* u, const char* d) {
    emit(p, vec(x), u, d);
  }
  void field(const std::string& p, Mat& x, Size, const char* u, const char* d) {
    emit(p, mat(x), u, d);
  }
  void field(const std::string& p, std::vector<Config::Fault>& x, const char* u, const char* d) {
    std::string s = "[";
    for (std::size_t i = 0; i < x.size(); ++i) {
      const auto& f = x[i];
      s += fmt::format(
          "{}{{type: {}, joint: {}, at: {}, duration: {}, magnitude: {}, std: {}, "
          "seed: {}}}",
          i ? ", " : "", str(std::string(to_string(f.type))), f.joint, num(f.at), num(f.duration),
          num(f.magnitude), num(f.stddev), f.seed);
    }
    emit(p, s + "]", u, d);
  }
  template <class E>
  void choice(const std::string& p, E& x, const char* d) {
    emit(p, str(std::string(to_string(x))), "", std::string(d) + " (" + choice_list<E>() + ")");
  }
};

}  // namespace

std::vector<ConfigKey> config_keys() {
  Config c;
  KeyLister lister;
  detail::visit(c, lister);
  return lister.keys;
}

std::string to_yaml(const Config& config) { return to_yaml(config, {}); }

std::string to_yaml(const Config& config, const std::map<std::string, std::string>& notes) {
  Config c = config;
  Writer w;
  w.notes = &notes;
  w.out << "# cadapt configuration (every key; see docs/configuration.md)\n";
  detail::visit(c, w);
  return w.out.str();
}

}  // namespace cadapt
