// YAML as Python objects (yaml_object.hpp).

#include "yaml_object.hpp"

#include <string>

namespace cadapt::python {

py::object from_yaml(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      py::dict d;
      for (const auto& kv : node) d[py::str(kv.first.as<std::string>())] = from_yaml(kv.second);
      return d;
    }
    case YAML::NodeType::Sequence: {
      py::list l;
      for (const auto& item : node) l.append(from_yaml(item));
      return l;
    }
    case YAML::NodeType::Scalar: {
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
    default:
      return py::none();
  }
}

}  // namespace cadapt::python
