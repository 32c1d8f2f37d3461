#pragma once
// YAML documents (as the library writes them: to_yaml, identified.yaml, excitation.yaml) as
// Python objects.

#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

namespace cadapt::python {

namespace py = pybind11;

/// Maps become dicts, sequences lists; quoted scalars stay str, plain ones become bool, int,
/// float (.nan, .inf too) or str; null None.
py::object from_yaml(const YAML::Node& node);

}  // namespace cadapt::python
