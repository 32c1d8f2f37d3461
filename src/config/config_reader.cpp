// Reading a configuration: the YAML tree and the `--set` overrides into a Config (every key of
// config_visit.hpp), unknown keys refused with the nearest known one, then resolved from the
// robot and validated, every error naming where its value came from.

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/io/input_file.hpp"
#include "config/config_bounds.hpp"
#include "config/config_validate.hpp"
#include "config/config_visit.hpp"

namespace cadapt {
namespace {

using detail::Size;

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

// "file:line:col: key" for a file, "--set key" for an override.
std::string source_of(const std::string& from, const std::string& path) {
  return from == "--set" ? "--set " + path : from + ": " + path;
}

[[noreturn]] void fail(const std::string& from, const std::string& path,
                       const std::string& expected, const YAML::Node& n) {
  throw ConfigError(
      path, fmt::format("{}: expected {}, found {}", source_of(from, path), expected, describe(n)));
}

double number(const YAML::Node& n, const std::string& from, const std::string& path,
              const std::string& expected) {
  if (!n.IsScalar()) fail(from, path, expected, n);
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v)) fail(from, path, expected, n);
  if (!std::isfinite(v)) fail(from, path, "a finite number", n);
  return v;
}

int integer(const YAML::Node& n, const std::string& from, const std::string& path) {
  const double v = number(n, from, path, "an integer");
  if (v != std::floor(v) || std::abs(v) > 1e9) fail(from, path, "an integer", n);
  return static_cast<int>(v);
}

// A matrix given as its rows (n[0] is a list): rows × cols, every row of the same length.
Mat matrix_rows(const YAML::Node& n, const std::string& from, const std::string& p) {
  detail::check_list_length(n[0].size(), limits::kDimension, p, from, "columns");
  const auto rows = static_cast<Eigen::Index>(n.size());
  const auto cols = static_cast<Eigen::Index>(n[0].size());
  Mat m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const YAML::Node row = n[static_cast<std::size_t>(i)];
    if (!row.IsSequence() || static_cast<Eigen::Index>(row.size()) != cols) {
      fail(from, fmt::format("{}[{}]", p, i), fmt::format("a row of {} numbers", cols), row);
    }
    for (Eigen::Index j = 0; j < cols; ++j) {
      m(i, j) = number(row[static_cast<std::size_t>(j)], from, fmt::format("{}[{}][{}]", p, i, j),
                       "a number");
    }
  }
  return m;
}

// One entry of `faults`: a mapping with `type` and `at` required.
Config::Fault read_fault(const YAML::Node& f, const std::string& fp, const std::string& from) {
  const std::string types = choice_list<Config::Fault::Type>();
  if (!f.IsMap()) fail(from, fp, "a mapping {type: ..., joint: ..., at: ...}", f);
  Config::Fault fault;
  for (auto it = f.begin(); it != f.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
    const std::string kp = fp + "." + key;
    const YAML::Node v = it->second;
    if (key == "type") {
      if (!v.IsScalar() || !from_string(v.Scalar(), fault.type)) fail(from, kp, types, v);
    } else if (key == "joint" || key == "seed") {
      (key == "joint" ? fault.joint : fault.seed) = integer(v, from, kp);
    } else if (key == "at") {
      fault.at = number(v, from, kp, "a time in seconds");
    } else if (key == "duration") {
      fault.duration = number(v, from, kp, "a duration in seconds");
    } else if (key == "magnitude") {
      fault.magnitude = number(v, from, kp, "a number [rad]");
    } else if (key == "std") {
      fault.stddev = number(v, from, kp, "a number [rad]");
    } else {
      throw ConfigError(kp, fmt::format("{}: {}: unknown fault key (expected type, joint, at, "
                                        "duration, magnitude, std, seed)",
                                        from, kp));
    }
  }
  // Required keys: a missing one is named as missing, not as the mapping it is missing from.
  for (const auto& [key, expected] :
       {std::pair{"type", types}, {"at", std::string("the start time in seconds")}}) {
    if (!f[key]) {
      const std::string kp = fp + "." + key;
      throw ConfigError(kp,
                        fmt::format("{}: missing (expected {})", source_of(from, kp), expected));
    }
  }
  return fault;
}

