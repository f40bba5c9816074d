#pragma once
// Records cross into Python as the JSON `explica records cat` prints, then as Python objects:
// objects become dicts (schema order), arrays lists, null None (a NaN real is null in JSON, so
// an undefined θ reads as None), integers int, reals float.  The way back accepts the same and
// numpy scalars (anything with __index__ or __float__).
#include <pybind11/pybind11.h>

#include "formats/json_view.hpp"

namespace explica::python {

pybind11::object to_python(const formats::Json& json);
// Throws std::invalid_argument naming `where` for a value JSON cannot hold (a non-string key, a set).
formats::Json from_python(pybind11::handle value, const std::string& where = "value");

}  // namespace explica::python
