#pragma once
// Every record type explica writes and reads, listed once (issue 34).  Adding a type: define it
// beside its layer (formats/records.hpp, or the layer that makes it, as crf/model_file.hpp's
// CrfModel and stages/select.hpp's Selection), then add one line below.  Every consumer reads
// this list and nothing else:
//   record_types()                 the run-time registry (formats/record_registry.hpp): `explica
//                                  records cat|verify|schema`, `explica dds send|receive`, the
//                                  distributed handshake's schema fingerprint, the Python module
//   pipelines/endpoints/dds_endpoints.cpp   a dds:// endpoint for each type
//   tests/pipelines/extension_points_test.cpp  fails when a type is missing from a consumer, or
//                                  a stage's input or output type from this list
// Decision (issue 34): the list is here, in stages/, because stages/ is the lowest layer that
// sees every record type's definition (formats/ below cannot include crf/ or stages/), and the
// consumers are all above it; it is an X-macro because the DDS endpoints need one explicit
// template instantiation per type, which no template over a type list can produce.  The registry
// is built from the list on first use, never as a side effect of something else.
#include "crf/model_file.hpp"
#include "formats/record_registry.hpp"
#include "formats/records.hpp"
#include "stages/select.hpp"
#include "stages/select_for_labeling.hpp"

// X(TYPE) for each record type, at the schema version this build writes.
#define EXPLICA_RECORD_TYPES(X)          \
  X(::explica::formats::Problem)         \
  X(::explica::formats::Plan)            \
  X(::explica::formats::LabeledPlan)     \
  X(::explica::formats::FeatureSequence) \
  X(::explica::formats::Score)           \
  X(::explica::formats::CvResult)        \
  X(::explica::crf::CrfModel)            \
  X(::explica::stages::Selection)        \
  X(::explica::stages::LabelBudgetPoint)

// X(TYPE) for each older schema version this build still reads (`records cat|verify`, the
// Python module; crf/model_file.cpp upgrades it), never writes.
#define EXPLICA_OLDER_RECORD_VERSIONS(X) X(::explica::crf::CrfModelVersion1)

namespace explica::stages {

// The registry of every type above, both lists; built once, on first use (thread-safe).
const formats::RecordTypeRegistry& record_types();

// Calls f.template operator()<R>() for each type of EXPLICA_RECORD_TYPES, in the list's order.
template <class F>
void for_each_record_type(F&& f) {
#define EXPLICA_VISIT_RECORD_TYPE(R) f.template operator()<R>();
  EXPLICA_RECORD_TYPES(EXPLICA_VISIT_RECORD_TYPE)
#undef EXPLICA_VISIT_RECORD_TYPE
}

}  // namespace explica::stages