// One configuration file (or text): its tree, its name in messages, its folder (empty: none).
// Counts the documents of a YAML text and notes where the second one starts.
class DocumentStarts : public YAML::EventHandler {
 public:
  int count = 0;
  YAML::Mark second;
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++count == 2) second = mark;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The one YAML document of `text` (null if it has none). yaml-cpp's Load reads the first
// document and drops the others without a word: a second one (after a `---` line) is refused
// instead, `refuse(line, after_marker)` called with the line (1-based) it starts on and whether
// a `---` starts it (false: text after the end of the first document that yaml-cpp reads as
// further documents, such as ` [a, b], b]`). The documents are counted with the event parser,
// at most two: yaml-cpp's LoadAll never ends on such text (it finds one empty document after
// another without consuming any input). Throws yaml-cpp's exceptions.
template <class Refuse>
YAML::Node load_one_document(const std::string& text, Refuse&& refuse) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts starts;
  while (starts.count < 2 && parser.HandleNextDocument(starts)) {
  }
  if (starts.count >= 2) {
    const auto pos = static_cast<std::size_t>(std::max(starts.second.pos, 0));
    refuse(starts.second.line + 1, text.compare(pos, 3, "---") == 0);
  }
  return YAML::Load(text);
}

// All the configuration input of one reading (every file and every --set value together) is
// bounded, not only each piece: many pieces within their own bounds could still exhaust memory.
// The values together are bounded as one file's are (so the trees held at once take no more
// than two of the largest file's), the text by kConfigTotalBytes.
class TotalInput {
 public:
  // Counts `bytes` more of text from `origin` (a file, "--set key", "text").
  void add_text(std::size_t bytes, const std::string& origin) {
    bytes_ += bytes;
    if (bytes_ <= limits::kConfigTotalBytes) return;
    throw ConfigError("", fmt::format("{}: the configuration files and --set values given "
                                      "together reach {} bytes with this one; at most {} bytes "
                                      "({} MiB) in all",
                                      origin, bytes_, limits::kConfigTotalBytes,
                                      limits::kConfigTotalBytes >> 20));
  }
  // Counts the text of the `--set` values.
  void add_text(const std::vector<std::string>& overrides) {
    for (const std::string& o : overrides) add_text(o.size(), "--set " + o.substr(0, o.find('=')));
  }
  // Counts the `nodes` YAML values of `origin`'s tree (aliases expanded).
  void add_nodes(std::size_t nodes, const std::string& origin) {
    nodes_ += nodes;
    if (nodes_ <= limits::kConfigNodes) return;
    throw ConfigError("", fmt::format("{}: the configuration files and --set values given "
                                      "together reach {} YAML values with this one; at most {} "
                                      "in all (as in one file)",
                                      origin, nodes_, limits::kConfigNodes));
  }

 private:
  std::size_t bytes_ = 0, nodes_ = 0;
};

struct Layer {
  YAML::Node root;
  std::string origin;
  std::string base_dir;
};

