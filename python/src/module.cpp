// The Python module cadapt._cadapt (the package cadapt re-exports it, python/cadapt/).

#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "cadapt/config/config.hpp"
#include "cadapt/io/checked_write.hpp"
#include "cadapt/model/urdf.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_cadapt, m) {
  m.doc() = "cadapt: composite adaptive control of robot manipulators with friction (C++ core)";
  m.attr("__version__") = CADAPT_VERSION;
  // Bad configuration: a ValueError with the CLI's message and the key (.key); an unusable
  // URDF: ValueError; a results folder that cannot be written: OSError.
  static PyObject* config_error =
      py::exception<cadapt::ConfigError>(m, "ConfigError", PyExc_ValueError).release().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cadapt::ConfigError& e) {
      py::object exc = py::reinterpret_borrow<py::object>(config_error)(e.what());
      exc.attr("key") = e.key();
      PyErr_SetObject(config_error, exc.ptr());
    } catch (const cadapt::UrdfError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const cadapt::OutputError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });
  cadapt::python::bind_models(m);
  cadapt::python::bind_control(m);
  cadapt::python::bind_plants(m);
  cadapt::python::bind_runs(m);
  cadapt::python::bind_ident(m);
  cadapt::python::bind_excite(m);
  cadapt::python::bind_sweep(m);
}
