// seaic._core: ISO/TS 15066 body regions and limits (seaic/iso15066.hpp); the Python API is seaic.iso15066.
#include "seaic/safety/iso15066.hpp"

#include <string>

#include "bindings.hpp"

namespace seaic_py {

namespace iso = seaic::iso15066;

namespace {

iso::ContactType contact_of(const std::string& contact) {
  if (contact == "transient") return iso::ContactType::transient;
  if (contact == "quasi_static") return iso::ContactType::quasi_static;
  throw seaic::InvalidParameter("contact", "'" + contact + "' is not 'transient' or 'quasi_static'");
}

std::vector<iso::BodyRegion> table_or_default(const std::optional<std::vector<iso::BodyRegion>>& table) {
  return table ? *table : iso::table();
}

}  // namespace

void bind_iso15066(py::module_& m) {
  py::class_<iso::BodyRegion>(m, "BodyRegion", R"doc(
One body region of ISO/TS 15066 (Annex A): permissible quasi-static pressure p_qs (N/cm^2) and force F_qs (N),
effective spring constant k (N/mm), effective mass m_H (kg), and the factor of the permissible transient
force over F_qs (2; 1 where transient contact is not permitted). Immutable; picklable.)doc")
      .def(py::init([](const std::string& name, Real p_qs, Real F_qs, Real k, Real m_H, Real factor) {
             return iso::BodyRegion::make(name, as_real(p_qs.obj, "p_qs"), as_real(F_qs.obj, "F_qs"),
                                          as_real(k.obj, "k"), as_real(m_H.obj, "m_H"),
                                          as_real(factor.obj, "transient_factor"));
           }),
           py::arg("name"), py::kw_only(), py::arg("p_qs"), py::arg("F_qs"), py::arg("k"), py::arg("m_H"),
           py::arg("transient_factor") = py::float_(2.0))
      .def_property_readonly("name", [](const iso::BodyRegion& r) { return std::string(r.name_view()); })
      .def_readonly("p_qs", &iso::BodyRegion::p_qs, "N/cm^2")
      .def_readonly("F_qs", &iso::BodyRegion::F_qs, "N")
      .def_readonly("k", &iso::BodyRegion::k, "N/mm")
      .def_readonly("m_H", &iso::BodyRegion::m_H, "kg")
      .def_readonly("transient_factor", &iso::BodyRegion::transient_factor)
      .def(py::pickle(
          [](const iso::BodyRegion& r) {
            return py::make_tuple(std::string(r.name_view()), r.p_qs, r.F_qs, r.k, r.m_H, r.transient_factor);
          },
          [](const py::tuple& t) {
            return iso::BodyRegion::make(t[0].cast<std::string>(), t[1].cast<double>(), t[2].cast<double>(),
                                         t[3].cast<double>(), t[4].cast<double>(), t[5].cast<double>());
          }))
      .def("__eq__",
           [](const iso::BodyRegion& a, const py::object& other) -> py::object {
             if (!py::isinstance<iso::BodyRegion>(other)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
             const auto& b = other.cast<const iso::BodyRegion&>();
             return py::bool_(a.name == b.name && a.p_qs == b.p_qs && a.F_qs == b.F_qs && a.k == b.k &&
                              a.m_H == b.m_H && a.transient_factor == b.transient_factor);
           })
      .def(
          "__hash__",
          [](const iso::BodyRegion& r) {
            return py::hash(py::make_tuple(std::string(r.name_view()), r.p_qs, r.F_qs, r.k, r.m_H, r.transient_factor));
          })
      .def("__repr__", [](const iso::BodyRegion& r) {
        return "<seaic.BodyRegion " + std::string(r.name_view()) + ": F_qs " + std::to_string(r.F_qs) + " N, k " +
               std::to_string(r.k) + " N/mm, m_H " + std::to_string(r.m_H) + " kg>";
      });

  using L = iso::Limits;
  py::class_<L>(m, "Iso15066Limits", "E_max and P_max suggested for one body region, and why (report).")
      .def_readonly("E_max", &L::E_max, "J")
      .def_readonly("P_max", &L::P_max, "W")
      .def_readonly("transient_energy_limit", &L::transient_energy_limit, "F_t^2 / (2k), J")
      .def_readonly("clamping_energy_limit", &L::clamping_energy_limit, "F_qs^2 / (2 k_max(K_t)), J")
      .def_readonly("clamping_force_bound", &L::clamping_force_bound, "sqrt(2 k_max E_max), N")
      .def_readonly("permissible_transient_force", &L::permissible_transient_force, "N")
      .def_readonly("permissible_quasi_static_force", &L::permissible_quasi_static_force, "N")
      .def_readonly("robot_effective_mass", &L::robot_effective_mass, "kg")
      .def_readonly("max_relative_speed", &L::max_relative_speed, "m/s")
      .def_readonly("speed_at_E_max", &L::speed_at_E_max, "m/s")
      .def_readonly("report", &L::report)
      .def("__str__", [](const L& l) { return l.report; });

  using Table = std::optional<std::vector<iso::BodyRegion>>;
  m.def("iso15066_table", &iso::table, "ISO/TS 15066:2016 Annex A's body regions (Tables A.2, A.3).");
  m.def(
      "iso15066_region",
      [](const std::string& name, const Table& table) { return iso::region(name, table_or_default(table)); },
      py::arg("name"), py::arg("table") = py::none(), "The region of that name (in table, default Annex A's).");
  m.def(
      "iso15066_transferred_energy_limit",
      [](const iso::BodyRegion& r, const std::string& contact) {
        return iso::transferred_energy_limit(r, contact_of(contact));
      },
      py::arg("region"), py::arg("contact") = "transient", "E = F^2 / (2k) at the permissible force, J.");
  m.def(
      "iso15066_permissible_force",
      [](const iso::BodyRegion& r, const std::string& contact) {
        return iso::permissible_force(r, contact_of(contact));
      },
      py::arg("region"), py::arg("contact") = "transient", "N.");
  m.def(
      "iso15066_max_relative_speed",
      [](const iso::BodyRegion& r, Real m_R) { return iso::max_relative_speed(r, as_real(m_R.obj, "m_R")); },
      py::arg("region"), py::arg("robot_effective_mass"), "F_t / sqrt(mu k), m/s.");
  m.def("iso15066_reduced_mass", &iso::reduced_mass, py::arg("region"), py::arg("robot_effective_mass"),
        "(1/m_H + 1/m_R)^-1, kg.");
  m.def("iso15066_contact_force", &iso::contact_force, py::arg("region"), py::arg("energy"), "sqrt(2 k E), N.");
  m.def(
      "iso15066_limits_for",
      [](const iso::BodyRegion& r, Real m_R, const ArrayLike& K_t, Real safety_factor, Real area) {
        return iso::limits_for(r, as_real(m_R.obj, "robot_effective_mass"), Matrix(K_t.obj, 3, 3, "K_t").map(),
                               as_real(safety_factor.obj, "safety_factor"), as_real(area.obj, "contact_area_cm2"));
      },
      py::arg("region"), py::arg("robot_effective_mass"), py::arg("K_t"), py::arg("safety_factor") = py::float_(0.5),
      py::arg("contact_area_cm2") = py::float_(0.0), "E_max and P_max for contacts with one body region.");
}

}  // namespace seaic_py