// Reads values from YAML trees, each later one overriding the earlier ones key by key, then from
// `--set` overrides (which win).
struct Reader {
  std::vector<Layer> layers;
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
    const Layer* layer = layer_of(path, out);
    if (!layer) return false;
    from = where(layer->origin, out);
    return true;
  }

  // The last layer that sets `path` (its node in `out`), or null.
  const Layer* layer_of(const std::string& path, YAML::Node& out) const {
    const std::vector<std::string> segs = detail::split_path(path);
    for (auto it = layers.rbegin(); it != layers.rend(); ++it) {
      if (!it->root.IsDefined() || it->root.IsNull()) continue;
      const YAML::Node n = lookup(it->root, segs, 0);
      if (!n.IsDefined()) continue;
      out = n;
      return &*it;
    }
    return nullptr;
  }

  void field(const std::string& p, double& x, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (find(p, n, from)) x = number(n, from, p, "a number");
  }
  void field(const std::string& p, int& x, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (find(p, n, from)) x = integer(n, from, p);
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
  // A vector: a list of numbers; [] leaves it empty (derived from the robot).
  void field(const std::string& p, Vec& x, Size, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (!find(p, n, from)) return;
    if (!n.IsSequence()) fail(from, p, "a list of numbers, e.g. [1.0, 2.0]", n);
    detail::check_list_length(n.size(), limits::kDimension, p, from, "values");
    Vec v(static_cast<Eigen::Index>(n.size()));
    for (std::size_t i = 0; i < n.size(); ++i) {
      v[static_cast<Eigen::Index>(i)] = number(n[i], from, fmt::format("{}[{}]", p, i), "a number");
    }
    x = v;
  }
  // A matrix: its diagonal or its rows; [] leaves it empty (derived from the robot).
  void field(const std::string& p, Mat& x, Size, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (!find(p, n, from)) return;
    if (!n.IsSequence()) {
      fail(from, p, "a list of numbers (the diagonal) or a list of rows, e.g. [[1, 0], [0, 1]]", n);
    }
    // Sizes are checked before anything is allocated (a diagonal list is a rows x rows matrix).
    detail::check_list_length(n.size(), limits::kDimension, p, from, "rows (or diagonal values)");
    if (n.size() == 0) {
      x = Mat();
    } else if (n[0].IsSequence()) {
      x = matrix_rows(n, from, p);
    } else {
      Vec d(static_cast<Eigen::Index>(n.size()));
      for (Eigen::Index i = 0; i < d.size(); ++i) {
        d[i] =
            number(n[static_cast<std::size_t>(i)], from, fmt::format("{}[{}]", p, i), "a number");
      }
      x = d.asDiagonal();
    }
  }
  void field(const std::string& p, std::vector<Config::Fault>& x, const char*, const char*) {
    YAML::Node n;
    std::string from;
    if (!find(p, n, from)) return;
    if (n.IsNull()) {
      x.clear();
      return;
    }
    if (!n.IsSequence())
      fail(from, p, "a list of faults, e.g. [{type: nan, joint: 1, at: 2.0}]", n);
    detail::check_list_length(n.size(), limits::kFaults, p, from, "faults");
    std::vector<Config::Fault> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      out.push_back(read_fault(n[i], fmt::format("{}[{}]", p, i), from));
    }
    x = out;
  }
  template <class E>
  void choice(const std::string& p, E& x, const char*) {
    YAML::Node n;
    std::string from;
    if (!find(p, n, from)) return;
    if (!n.IsScalar() || !from_string(n.Scalar(), x))
      fail(from, p, "one of " + choice_list<E>(), n);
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

// The dotted paths of the keys (leaves) and of the sections that hold them.
struct KnownPaths {
  std::vector<ConfigKey> keys;
  std::set<std::string> leaves, sections;
  KnownPaths() : keys(config_keys()) {
    for (const auto& k : keys) {
      leaves.insert(k.path);
      const auto segs = detail::split_path(k.path);
      std::string s;
      for (std::size_t i = 0; i + 1 < segs.size(); ++i) {
        s += (i ? "." : "") + segs[i];
        sections.insert(s);
      }
    }
  }
};

// Rejects any key in the tree that the configuration does not have.
void check_unknown(const YAML::Node& node, const std::string& prefix, const KnownPaths& known,
                   const std::string& origin) {
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar()) {
      throw ConfigError(prefix, fmt::format("{}: expected a key name, found {}",
                                            where(origin, it->first), describe(it->first)));
    }
    const std::string name = it->first.Scalar();
    const std::string path = prefix.empty() ? name : prefix + "." + name;
    if (!seen.insert(name).second) {
      // yaml-cpp would read the first and silently drop the second (other tools the reverse).
      throw ConfigError(path, fmt::format("{}: {}: given twice in the same mapping (merge the two)",
                                          where(origin, it->first), path));
    }
    if (name.find('.') != std::string::npos) {
      // A dotted name in a file would otherwise be silently ignored by the nested reader.
      throw ConfigError(path,
                        fmt::format("{}: {}: dotted key names are for --set; in a file, "
                                    "nest the sections ({}:\n  {}: ...)",
                                    where(origin, it->first), path, name.substr(0, name.find('.')),
                                    name.substr(name.find('.') + 1)));
    }
    if (known.leaves.count(path)) continue;
    if (known.sections.count(path)) {
      if (it->second.IsNull()) continue;  // a section whose keys are all commented out
      if (!it->second.IsMap()) {
        throw ConfigError(path, fmt::format("{}: {}: expected a mapping of keys, found {}",
                                            where(origin, it->second), path, describe(it->second)));
      }
      check_unknown(it->second, path, known, origin);
      continue;
    }
    throw ConfigError(path, fmt::format("{}: {}: unknown key (did you mean '{}'?)",
                                        where(origin, it->first), path, suggest(path, known.keys)));
  }
}

