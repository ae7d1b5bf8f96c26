// Strict conversions from Python objects, and the exception mapping.
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>

#include "bindings.hpp"

namespace seaic_py {

std::string shape_of(const py::array& a) {
  std::ostringstream os;
  os << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) os << (i ? ", " : "") << a.shape(i) << (a.ndim() == 1 ? "," : "");
  os << ")";
  return os.str();
}

namespace {
std::string type_name(py::handle obj) {
  return py::str(py::type::handle_of(obj).attr("__name__"));
}
}  // namespace

FloatArray as_float_array(py::handle obj, const char* name) {
  if (py::isinstance<py::array_t<double, py::array::c_style>>(obj)) return py::reinterpret_borrow<FloatArray>(obj);
  if (py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj))
    throw py::type_error(std::string(name) + ": expected an array of real numbers, got " + type_name(obj));
  py::array a;
  try {
    a = py::array::ensure(obj);
  } catch (py::error_already_set&) {
    a = py::array();
  }
  if (!a) throw py::type_error(std::string(name) + ": expected an array of real numbers, got " + type_name(obj));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(std::string(name) + ": expected an array of real numbers, got an array of dtype " +
                         std::string(py::str(a.dtype())));
  return FloatArray::ensure(a);
}

double as_real(py::handle obj, const char* name) {
  if (PyBool_Check(obj.ptr()) || !(PyFloat_Check(obj.ptr()) || PyLong_Check(obj.ptr()) ||
                                   py::isinstance(obj, py::module_::import("numpy").attr("integer")) ||
                                   py::isinstance(obj, py::module_::import("numpy").attr("floating"))))
    throw py::type_error(std::string(name) + ": expected a real number, got " + type_name(obj));
  return py::cast<double>(py::float_(py::reinterpret_borrow<py::object>(obj)));
}

bool as_bool(py::handle obj, const char* name) {
  if (PyBool_Check(obj.ptr())) return obj.ptr() == Py_True;
  if (py::isinstance(obj, py::module_::import("numpy").attr("bool_")))
    return py::cast<bool>(py::bool_(py::reinterpret_borrow<py::object>(obj)));
  throw py::type_error(std::string(name) + ": expected True or False, got " + type_name(obj));
}

namespace {
// The data of `obj` if it is a float64, aligned, C-contiguous, native-order 1-D NumPy array of size n; else null.
const double* exact_vector(py::handle obj, Eigen::Index n) noexcept {
  const auto& api = py::detail::npy_api::get();
  if (!api.PyArray_Check_(obj.ptr())) return nullptr;
  const auto* a = py::detail::array_proxy(obj.ptr());
  const auto* d = py::detail::array_descriptor_proxy(a->descr);
  constexpr int layout = py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_ | py::detail::npy_api::NPY_ARRAY_ALIGNED_;
  const std::uint16_t probe = 1;
  const char native = *reinterpret_cast<const unsigned char*>(&probe) == 1 ? '<' : '>';
  if (a->nd != 1 || a->dimensions[0] != n || (a->flags & layout) != layout ||
      d->type_num != py::detail::npy_api::NPY_DOUBLE_ || !(d->byteorder == '=' || d->byteorder == native))
    return nullptr;
  return reinterpret_cast<const double*>(a->data);
}
}  // namespace

Vector::Vector(py::handle obj, Eigen::Index n, const char* name) {
  if ((data = exact_vector(obj, n)) != nullptr) {
    holder = py::reinterpret_borrow<py::object>(obj);
    size = n;
    return;
  }
  FloatArray arr = as_float_array(obj, name);
  if (arr.ndim() != 1 || arr.shape(0) != n) {
    std::ostringstream os;
    os << "expected size " << n << ", got "
       << (arr.ndim() == 1 ? "size " + std::to_string(arr.shape(0)) : "shape " + shape_of(arr));
    throw seaic::InvalidParameter(name, os.str());
  }
  data = arr.data();
  size = n;
  holder = std::move(arr);
}

py::array_t<double> new_vector(const double* v, Eigen::Index n) {
  const auto& api = py::detail::npy_api::get();
  static PyObject* const float64 = api.PyArray_DescrFromType_(py::detail::npy_api::NPY_DOUBLE_);  // kept for life
  if (!float64) throw py::error_already_set();
  Py_INCREF(float64);  // PyArray_NewFromDescr steals a reference
  Py_intptr_t shape[1] = {static_cast<Py_intptr_t>(n)};
  PyObject* a = api.PyArray_NewFromDescr_(api.PyArray_Type_, float64, 1, shape, nullptr, nullptr, 0, nullptr);
  if (!a) throw py::error_already_set();
  std::copy(v, v + n, reinterpret_cast<double*>(py::detail::array_proxy(a)->data));
  return py::reinterpret_steal<py::array_t<double>>(a);
}

