// seaic-fri-host's --params FILE.json: ControllerParams by field name (for_each_plain_params_field), read and written
// as JSON with nlohmann/json (Debian's nlohmann-json3-dev).
//
// The file is one object. Keys are ControllerParams' field names; a key not in the list is an error. Values:
// numbers and true/false; a matrix as a list of rows; a vector as a list (tank_initial_energy also as one number,
// every joint's); null for an empty matrix or vector (K_q, q_rest, torque_limit) and for an absent optional
// (tank_max_energy, torque_rate_limit, tcp_speed_limit); tank_policy as its name ("per_joint", "shared",
// "budgeted"). Python writes such a file with seaic.hardware.write_host_params.
#pragma once

#include <string>

#include "seaic/control/controller_params.hpp"

namespace seaic::apps {

/// Sets the fields the JSON text names in `params` (the others keep their values).
/// @throws std::invalid_argument naming the key and what is wrong with it (an unknown key, a wrong type or size),
/// or the JSON syntax error; the caller's params.validate() checks the values.
void read_params_json(const std::string& text, ControllerParams& params);

/// Every field of for_each_plain_params_field as one JSON object, a key per line in the list's order.
std::string write_params_json(const ControllerParams& params);

}  // namespace seaic::apps
