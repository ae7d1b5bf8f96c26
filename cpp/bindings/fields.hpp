// Plain-data parameter structs as Python classes: one table of fields gives the properties (strictly
// converted), a keyword-only constructor with a typed signature, a read-only snapshot class, pickling and copies.
#pragma once

#include <string>
#include <vector>

#include "bindings.hpp"

namespace seaic_py {

template <typename P>
struct Field {
  const char* name;
  const char* type;  // the Python annotation shown in signatures and stubs
  py::object (*get)(const P&);
  void (*set)(P&, py::handle);
  const char* doc;
};

/// A frozen copy of a parameter struct: every field readable, none writable (Controller.params).
template <typename P>
struct Snapshot {
  P value;
};

template <typename P>
void set_field(const std::vector<Field<P>>& fields, P& p, const std::string& name, py::handle value,
               const char* owner) {
  for (const Field<P>& f : fields) {
    if (name == f.name) return f.set(p, value);
  }
  throw py::type_error(std::string(owner) + "() got an unexpected keyword argument '" + name + "'");
}

template <typename P>
P from_kwargs(const std::vector<Field<P>>& fields, P p, const py::kwargs& kwargs, const char* owner) {
  for (auto item : kwargs) set_field(fields, p, py::str(item.first), item.second, owner);
  return p;
}

template <typename P>
py::dict state_of(const std::vector<Field<P>>& fields, const P& p) {
  py::dict d;
  for (const Field<P>& f : fields) d[f.name] = f.get(p);
  return d;
}

/// "__init__(self, *, a: float | None = None, ...) -> None\n\n" + doc, kept alive for the life of the module.
template <typename P>
const char* init_doc(const std::vector<Field<P>>& fields, const std::string& doc) {
  std::string s = "__init__(self, *";
  for (const Field<P>& f : fields) {
    const std::string type = f.type;
    s += std::string(", ") + f.name + ": " + type + (type.find("None") == std::string::npos ? " | None" : "") +
         " = None";
  }
  s += ") -> None\n\n" + doc;
  return (new std::string(s))->c_str();
}

/// Binds P (writable fields, keyword-only constructor, pickling, copy) and its Snapshot (read-only).
template <typename P>
py::class_<P> bind_fields(py::module_& m, const char* name, const std::vector<Field<P>>& table, const char* doc,
                          P (*defaults)()) {
  static const std::vector<Field<P>>& fields = *new std::vector<Field<P>>(table);
  py::class_<P> cls(m, name, doc);
  {
    py::options options;
    options.disable_function_signatures();
    cls.def(py::init([defaults, name](const py::args& args, const py::kwargs& kwargs) {
              if (!args.empty()) throw py::type_error(std::string(name) + "() takes keyword arguments only");
              return from_kwargs(fields, defaults(), kwargs, name);
            }),
            init_doc(fields, "Defaults, then each given field (None keeps the default)."));
  }
  // The fields' Python types, for the stubs (scripts/stubs.py writes them into the properties' signatures).
  py::dict types;
  for (const Field<P>& f : fields) {
    auto get = f.get;
    auto set = f.set;
    cls.def_property(
        f.name, [get](const P& p) { return get(p); }, [set](P& p, py::handle v) { set(p, v); }, f.doc);
    types[f.name] = f.type;
  }
  cls.attr("_field_types") = types;
  cls.def(
         "copy", [](const P& p) { return P(p); }, "An independent copy.")
      .def("__copy__", [](const P& p) { return P(p); })
      .def(
          "__deepcopy__", [](const P& p, py::dict) { return P(p); }, py::arg("memo"))
      .def(py::pickle(
          [](const P& p) { return state_of(fields, p); },
          [defaults, name](const py::dict& d) { return from_kwargs(fields, defaults(), py::kwargs(d), name); }))
      .def(
          "as_dict", [](const P& p) { return state_of(fields, p); }, "Every field in a dict.");

  const std::string snap_name = std::string(name) + "Snapshot";
  py::class_<Snapshot<P>> snap(
      m, (new std::string(snap_name))->c_str(),
      (new std::string("A read-only snapshot of " + std::string(name) +
                       " (Controller.params): copy() gives an editable " + name + " to pass to set_params()."))
          ->c_str());
  for (const Field<P>& f : fields) {
    auto get = f.get;
    snap.def_property_readonly(
        f.name, [get](const Snapshot<P>& s) { return get(s.value); }, f.doc);
  }
  snap.attr("_field_types") = types;
  snap.def(py::pickle([](const Snapshot<P>& s) { return state_of(fields, s.value); },
                      [defaults, name](const py::dict& d) {
                        return Snapshot<P>{from_kwargs(fields, defaults(), py::kwargs(d), name)};
                      }));
  snap.def(
          "copy", [](const Snapshot<P>& s) { return P(s.value); }, (std::string("An editable ") + name + ".").c_str())
      .def(
          "as_dict", [](const Snapshot<P>& s) { return state_of(fields, s.value); }, "Every field in a dict.");
  return cls;
}

}  // namespace seaic_py