py::array_t<double> recycled_vector(const double* v, Eigen::Index n) {
  // Two slots, so that a loop keeping the last result (tau = step(...)) still finds the one before free. Never
  // freed: the arrays must not be released after the interpreter is gone. The GIL serializes every use.
  static PyObject** const pool = new PyObject* [2] { nullptr, nullptr };
  static int next = 0;
  constexpr int usable = py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_ | py::detail::npy_api::NPY_ARRAY_OWNDATA_ |
                         py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  for (int i = 0; i < 2; ++i) {
    PyObject* a = pool[i];
    if (a == nullptr || Py_REFCNT(a) != 1) continue;  // the caller (or a view of it) still holds it
    const auto* p = py::detail::array_proxy(a);
    if (p->nd != 1 || p->dimensions[0] != n || (p->flags & usable) != usable || p->base != nullptr) continue;
    std::copy(v, v + n, reinterpret_cast<double*>(p->data));
    return py::reinterpret_borrow<py::array_t<double>>(a);
  }
  py::array_t<double> fresh = new_vector(v, n);
  Py_XDECREF(pool[next]);
  pool[next] = fresh.inc_ref().ptr();
  next ^= 1;
  return fresh;
}

Matrix::Matrix(py::handle obj, Eigen::Index rows, Eigen::Index cols, const char* name)
    : arr(as_float_array(obj, name)) {
  if (arr.ndim() != 2 || arr.shape(0) != rows || arr.shape(1) != cols) {
    std::ostringstream os;
    os << "expected shape (" << rows << ", " << cols << "), got shape " << shape_of(arr);
    throw seaic::InvalidParameter(name, os.str());
  }
}

Eigen::VectorXd any_vector(py::handle obj, const char* name) {
  FloatArray a = as_float_array(obj, name);
  if (a.ndim() != 1) throw seaic::InvalidParameter(name, "expected a 1-D array, got shape " + shape_of(a));
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

Eigen::MatrixXd any_matrix(py::handle obj, const char* name) {
  FloatArray a = as_float_array(obj, name);
  if (a.ndim() != 2) throw seaic::InvalidParameter(name, "expected a 2-D array, got shape " + shape_of(a));
  return Eigen::Map<const RowMatrix>(a.data(), a.shape(0), a.shape(1));
}

// Exceptions. C++ and Python mirror each other, name for name:
//   seaic::Error             -> seaic.Error (RuntimeError)
//   seaic::ModelError        -> seaic.ModelError (seaic.Error, ValueError)
//   seaic::InvalidParameter  -> seaic.InvalidParameter (seaic.Error, ValueError; `.parameter` names the field;
//                               also available as seaic.InvalidParameterError)
//   seaic::FileNotFoundError -> seaic.FileNotFoundError (seaic.Error, FileNotFoundError)
// Wrong Python types (a complex array, a bool for a number) raise the built-in TypeError naming the argument.
void bind_errors(py::module_& m) {
  auto make = [&](const char* name, py::tuple bases, const char* doc) {
    PyObject* t = PyErr_NewExceptionWithDoc((std::string("seaic._core.") + name).c_str(), doc, bases.ptr(), nullptr);
    if (!t) throw py::error_already_set();
    py::object type = py::reinterpret_steal<py::object>(t);
    m.attr(name) = type;
    return type;
  };
  // Held for the life of the process (never destroyed after the interpreter).
  static py::object& error = *new py::object(
      make("Error", py::make_tuple(py::handle(PyExc_RuntimeError)), "Base of every error seaic raises."));
  static py::object& model_error =
      *new py::object(make("ModelError", py::make_tuple(error, py::handle(PyExc_ValueError)),
                           "A robot description is malformed or cannot be modelled."));
  static py::object& invalid =
      *new py::object(make("InvalidParameter", py::make_tuple(error, py::handle(PyExc_ValueError)),
                           "A parameter or argument is out of range or has the wrong size; .parameter names it."));
  static py::object& not_found =
      *new py::object(make("FileNotFoundError", py::make_tuple(error, py::handle(PyExc_FileNotFoundError)),
                           "A file does not exist, cannot be read, or is not a regular file."));
  m.attr("InvalidParameterError") = invalid;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const seaic::FileNotFoundError& e) {
      py::object instance = not_found(2, e.what());  // errno ENOENT, message
      PyErr_SetObject(not_found.ptr(), instance.ptr());
    } catch (const seaic::InvalidParameter& e) {
      py::object instance = invalid(e.what());
      instance.attr("parameter") = e.parameter();
      PyErr_SetObject(invalid.ptr(), instance.ptr());
    } catch (const seaic::ModelError& e) {
      PyErr_SetString(model_error.ptr(), e.what());
    } catch (const seaic::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
}

}  // namespace seaic_py
