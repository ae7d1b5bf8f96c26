// seaic-fri-host's --params FILE.json (see params_json.hpp).
#include "params_json.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <type_traits>

namespace seaic::apps {
namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& key, const std::string& why) {
  throw std::invalid_argument("--params: " + key + ": " + why);
}

double number(const std::string& key, const json& v) {
  if (!v.is_number()) bad(key, "expected a number, got " + v.dump());
  return v.get<double>();
}

void read(const std::string& key, const json& v, double& out) {
  out = number(key, v);
}

void read(const std::string& key, const json& v, bool& out) {
  if (!v.is_boolean()) bad(key, "expected true or false, got " + v.dump());
  out = v.get<bool>();
}

void read(const std::string& key, const json& v, std::optional<double>& out) {
  if (v.is_null())
    out.reset();
  else
    out = number(key, v);
}

void read(const std::string& key, const json& v, TankPolicy& out) {
  for (TankPolicy p : {TankPolicy::per_joint, TankPolicy::shared, TankPolicy::budgeted})
    if (v.is_string() && v.get<std::string>() == to_string(p)) {
      out = p;
      return;
    }
  bad(key, "expected \"per_joint\", \"shared\" or \"budgeted\", got " + v.dump());
}

// A vector: a list of numbers, null (empty), or for a dynamic one given as a number, that one value.
template <int Rows>
void read(const std::string& key, const json& v, Eigen::Matrix<double, Rows, 1>& out) {
  if (Rows == Eigen::Dynamic && (v.is_null() || v.is_number())) {
    out.resize(v.is_null() ? 0 : 1);
    if (v.is_number()) out(0) = v.get<double>();
    return;
  }
  if (!v.is_array()) bad(key, "expected a list of numbers, got " + v.dump());
  if (Rows != Eigen::Dynamic && static_cast<int>(v.size()) != Rows)
    bad(key, "expected " + std::to_string(Rows) + " values, got " + std::to_string(v.size()));
  out.resize(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out(static_cast<Eigen::Index>(i)) = number(key, v[i]);
}

// A matrix: a list of equally long rows, or null (empty, dynamic only).
template <int Rows, int Cols>
void read(const std::string& key, const json& v, Eigen::Matrix<double, Rows, Cols>& out) {
  if (Rows == Eigen::Dynamic && v.is_null()) {
    out.resize(0, 0);
    return;
  }
  if (!v.is_array() || v.empty() || !v[0].is_array()) bad(key, "expected a list of rows, got " + v.dump());
  const std::size_t rows = v.size(), cols = v[0].size();
  if ((Rows != Eigen::Dynamic && static_cast<int>(rows) != Rows) ||
      (Cols != Eigen::Dynamic && static_cast<int>(cols) != Cols))
    bad(key, "expected " + std::to_string(Rows) + "x" + std::to_string(Cols) + ", got " + std::to_string(rows) +
                 " rows of " + std::to_string(cols));
  out.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  for (std::size_t r = 0; r < rows; ++r) {
    if (!v[r].is_array() || v[r].size() != cols)
      bad(key, "row " + std::to_string(r) + " is not " + std::to_string(cols) + " numbers");
    for (std::size_t c = 0; c < cols; ++c)
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = number(key, v[r][c]);
  }
}

json write(double v) {
  return v;
}
json write(bool v) {
  return v;
}
json write(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}
json write(TankPolicy v) {
  return to_string(v);
}

template <int Rows, int Cols>
json write(const Eigen::Matrix<double, Rows, Cols>& m) {
  if (m.size() == 0) return nullptr;
  json out = json::array();
  if (Cols == 1) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) out.push_back(m(i, 0));
    return out;
  }
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    out.push_back(row);
  }
  return out;
}

}  // namespace

void read_params_json(const std::string& text, ControllerParams& params) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument(std::string("--params: not JSON: ") + e.what());
  }
  if (!doc.is_object()) throw std::invalid_argument("--params: expected one JSON object of field names");
  std::string known;
  for_each_plain_params_field(params,
                              [&](const char* name, auto&) { known += std::string(known.empty() ? "" : ", ") + name; });
  for (const auto& [key, value] : doc.items()) {
    bool found = false;
    for_each_plain_params_field(params, [&, &key = key, &value = value](const char* name, auto& member) {
      if (key == name) {
        read(key, value, member);
        found = true;
      }
    });
    if (!found)
      throw std::invalid_argument("--params: " + key + ": not a field seaic-fri-host reads; it reads " + known +
                                  " (payload, body_region, contact and zones are not read from a file)");
  }
}

std::string write_params_json(const ControllerParams& params) {
  std::string out = "{";
  for_each_plain_params_field(params, [&](const char* name, const auto& member) {
    out += std::string(out.size() > 1 ? ",\n  " : "\n  ") + json(name).dump() + ": " + write(member).dump();
  });
  return out + "\n}";
}

}  // namespace seaic::apps
