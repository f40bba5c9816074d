#include "pipelines/python/python_arguments.hpp"

#include <cmath>

namespace explica::python {

std::string argument_name(const char* function, const char* argument) {
  return std::string(function) + "(): argument '" + argument + "'";
}

std::string type_name(const py::handle& value) { return py::str(py::type::handle_of(value).attr("__name__")); }

void wrong_type(const std::string& where, const char* expected, const py::handle& value) {
  throw py::type_error(where + " must be " + expected + ", not " + type_name(value));
}

std::string text_argument(const py::handle& value, const std::string& where) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::bytes>(value)) {
    const std::string bytes = value.cast<std::string>();
    if (PyUnicode_DecodeUTF8(bytes.data(), static_cast<Py_ssize_t>(bytes.size()), "strict") == nullptr) {
      PyErr_Clear();
      throw py::value_error(where + " must be UTF-8 text; these bytes are not");
    }
    return bytes;
  }
  wrong_type(where, "a str", value);
}

std::string path_argument(const py::handle& value, const std::string& where) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::hasattr(value, "__fspath__")) {
    py::object p = value.attr("__fspath__")();
    if (py::isinstance<py::str>(p)) return p.cast<std::string>();
  }
  wrong_type(where, "a path (str or os.PathLike)", value);
}

bool bool_argument(const py::handle& value, const std::string& where) {
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) {
    const auto v = value.cast<long long>();
    if (v == 0 || v == 1) return v == 1;
    throw py::value_error(where + " must be True or False (or 0 or 1), not " + std::to_string(v));
  }
  wrong_type(where, "a bool", value);
}

double number_argument(const py::handle& value, const std::string& where) {
  double v = 0;
  if (py::isinstance<py::bool_>(value)) wrong_type(where, "a number", value);
  if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value)) {
    v = PyFloat_AsDouble(value.ptr());
    if (v == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      throw py::value_error(where + " is too large for a double");
    }
  } else if (py::hasattr(value, "__float__") && !py::isinstance<py::str>(value)) {  // numpy reals
    v = value.attr("__float__")().cast<double>();
  } else {
    wrong_type(where, "a number", value);
  }
  if (!std::isfinite(v)) throw py::value_error(where + " must be finite, not " + std::string(py::repr(value)));
  return v;
}

std::int64_t integer_argument(const py::handle& value, const std::string& where, std::int64_t min, std::int64_t max) {
  if (py::isinstance<py::bool_>(value) || !(py::isinstance<py::int_>(value) || py::hasattr(value, "__index__")))
    wrong_type(where, "an int", value);
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr())).ptr(),
                                                   &overflow);
  if (overflow != 0 || v < min || v > max)
    throw py::value_error(where + " must be between " + std::to_string(min) + " and " + std::to_string(max) +
                          ", not " + std::string(py::repr(value)));
  return v;
}

std::vector<std::string> strings_argument(const py::handle& value, const std::string& where) {
  if (py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value) || !py::isinstance<py::iterable>(value))
    wrong_type(where, "a list of str", value);
  std::vector<std::string> out;
  std::size_t i = 0;
  for (const auto& element : value) {
    if (!py::isinstance<py::str>(element))
      throw py::type_error(where + " must be a list of str, but element " + std::to_string(i) + " is " +
                           type_name(element));
    out.push_back(element.cast<std::string>());
    ++i;
  }
  return out;
}

py::dict dict_argument(const py::handle& value, const std::string& where) {
  if (value.is_none()) return {};
  if (!py::isinstance<py::dict>(value)) wrong_type(where, "a dict", value);
  return py::reinterpret_borrow<py::dict>(value);
}

void register_cast_error_translator() {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::cast_error&) {
      PyErr_SetString(PyExc_TypeError, "a value passed to explica has the wrong type (see the function's docstring)");
    }
  });
}

}  // namespace explica::python
