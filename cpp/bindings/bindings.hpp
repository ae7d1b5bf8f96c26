// Helpers shared by the binding translation units.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <sstream>
#include <string>

#include "seaic/errors.hpp"

namespace seaic_py {

namespace py = pybind11;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A float64 C-contiguous view of `obj` (a copy only when obj is not already one: list, int array, ...).
inline py::array_t<double, py::array::c_style | py::array::forcecast> as_float_array(py::handle obj, const char* name) {
  auto arr = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!arr) throw seaic::InvalidParameter(name, "must be an array of numbers");
  return arr;
}

inline std::string shape_of(const py::array& a) {
  std::ostringstream os;
  os << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) os << (i ? ", " : "") << a.shape(i) << (a.ndim() == 1 ? "," : "");
  os << ")";
  return os.str();
}

/// Holds a numpy array and exposes it as an Eigen vector of the expected size.
struct Vector {
  Vector(py::handle obj, Eigen::Index n, const char* name) : arr(as_float_array(obj, name)) {
    if (arr.ndim() != 1 || arr.shape(0) != n) {
      std::ostringstream os;
      os << "expected size " << n << ", got " << (arr.ndim() == 1 ? "size " + std::to_string(arr.shape(0)) : "shape " + shape_of(arr));
      throw seaic::InvalidParameter(name, os.str());
    }
  }
  Eigen::Map<const Eigen::VectorXd> map() const { return {arr.data(), static_cast<Eigen::Index>(arr.shape(0))}; }
  py::array_t<double, py::array::c_style | py::array::forcecast> arr;
};

/// Holds a numpy array and exposes it as an Eigen matrix of the expected shape (row-major view).
struct Matrix {
  Matrix(py::handle obj, Eigen::Index rows, Eigen::Index cols, const char* name) : arr(as_float_array(obj, name)) {
    if (arr.ndim() != 2 || arr.shape(0) != rows || arr.shape(1) != cols) {
      std::ostringstream os;
      os << "expected shape (" << rows << ", " << cols << "), got shape " << shape_of(arr);
      throw seaic::InvalidParameter(name, os.str());
    }
  }
  Eigen::Map<const RowMatrix> map() const { return {arr.data(), arr.shape(0), arr.shape(1)}; }
  py::array_t<double, py::array::c_style | py::array::forcecast> arr;
};

void bind_robot_model(py::module_& m);
void bind_controller(py::module_& m);

}  // namespace seaic_py
