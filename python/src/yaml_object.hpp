#pragma once
// YAML documents (as the library writes them: to_yaml, identified.yaml, excitation.yaml) as
// Python objects.

#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

namespace cadapt::python {

namespace py = pybind11;

/// A configuration or a fragment of one (to_yaml, identified.yaml, excitation.yaml): maps become
/// dicts, sequences lists, null None. The value of a string key (config_keys) is str whatever it
/// looks like: a scenario named `1e3`, `0x10` or `true` stays that name, not 1000.0, 16 or True
/// (the writer quotes no such string). The other scalars: quoted ones str, plain ones bool, int,
/// float (.nan, .inf too) or str.
py::object config_from_yaml(const YAML::Node& node);

}  // namespace cadapt::python