// One `--set key=value` into the reader's overrides.
void add_override(const std::string& o, const KnownPaths& known, Reader& reader,
                  TotalInput& total) {
  const auto eq = o.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("", fmt::format("--set '{}': expected key=value, e.g. "
                                      "simulation.duration=10",
                                      o));
  }
  const std::string key = o.substr(0, eq);
  const std::string value = o.substr(eq + 1);
  if (!known.leaves.count(key)) {
    throw ConfigError(key, fmt::format("--set {}: unknown key (did you mean '{}'?)", key,
                                       suggest(key, known.keys)));
  }
  detail::check_text_size(value, "--set " + key);
  YAML::Node v;
  try {
    v = load_one_document(value, [&](int line, bool after_marker) {
      if (!after_marker) {
        throw ConfigError(key, fmt::format("--set {}: malformed YAML: text after the end of the "
                                           "value (line {})",
                                           key, line));
      }
      throw ConfigError(key, fmt::format("--set {}: the value has a second YAML document (line "
                                         "{}, after '---'); a value is one YAML document",
                                         key, line));
    });
  } catch (const ConfigError&) {
    throw;
  } catch (const YAML::DeepRecursion&) {
    throw ConfigError(key, fmt::format("--set {}: value nested deeper than {} levels", key,
                                       limits::kConfigDepth));
  } catch (const YAML::Exception& e) {
    throw ConfigError(
        key, fmt::format("--set {}: value '{}' is not valid YAML ({})", key, value, e.msg));
  }
  total.add_nodes(detail::check_tree_size(v, "--set " + key), "--set " + key);
  reader.overrides[key] = {v, "--set"};
}

// A relative file path (plant.model_file, robot.urdf) is relative to the configuration file that
// names it — the last of several that sets the key — (to the working directory for --set and for
// text without a file) and is stored absolute, so that the config.yaml written next to the
// results repeats the run from any folder.
void make_path_absolute(std::string& file, const char* key, const Reader& reader) {
  if (file.empty()) return;
  std::filesystem::path f(file);
  if (f.is_relative()) {
    YAML::Node n;
    const Layer* layer = reader.layer_of(key, n);
    const bool from_file = layer && !layer->base_dir.empty() && !reader.overrides.count(key);
    f = std::filesystem::absolute(from_file ? std::filesystem::path(layer->base_dir) / f : f);
  }
  file = f.lexically_normal().string();
}

