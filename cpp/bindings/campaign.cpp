// seaic._core.run_episode: the C++ closed-loop episode runner behind seaic.campaign.
#include <cmath>
#include <type_traits>

#include "bindings.hpp"
#include "fields.hpp"
#include "seaic/sim/campaign.hpp"

namespace seaic_py {
namespace {

// One spec field from its dict value, by the field's type (the fields: seaic::for_each_spec_field).
void read(py::handle v, const char* name, double& field) {
  // None is the field's own "none" where it has one (a NaN default: stop_time, resume_time)
  if (v.is_none() && std::isnan(field)) return;
  field = as_real(v, name);
}
void read(py::handle v, const char* name, int& field) {
  const double x = as_real(v, name);
  if (!(std::abs(x) <= 1e9) || x != std::round(x)) throw seaic::InvalidParameter(name, "expected an integer");
  field = static_cast<int>(x);
}
void read(py::handle v, const char*, std::uint64_t& field) {
  field = v.cast<std::uint64_t>();
}
void read(py::handle v, const char* name, bool& field) {
  field = as_bool(v, name);
}
void read(py::handle v, const char* name, Eigen::VectorXd& field) {
  // None: empty (qd0: at rest; coulomb, viscous: none; q0: refused by validate, which names it)
  field = v.is_none() ? Eigen::VectorXd() : any_vector(v, name);
}
void read(py::handle v, const char* name, Eigen::Vector3d& field) {
  field = Vector(v, 3, name).map();
}
void read(py::handle v, const char* name, std::vector<double>& field) {
  const Eigen::VectorXd t = any_vector(v, name);
  field.assign(t.data(), t.data() + t.size());
}
void read(py::handle v, const char* name, std::vector<Eigen::Matrix4d>& field) {
  FloatArray a = as_float_array(v, name);
  if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
    throw seaic::InvalidParameter(name, "expected shape (k, 4, 4), got " + shape_of(a));
  field.clear();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) field.emplace_back(Eigen::Map<const RowMatrix>(a.data(i, 0, 0), 4, 4));
}
void read(py::handle v, const char* name, std::vector<seaic::Push>& field) {
  FloatArray a = as_float_array(v, name);
  field.clear();
  if (a.size() == 0) return;
  if (a.ndim() != 2 || a.shape(1) != 5)
    throw seaic::InvalidParameter(name, "expected rows [start, end, fx, fy, fz], got " + shape_of(a));
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    field.push_back({*a.data(i, 0), *a.data(i, 1), Eigen::Vector3d(*a.data(i, 2), *a.data(i, 3), *a.data(i, 4))});
}
void read(py::handle v, const char* name, std::optional<seaic::Payload>& field) {
  if (v.is_none()) return field.reset();
  if (!py::isinstance<seaic::Payload>(v)) throw py::type_error(std::string(name) + ": expected a seaic.Payload");
  field = v.cast<seaic::Payload>();
}

seaic::EpisodeSpec spec_from(const seaic::ControllerParams& params, const py::dict& d) {
  seaic::EpisodeSpec s;
  for (auto item : d) {
    const std::string key = py::str(item.first);
    bool known = false;
    seaic::for_each_spec_field(s, [&](const char* name, auto&) { known |= key == name; });
    if (!known) throw seaic::InvalidParameter(key, "is not a field of an episode spec");
  }
  s.params = params;
  seaic::for_each_spec_field(s, [&d](const char* name, auto& field) {
    if (d.contains(name)) read(d[name], name, field);
  });
  return s;
}

py::dict result_dict(const seaic::EpisodeResult& r) {
  py::dict d;
  seaic::for_each_result_field(r, [&d](const char* name, const auto& value, seaic::Reported reported) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, double>) {
      // None where the function was off (a NaN would make two equal results compare unequal)
      d[name] = reported == seaic::Reported::none_if_nan && std::isnan(value) ? py::none() : py::cast(value);
    } else {
      d[name] = value;
    }
  });
  return d;
}

struct Inputs {
  seaic::EpisodeSpec spec;
  const seaic::RobotModel* plant;
};

Inputs inputs(const PyRobotModel& model, py::handle params, const py::dict& spec, const py::object& plant) {
  seaic::ControllerParams p;
  if (py::isinstance<seaic::ControllerParams>(params))
    p = params.cast<seaic::ControllerParams>();
  else if (py::isinstance<Snapshot<seaic::ControllerParams>>(params))
    p = params.cast<Snapshot<seaic::ControllerParams>>().value;
  else
    throw py::type_error("params: expected a seaic.ControllerParams");
  Inputs in{spec_from(p, spec), model.model.get()};
  if (!plant.is_none()) in.plant = plant.cast<const PyRobotModel&>().model.get();
  return in;
}

