// Helpers shared by the binding translation units: strict conversions from Python objects.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <sstream>
#include <string>

#include "seaic/control/energy_tanks.hpp"
#include "seaic/errors.hpp"
#include "seaic/model/robot_data.hpp"
#include "seaic/model/robot_model.hpp"

namespace seaic_py {

namespace py = pybind11;

/// Argument types that accept any Python object and are checked strictly by the conversions below (so that a
/// bool, a complex or a string is refused by name), while the signatures name the type a caller should pass.
struct ArrayLike {
  py::object obj;
};
struct Real {
  py::object obj;
};
struct Flag {
  py::object obj;
};
struct PathLike {
  py::object obj;
};
struct JointPositions {
  py::object obj;
};

}  // namespace seaic_py

namespace pybind11 {
namespace detail {
#define SEAIC_PASS_THROUGH_CASTER(Type, Name)                                                  \
  template <>                                                                                  \
  struct type_caster<Type> {                                                                   \
    PYBIND11_TYPE_CASTER(Type, const_name(Name));                                              \
    bool load(handle src, bool) {                                                              \
      if (!src || src.is_none()) return false;                                                 \
      value.obj = reinterpret_borrow<object>(src);                                             \
      return true;                                                                             \
    }                                                                                          \
    static handle cast(const Type& v, return_value_policy, handle) { return v.obj.inc_ref(); } \
  };
SEAIC_PASS_THROUGH_CASTER(seaic_py::ArrayLike, "numpy.typing.ArrayLike")
SEAIC_PASS_THROUGH_CASTER(seaic_py::Real, "float")
SEAIC_PASS_THROUGH_CASTER(seaic_py::Flag, "bool")
SEAIC_PASS_THROUGH_CASTER(seaic_py::PathLike, "str | os.PathLike[str]")
SEAIC_PASS_THROUGH_CASTER(seaic_py::JointPositions, "dict[str, float]")
#undef SEAIC_PASS_THROUGH_CASTER
}  // namespace detail
}  // namespace pybind11

namespace seaic_py {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using FloatArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// "(3, 3)" or "(7,)".
std::string shape_of(const py::array& a);

/// A float64 C-contiguous view of `obj`: the array itself when it already is one (zero copy), else a
/// converted copy of a real (integer or floating) array or sequence.
/// @throws TypeError naming `name` for complex, bool, str, bytes, object, datetime or timedelta data.
FloatArray as_float_array(py::handle obj, const char* name);

/// A real number (Python int or float, NumPy integer or floating). @throws TypeError naming `name` otherwise
/// (bool, complex, str, None, ...).
double as_real(py::handle obj, const char* name);
/// True or False (Python bool or NumPy bool_). @throws TypeError naming `name` otherwise.
bool as_bool(py::handle obj, const char* name);

/// A read-only float64 array holding a copy of `m` (an in-place edit raises instead of doing nothing).
template <typename Derived>
py::array read_only(const Eigen::DenseBase<Derived>& m) {
  py::array a = py::cast(typename Derived::PlainObject(m));
  a.attr("flags").attr("writeable") = false;
  return a;
}

/// Holds a numpy array and exposes it as an Eigen vector of the expected size. A float64, aligned, C-contiguous,
/// native-order 1-D array of that size (what a control loop passes) is read in place, checked field by field on
/// the array object (no conversion call); anything else goes through as_float_array().
/// @throws TypeError, InvalidParameter as as_float_array() and for a wrong size or shape.
struct Vector {
  Vector(py::handle obj, Eigen::Index n, const char* name);
  Eigen::Map<const Eigen::VectorXd> map() const { return {data, size}; }
  py::object holder;  // the array read (the argument itself or its converted copy)
  const double* data = nullptr;
  Eigen::Index size = 0;
};

/// A new float64 1-D array holding a copy of v[0..n), made with one NumPy call (no shape or stride vectors).
/// @throws std::bad_alloc (as MemoryError) if NumPy cannot allocate.
py::array_t<double> new_vector(const double* v, Eigen::Index n);

/// new_vector(), but reusing one of the two arrays it last returned when nothing else references it any more (its
/// only reference is the pool's: the caller dropped it, and no view of it is alive), so that a control loop does
/// not allocate a result array per step. Only the object's identity (or a weak reference) can tell: a returned
/// array is never changed while anything holds it. Call with the GIL held.
/// @throws std::bad_alloc (as MemoryError) if NumPy cannot allocate.
py::array_t<double> recycled_vector(const double* v, Eigen::Index n);

/// Holds a numpy array and exposes it as an Eigen matrix of the expected shape (row-major view).
struct Matrix {
  Matrix(py::handle obj, Eigen::Index rows, Eigen::Index cols, const char* name);
  Eigen::Map<const RowMatrix> map() const { return {arr.data(), arr.shape(0), arr.shape(1)}; }
  FloatArray arr;
};

/// A 1-D real array of any length.
Eigen::VectorXd any_vector(py::handle obj, const char* name);
/// A 2-D real array of any shape.
Eigen::MatrixXd any_matrix(py::handle obj, const char* name);

/// The Python RobotModel: the immutable C++ model (shared with controllers and monitors) plus one workspace
/// for the convenience calls. Not thread-safe (the GIL is held throughout).
struct PyRobotModel {
  explicit PyRobotModel(seaic::RobotModel m);
  std::shared_ptr<const seaic::RobotModel> model;
  std::shared_ptr<seaic::RobotData> data;
};

/// A seaic.TankPolicy or its name ("per_joint", "shared", "budgeted"). @throws TypeError for another type,
/// InvalidParameter(name) for an unknown name.
seaic::TankPolicy as_tank_policy(py::handle obj, const char* name);

void bind_errors(py::module_& m);
void bind_robot_model(py::module_& m);
void bind_spring(py::module_& m);
void bind_params(py::module_& m);
void bind_telemetry(py::module_& m);
void bind_controller(py::module_& m);
void bind_one_dof(py::module_& m);
void bind_monitor(py::module_& m);
void bind_iso15066(py::module_& m);
void bind_campaign(py::module_& m);
void bind_invariants(py::module_& m);

}  // namespace seaic_py