// The layers in order (each layer's base_dir: the folder of its file; empty: none, the working
// directory), then the overrides.
Config read(const std::vector<Layer>& layers, const std::vector<std::string>& overrides,
            TotalInput& total) {
  const KnownPaths known;
  for (const Layer& l : layers) {
    if (!l.root.IsDefined() || l.root.IsNull()) continue;
    if (!l.root.IsMap()) {
      throw ConfigError("", fmt::format("{}: expected a mapping of configuration keys, found {}",
                                        where(l.origin, l.root), describe(l.root)));
    }
    check_unknown(l.root, "", known, l.origin);
  }
  Reader reader;
  reader.layers = layers;
  for (const auto& o : overrides) add_override(o, known, reader, total);
  Config c;
  detail::visit(c, reader);
  make_path_absolute(c.plant.model_file, "plant.model_file", reader);
  make_path_absolute(c.robot.urdf, "robot.urdf", reader);
  try {
    // The robot first (robot.*), then every key it sizes: empty ones from its defaults.
    const Robot robot = make_robot(c);
    resolve(c, robot);
    detail::validate(c, detail::dims_of(robot));
  } catch (const ConfigError& e) {
    // Name where the offending value came from: "file:line:col: key: ..." or "--set key: ...".
    YAML::Node n;
    std::string from;
    if (e.key().empty() || !reader.find(e.key(), n, from)) throw;
    throw ConfigError(e.key(), (from == "--set" ? "--set " : from + ": ") + e.what());
  }
  return c;
}

Layer parse_layer(const std::string& yaml_text, const std::string& origin,
                  const std::string& base_dir, TotalInput& total) {
  detail::check_text_size(yaml_text, origin);
  YAML::Node root;
  try {
    root = load_one_document(yaml_text, [&](int line, bool after_marker) {
      if (!after_marker) {
        throw ConfigError("", fmt::format("{}:{}: malformed YAML: text after the end of the "
                                          "document",
                                          origin, line));
      }
      throw ConfigError("", fmt::format("{}:{}: a second YAML document (after '---'); a "
                                        "configuration file is one document (merge them, or "
                                        "give each as a file of its own)",
                                        origin, line));
    });
  } catch (const ConfigError&) {
    throw;
  } catch (const YAML::DeepRecursion& e) {  // yaml-cpp's own bound, far above ours
    throw ConfigError("", fmt::format("{}:{}:{}: nested deeper than {} levels", origin,
                                      e.mark.line + 1, e.mark.column + 1, limits::kConfigDepth));
  } catch (const YAML::ParserException& e) {
    throw ConfigError("", fmt::format("{}:{}:{}: malformed YAML: {}", origin, e.mark.line + 1,
                                      e.mark.column + 1, e.msg));
  }
  total.add_nodes(detail::check_tree_size(root, origin), origin);
  return {root, origin, base_dir};
}

}  // namespace

Config parse_config(const std::string& yaml_text, const std::vector<std::string>& overrides,
                    const std::string& origin) {
  TotalInput total;
  total.add_text(overrides);
  total.add_text(yaml_text.size(), origin);
  return read({parse_layer(yaml_text, origin, "", total)}, overrides, total);
}

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  return load_config(path.empty() ? std::vector<std::string>{} : std::vector<std::string>{path},
                     overrides);
}

Config load_config(const std::vector<std::string>& paths,
                   const std::vector<std::string>& overrides) {
  if (paths.size() > limits::kConfigFiles) {
    throw ConfigError("", fmt::format("{} configuration files; at most {} together (merge "
                                      "some of them)",
                                      paths.size(), limits::kConfigFiles));
  }
  TotalInput total;
  total.add_text(overrides);
  std::vector<Layer> layers;
  for (const std::string& path : paths) {
    const std::string text = detail::read_config_file(path);
    total.add_text(text.size(), printable_name(path));
    const std::string dir = std::filesystem::path(path).parent_path().string();
    layers.push_back(parse_layer(text, printable_name(path), dir.empty() ? "." : dir, total));
  }
  return read(layers, overrides, total);
}

}  // namespace cadapt