template <typename T>
py::array_t<T> rows(const std::vector<T>& v, std::size_t n, std::vector<py::ssize_t> shape) {
  shape.insert(shape.begin(), static_cast<py::ssize_t>(n));
  py::array_t<T> a(shape);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::dict trace_dict(const seaic::EpisodeTrace& t) {
  const std::size_t n = t.time.size();
  const auto dof = static_cast<py::ssize_t>(t.dof);
  py::dict d;
  d["time"] = rows(t.time, n, {});
  for (auto [name, v] : {std::pair{"q", &t.q}, {"qd", &t.qd}, {"torque", &t.torque}, {"tank_energy", &t.tank_energy}})
    d[name] = rows(*v, n, {dof});
  // column-major 4x4 per row: read back as the transposes of row-major ones
  py::array_t<double> H = rows(t.reference, n, {4, 4});
  d["reference"] = H.attr("transpose")(0, 2, 1).attr("copy")();
  d["tip_force"] = rows(t.tip_force, n, {3});
  for (auto [name, v] : {std::pair{"total_energy", &t.total_energy},
                         {"kinetic_energy", &t.kinetic_energy},
                         {"potential_energy", &t.potential_energy},
                         {"controller_power", &t.controller_power},
                         {"delivered_power", &t.delivered_power},
                         {"energy_scale", &t.energy_scale},
                         {"damping_scale", &t.damping_scale},
                         {"total_tank_energy", &t.total_tank_energy},
                         {"total_tank_deficit", &t.total_tank_deficit},
                         {"position_error", &t.position_error}})
    d[name] = rows(*v, n, {});
  for (auto [name, v] : {std::pair{"fault", &t.fault},
                         {"dropped", &t.dropped},
                         {"contact", &t.contact},
                         {"protective_stop", &t.protective_stop},
                         {"energy_limit_active", &t.energy_limit_active},
                         {"power_limit_active", &t.power_limit_active}})
    d[name] = rows(*v, n, {}).attr("astype")("bool");
  return d;
}

}  // namespace

void bind_campaign(py::module_& m) {
  m.def(
      "episode_result_fields",
      [] {
        py::list names;
        seaic::EpisodeResult r;
        seaic::for_each_result_field(r,
                                     [&names](const char* name, const auto&, seaic::Reported) { names.append(name); });
        return names;
      },
      "The result row's fields in order (seaic.campaign.COLUMNS without the episode id and the plant's columns).");
  m.def(
      "episode_spec_fields",
      [] {
        py::list names;
        seaic::EpisodeSpec s;
        seaic::for_each_spec_field(s, [&names](const char* name, auto&) { names.append(name); });
        return names;
      },
      "The episode spec's fields (the keys of run_episode's spec dict) in order.");
  m.def(
      "run_episode",
      [](const PyRobotModel& model, py::handle params, const py::dict& spec, py::object plant) {
        const Inputs in = inputs(model, params, spec, plant);
        seaic::EpisodeResult r;
        {
          py::gil_scoped_release release;  // the episode is pure C++: other Python threads may run
          r = seaic::run_episode(*model.model, in.spec, *in.plant);
        }
        return result_dict(r);
      },
      py::arg("model"), py::arg("params"), py::arg("spec"), py::arg("plant") = py::none(),
      "Runs one closed-loop episode in C++ (the plant: `plant`'s dynamics, or the model's own; the controller, the "
      "independent monitor) and returns its maxima as a dict (seaic.campaign.run_episode builds the spec).");
  m.def(
      "run_episode_trace",
      [](const PyRobotModel& model, py::handle params, const py::dict& spec, py::object plant) {
        const Inputs in = inputs(model, params, spec, plant);
        seaic::EpisodeResult r;
        seaic::EpisodeTrace trace;
        {
          py::gil_scoped_release release;
          r = seaic::run_episode(*model.model, in.spec, *in.plant, trace);
        }
        return py::make_tuple(result_dict(r), trace_dict(trace));
      },
      py::arg("model"), py::arg("params"), py::arg("spec"), py::arg("plant") = py::none(),
      "run_episode, and every period's state as a dict of arrays (time; q, qd, torque, tank_energy (N, n); reference "
      "(N, 4, 4); tip_force (N, 3); the telemetry's energies, powers, scales and flags (N,)): (result, trace).");
}

}  // namespace seaic_py
