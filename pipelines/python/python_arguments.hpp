#pragma once
// Checked conversions of Python arguments (issue 35, item 4): every binding takes its arguments
// as Python objects and converts them here, so a wrong type raises TypeError and a bad value
// ValueError, each naming the function, the argument and what it expected:
//   validate(): argument 'plan' must be a list of action strings or a plan file path, not int
// instead of pybind11's generic "Unable to cast Python instance to C++ type" or "incompatible
// function arguments".  `where` is "FUNCTION(): argument 'NAME'" (argument_name below).
#include <pybind11/pybind11.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace explica::python {

namespace py = pybind11;

// "validate(): argument 'plan'".
std::string argument_name(const char* function, const char* argument);
// The Python type's name of a value ("int", "NoneType", "list").
std::string type_name(const py::handle& value);
[[noreturn]] void wrong_type(const std::string& where, const char* expected, const py::handle& value);

std::string text_argument(const py::handle& value, const std::string& where);   // str (bytes: UTF-8)
std::string path_argument(const py::handle& value, const std::string& where);   // str or os.PathLike
bool bool_argument(const py::handle& value, const std::string& where);          // bool (or 0/1 int)
double number_argument(const py::handle& value, const std::string& where);      // int or float (not bool), finite
std::int64_t integer_argument(const py::handle& value, const std::string& where, std::int64_t min,
                              std::int64_t max);                                // int in [min, max]
std::vector<std::string> strings_argument(const py::handle& value, const std::string& where);  // iterable of str
py::dict dict_argument(const py::handle& value, const std::string& where);      // a dict (None: empty)

// Raises TypeError for pybind11's cast_error anywhere in the module (a net under the checks
// above: its message says a value had the wrong type, never pybind11's generic text).
void register_cast_error_translator();

}  // namespace explica::python
