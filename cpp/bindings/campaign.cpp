// seaic._core.run_episode: the C++ closed-loop episode runner behind seaic.campaign.
#include <cmath>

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
  d["steps"] = r.steps;
  d["energy_over"] = r.energy_over;
  d["power_over"] = r.power_over;
  d["injected_above_W"] = r.injected_above;
  d["rate_held_excess_W"] = r.rate_held_excess;
  d["lowest_tank_J"] = r.lowest_tank;
  d["balance_error_J"] = r.balance_error;
  d["deficit_J"] = r.deficit;
  d["faults"] = r.faults;
  d["contact_steps"] = r.contact_steps;
  d["monitor_violations"] = r.monitor_violations;
  d["max_kinetic_energy_J"] = r.max_kinetic_energy;
  d["mean_position_error_m"] = r.mean_position_error;
  d["max_position_error_m"] = r.max_position_error;
  d["max_plant_kinetic_energy_J"] = r.max_plant_kinetic_energy;
  d["stop_work_J"] = r.stop_work;
  d["kinetic_rise_after_fault_J"] = r.kinetic_rise_after_fault;
  d["kinetic_2s_after_fault_J"] = r.kinetic_2s_after_fault;
  d["inertia_fallback_s"] = r.inertia_fallback_time;
  // None where the function was off (a NaN would make two equal results compare unequal)
  auto defined = [](double x) -> py::object { return std::isnan(x) ? py::none() : py::cast(x); };
  d["joint_limit_excess_rad"] = defined(r.joint_limit_excess);
  d["zone_excess_m"] = defined(r.zone_excess);
  d["speed_excess_m_per_s"] = defined(r.speed_excess);
  d["stop_time_bound_s"] = defined(r.stop_time_bound);
  d["stop_distance_bound_m"] = defined(r.stop_distance_bound);
  d["stop_time_to_rest_s"] = defined(r.stop_time_to_rest);
  d["stop_distance_m"] = defined(r.stop_distance);
  d["stop_judged"] = r.stop_judged;
  d["first_fault"] = r.first_fault;
  d["first_fault_s"] = r.first_fault_time;
  d["violated"] = r.violated;
  d["first_violation_s"] = r.first_violation_time;
  d["what"] = r.what;
  return d;
}

}  // namespace

void bind_campaign(py::module_& m) {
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
