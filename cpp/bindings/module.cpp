// seaic._core: the Python bindings. Thin: every computation is the C++ library's; these files only convert
// numpy arrays to Eigen views (zero copy for float64), check types and shapes, and map errors.
#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "seaic core: robot model, spatial spring, safety- and energy-aware impedance controller, monitor";
  seaic_py::bind_errors(m);
  seaic_py::bind_robot_model(m);
  seaic_py::bind_spring(m);
  seaic_py::bind_params(m);
  seaic_py::bind_telemetry(m);
  seaic_py::bind_controller(m);
  seaic_py::bind_one_dof(m);
  seaic_py::bind_monitor(m);
}
