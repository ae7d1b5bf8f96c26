// seaic._core: the Python bindings. Thin: every computation is the C++ library's; these files only convert
// numpy arrays to Eigen views (zero copy for float64), check types and shapes, and map errors.
#include "bindings.hpp"
#include "seaic/model/lwr4.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "seaic core: robot model, spatial spring, safety- and energy-aware impedance controller, monitor";
  seaic_py::bind_errors(m);
  seaic_py::bind_iso15066(m);
  seaic_py::bind_robot_model(m);
  seaic_py::bind_spring(m);
  seaic_py::bind_params(m);
  seaic_py::bind_telemetry(m);
  seaic_py::bind_controller(m);
  seaic_py::bind_one_dof(m);
  seaic_py::bind_monitor(m);
  seaic_py::bind_invariants(m);
  seaic_py::bind_campaign(m);
  // The LWR 4+ figures of include/seaic/lwr4.hpp: one source for C++ and Python (seaic.robots).
  m.attr("LWR4_BASE_LINK") = seaic::lwr4::base_link;
  m.attr("LWR4_TIP_LINK") = seaic::lwr4::tip_link;
  m.def("lwr4_drive_inertia", &seaic::lwr4::drive_inertia,
        "The LWR 4+ drives' reflected rotor inertia, joints 1-7, kg m^2 (Jubien, Gautier, Janot 2014).");
  m.def("lwr4_elbow_low", &seaic::lwr4::elbow_low,
        "The LWR 4+'s well-conditioned elbow-low solution of reference (30) at y = 0, rad.");
  m.def("lwr4_paper_reference", &seaic::lwr4::paper_reference, pybind11::arg("t"),
        "H_v^0(t) of the paper's eq. (30), 4x4: p = [-0.6, 0.3 sin(2 pi t / 4), 0.6] m, R = R_y(-90 deg).");
}
