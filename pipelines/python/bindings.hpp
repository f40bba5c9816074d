#pragma once
// The parts of the Python module explica (pipelines/python/module.cpp puts them together): each
// adds its functions and classes to the module.  Every binding calls the code the `explica`
// command runs for the same job; none reimplements it.
#include <pybind11/pybind11.h>

namespace explica::python {

namespace py = pybind11;

void add_records(py::module_& m);   // read, header, columns (to_dataframe), RecordWriter
void add_planning(py::module_& m);  // Task, plan, validate, score, theta, beta, run_stage
void add_crf(py::module_& m);       // Trainer, Tagger (python-crfsuite's shape)

}  // namespace explica::python
