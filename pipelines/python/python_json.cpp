// JSON <-> Python objects for the module (python_json.hpp).
#include "pipelines/python/python_json.hpp"

#include <stdexcept>

namespace explica::python {

namespace py = pybind11;

py::object to_python(const formats::Json& j) {
  switch (j.type()) {
    case formats::Json::value_t::null: return py::none();
    case formats::Json::value_t::boolean: return py::bool_(j.get<bool>());
    case formats::Json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case formats::Json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case formats::Json::value_t::number_float: return py::float_(j.get<double>());
    case formats::Json::value_t::string: {
      const auto& s = j.get_ref<const std::string&>();
      return py::str(s.data(), s.size());
    }
    case formats::Json::value_t::array: {
      py::list out(j.size());
      std::size_t i = 0;
      for (const auto& e : j) out[i++] = to_python(e);
      return out;
    }
    case formats::Json::value_t::object: {
      py::dict out;
      for (const auto& [k, v] : j.items()) out[py::str(k)] = to_python(v);
      return out;
    }
    default: return py::none();  // binary and discarded values never occur in records
  }
}

formats::Json from_python(py::handle v, const std::string& where) {
  if (v.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
  if (py::isinstance<py::int_>(v)) {
    if (v.cast<py::int_>() < py::int_(0)) return v.cast<std::int64_t>();
    return v.cast<std::uint64_t>();
  }
  if (py::isinstance<py::float_>(v)) return v.cast<double>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::dict>(v)) {
    formats::Json out = formats::Json::object();
    for (const auto& [k, e] : v.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) throw std::invalid_argument(where + ": a key that is not a string");
      const auto key = k.cast<std::string>();
      out[key] = from_python(e, where + "." + key);
    }
    return out;
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    formats::Json out = formats::Json::array();
    std::size_t i = 0;
    for (const auto& e : v) out.push_back(from_python(e, where + "[" + std::to_string(i++) + "]"));
    return out;
  }
  if (py::hasattr(v, "tolist")) return from_python(v.attr("tolist")(), where);  // numpy arrays and scalars
  if (py::hasattr(v, "__index__")) return from_python(v.attr("__index__")(), where);  // numpy integers
  if (py::hasattr(v, "__float__")) return v.attr("__float__")().cast<double>();       // numpy reals
  throw std::invalid_argument(where + ": a " + std::string(py::str(v.get_type().attr("__name__"))) +
                              " is not a JSON value (use dict, list, str, int, float, bool or None)");
}

}  // namespace explica::python
