// seaic._core: the Python bindings. Thin: every computation is the C++ library's; this file only
// converts numpy arrays to Eigen views (no element-by-element copies), checks shapes and maps errors.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>

#include "bindings.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "seaic core: robot model, spatial spring, safety- and energy-aware impedance controller";

  // Exception types: seaic.Error (RuntimeError), seaic.ModelError and seaic.InvalidParameterError
  // (both ValueError; the latter carries the field name in `.parameter`); missing files raise the
  // built-in FileNotFoundError.
  PYBIND11_CONSTINIT static py::gil_safe_call_once_and_store<py::object> error_type, model_error_type, param_error_type;
  error_type.call_once_and_store_result([&]() { return py::exception<seaic::Error>(m, "Error", PyExc_RuntimeError); });
  model_error_type.call_once_and_store_result(
      [&]() { return py::exception<seaic::ModelError>(m, "ModelError", PyExc_ValueError); });
  param_error_type.call_once_and_store_result(
      [&]() { return py::exception<seaic::InvalidParameter>(m, "InvalidParameterError", PyExc_ValueError); });
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const seaic::FileNotFoundError& e) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    } catch (const seaic::InvalidParameter& e) {
      py::object type = param_error_type.get_stored();
      py::object instance = type(e.what());
      instance.attr("parameter") = e.parameter();
      PyErr_SetObject(type.ptr(), instance.ptr());
    } catch (const seaic::ModelError& e) {
      PyErr_SetString(model_error_type.get_stored().ptr(), e.what());
    } catch (const seaic::Error& e) {
      PyErr_SetString(error_type.get_stored().ptr(), e.what());
    }
  });

  seaic_py::bind_robot_model(m);
  seaic_py::bind_controller(m);
}
