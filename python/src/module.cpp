// The extension module mmca._mmca; mmca/__init__.py is its Python face.
#include "convert.hpp"
#include "mmca/ir/ir_json.hpp"

PYBIND11_MODULE(_mmca, m) {
  namespace py = pybind11;
  m.doc() = "MMCA: compile, verify and run hybrid-automaton specs; the Puma560/XR4000 models.";
  py::register_exception<mmca::ir::IrFormatError>(m, "IrFormatError", PyExc_ValueError);
  mmca::python::bind_diagnostics(m);
  mmca::python::bind_program(m);
  mmca::python::bind_run(m);
  mmca::python::bind_analyses(m);
  py::module_ robot = m.def_submodule("robot", "The Puma 560 arm (numpy arrays, SI units).");
  mmca::python::bind_robot(robot);
}
