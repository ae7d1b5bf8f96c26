// seaic._core.run_episode: the C++ closed-loop episode runner behind seaic.campaign.
#include <cmath>
#include <type_traits>

#include "bindings.hpp"
#include "fields.hpp"
#include "seaic/sim/campaign.hpp"

namespace seaic_py {
namespace {

const char* const kSpecKeys[] = {"q0",
                                 "qd0",
                                 "duration",
                                 "substeps",
                                 "reference_times",
                                 "reference_poses",
                                 "sway_amplitude",
                                 "sway_period",
                                 "pushes",
                                 "noise_q",
                                 "noise_qd",
                                 "drop_probability",
                                 "jitter",
                                 "coulomb",
                                 "viscous",
                                 "gravity",
                                 "noise_seed",
                                 "fault_power",
                                 "monitor",
                                 "plant_payload",
                                 "plant_gravity_exact",
                                 "plant_within_declared",
                                 "plant_not_heavier",
                                 "stop_time",
                                 "stop_category",
                                 "resume_time"};

seaic::EpisodeSpec spec_from(const seaic::ControllerParams& params, const py::dict& d) {
  for (auto item : d) {
    const std::string key = py::str(item.first);
    bool known = false;
    for (const char* k : kSpecKeys) known |= key == k;
    if (!known) throw seaic::InvalidParameter(key, "is not a field of an episode spec");
  }
  seaic::EpisodeSpec s;
  s.params = params;
  auto get = [&d](const char* k) { return d.contains(k) ? py::object(d[k]) : py::object(); };
  if (auto v = get("q0")) s.q0 = any_vector(v, "q0");
  if (auto v = get("qd0"); v && !v.is_none()) s.qd0 = any_vector(v, "qd0");
  if (auto v = get("duration")) s.duration = as_real(v, "duration");
  if (auto v = get("substeps")) s.substeps = static_cast<int>(as_real(v, "substeps"));
  if (auto v = get("reference_times")) {
    const Eigen::VectorXd t = any_vector(v, "reference_times");
    s.reference_times.assign(t.data(), t.data() + t.size());
  }
  if (auto v = get("reference_poses")) {
    FloatArray a = as_float_array(v, "reference_poses");
    if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
      throw seaic::InvalidParameter("reference_poses", "expected shape (k, 4, 4), got " + shape_of(a));
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
      s.reference_poses.emplace_back(Eigen::Map<const RowMatrix>(a.data(i, 0, 0), 4, 4));
  }
  if (auto v = get("sway_amplitude")) s.sway_amplitude = Vector(v, 3, "sway_amplitude").map();
  if (auto v = get("sway_period")) s.sway_period = as_real(v, "sway_period");
  if (auto v = get("pushes")) {
    FloatArray a = as_float_array(v, "pushes");
    if (a.size() != 0) {
      if (a.ndim() != 2 || a.shape(1) != 5)
        throw seaic::InvalidParameter("pushes", "expected rows [start, end, fx, fy, fz], got " + shape_of(a));
      for (py::ssize_t i = 0; i < a.shape(0); ++i)
        s.pushes.push_back(
            {*a.data(i, 0), *a.data(i, 1), Eigen::Vector3d(*a.data(i, 2), *a.data(i, 3), *a.data(i, 4))});
    }
  }
  if (auto v = get("noise_q")) s.noise_q = as_real(v, "noise_q");
  if (auto v = get("noise_qd")) s.noise_qd = as_real(v, "noise_qd");
  if (auto v = get("drop_probability")) s.drop_probability = as_real(v, "drop_probability");
  if (auto v = get("jitter")) s.jitter = as_real(v, "jitter");
  if (auto v = get("coulomb")) s.coulomb = any_vector(v, "coulomb");
  if (auto v = get("viscous")) s.viscous = any_vector(v, "viscous");
  if (auto v = get("gravity")) s.gravity = as_bool(v, "gravity");
  if (auto v = get("noise_seed")) s.noise_seed = v.cast<std::uint64_t>();
  if (auto v = get("fault_power")) s.fault_power = as_real(v, "fault_power");
  if (auto v = get("monitor")) s.monitor = as_bool(v, "monitor");
  if (auto v = get("plant_payload"); v && !v.is_none()) {
    if (!py::isinstance<seaic::Payload>(v)) throw py::type_error("plant_payload: expected a seaic.Payload");
    s.plant_payload = v.cast<seaic::Payload>();
  }
  if (auto v = get("plant_gravity_exact")) s.plant_gravity_exact = as_bool(v, "plant_gravity_exact");
  if (auto v = get("plant_within_declared")) s.plant_within_declared = as_bool(v, "plant_within_declared");
  if (auto v = get("plant_not_heavier")) s.plant_not_heavier = as_bool(v, "plant_not_heavier");
  if (auto v = get("stop_time"); v && !v.is_none()) s.stop_time = as_real(v, "stop_time");
  if (auto v = get("stop_category")) s.stop_category = static_cast<int>(as_real(v, "stop_category"));
  if (auto v = get("resume_time"); v && !v.is_none()) s.resume_time = as_real(v, "resume_time");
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
      "run_episode",
      [](const PyRobotModel& model, py::handle params, const py::dict& spec, py::object plant) {
        seaic::ControllerParams p;
        if (py::isinstance<seaic::ControllerParams>(params))
          p = params.cast<seaic::ControllerParams>();
        else if (py::isinstance<Snapshot<seaic::ControllerParams>>(params))
          p = params.cast<Snapshot<seaic::ControllerParams>>().value;
        else
          throw py::type_error("params: expected a seaic.ControllerParams");
        const seaic::EpisodeSpec s = spec_from(p, spec);
        const seaic::RobotModel* plant_model = model.model.get();
        if (!plant.is_none()) plant_model = plant.cast<const PyRobotModel&>().model.get();
        seaic::EpisodeResult r;
        {
          py::gil_scoped_release release;  // the episode is pure C++: other Python threads may run
          r = seaic::run_episode(*model.model, s, *plant_model);
        }
        return result_dict(r);
      },
      py::arg("model"), py::arg("params"), py::arg("spec"), py::arg("plant") = py::none(),
      "Runs one closed-loop episode in C++ (the plant: `plant`'s dynamics, or the model's own; the controller, the "
      "independent monitor) and returns its maxima as a dict (seaic.campaign.run_episode builds the spec).");
}

}  // namespace seaic_py
