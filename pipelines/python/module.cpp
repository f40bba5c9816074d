// The Python module explica's entry point: the exceptions, the record types the `explica` binary
// knows (CrfModel, Selection), and the parts of bindings.hpp.
//
// Exceptions (each message is the one the CLI prints after "explica: "):
//   InputError(ValueError)     bad input or usage: what exits 2 on the command line
//     RecordFileError          a damaged or unknown record file: file, frame, file offset, record
//     PddlError                a PDDL error: FILE:LINE:COLUMN: message
//   LimitError(RuntimeError)   grounding past its memory bound (exit 1 on the command line)
//   TrainingError(RuntimeError) the objective became nan or infinite
#include <pybind11/pybind11.h>

#include "crf/crfsuite_text.hpp"
#include "crf/model_file.hpp"
#include "crf/trainer.hpp"
#include "formats/binary_codec.hpp"
#include "formats/record_file_format.hpp"
#include "formats/record_registry.hpp"
#include "formats/text_file.hpp"
#include "pipelines/errors/errors.hpp"
#include "pipelines/python/bindings.hpp"
#include "pipelines/python/python_arguments.hpp"
#include "planner/pddl/sexpr.hpp"
#include "planner/task.hpp"
#include "stages/select.hpp"

namespace py = pybind11;
using namespace explica;

PYBIND11_MODULE(_explica, m) {
  m.doc() = "explica: plan explicability and predictability (Zhang et al., ICRA 2017) from Python";
  m.attr("__version__") = EXPLICA_VERSION_TEXT;

  formats::add_record_type<crf::CrfModel>();
  formats::add_record_type<crf::CrfModelVersion1>();
  stages::register_selection_record();

  static py::exception<cli::InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<formats::RecordFileError> record_file_error(m, "RecordFileError", input_error.ptr());
  static py::exception<planner::PddlError> pddl_error(m, "PddlError", input_error.ptr());
  static py::exception<planner::GroundingLimitError> limit_error(m, "LimitError", PyExc_RuntimeError);
  static py::exception<crf::TrainingError> training_error(m, "TrainingError", PyExc_RuntimeError);
  // Translators run newest first: the specific types before the catch-all for other input errors.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const formats::TextFileError& e) {
      input_error(e.what());
    } catch (const formats::DecodeError& e) {
      input_error(e.what());
    } catch (const crf::ModelFileError& e) {
      input_error(e.what());
    } catch (const crf::DataFormatError& e) {
      input_error(e.what());
    }
  });
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const formats::RecordFileError& e) {
      record_file_error(e.what());
    } catch (const planner::PddlError& e) {
      pddl_error(e.what());
    } catch (const planner::GroundingLimitError& e) {
      limit_error(e.what());
    } catch (const crf::TrainingError& e) {
      training_error(e.what());
    } catch (const cli::InputError& e) {
      input_error(e.what());
    }
  });

  python::register_cast_error_translator();
  python::add_records(m);
  python::add_planning(m);
  python::add_crf(m);
}
