// YAML as Python objects (yaml_object.hpp).

#include "yaml_object.hpp"

#include <set>
#include <string>

#include "cadapt/config/config.hpp"

namespace cadapt::python {
namespace {

// A plain scalar as YAML would type it: bool, int, float, or str.
py::object guess_scalar(const YAML::Node& node) {
  const std::string s = node.Scalar();
  if (node.Tag() == "!") return py::str(s);  // quoted
  if (s == "true") return py::bool_(true);
  if (s == "false") return py::bool_(false);
  long i = 0;
  if (YAML::convert<long>::decode(node, i) && s.find_first_of(".eE") == std::string::npos) {
    return py::int_(i);
  }
  double x = 0.0;
  if (YAML::convert<double>::decode(node, x)) return py::float_(x);
  return py::str(s);
}

// `strings`: the paths whose scalars stay str (a list's items are at "<list path>[]").
py::object convert(const YAML::Node& node, const std::set<std::string>& strings,
                   const std::string& path) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      py::dict d;
      for (const auto& kv : node) {
        const std::string key = kv.first.as<std::string>();
        d[py::str(key)] = convert(kv.second, strings, path.empty() ? key : path + "." + key);
      }
      return d;
    }
    case YAML::NodeType::Sequence: {
      py::list l;
      for (const auto& item : node) l.append(convert(item, strings, path + "[]"));
      return l;
    }
    case YAML::NodeType::Scalar:
      if (strings.count(path)) return py::str(node.Scalar());
      return guess_scalar(node);
    default:
      return py::none();
  }
}

// The configuration's string keys (config_keys: choices and free strings) and the string key of
// a fault.
const std::set<std::string>& string_paths() {
  static const std::set<std::string> paths = [] {
    std::set<std::string> p{"faults[].type"};
    for (const ConfigKey& k : config_keys()) {
      if (k.type == "string") p.insert(k.path);
    }
    return p;
  }();
  return paths;
}

}  // namespace

py::object config_from_yaml(const YAML::Node& node) { return convert(node, string_paths(), ""); }

}  // namespace cadapt::python
