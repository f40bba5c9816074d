// The one registry of record types, from the list of record_types.hpp.
#include "stages/record_types.hpp"

namespace explica::stages {

const formats::RecordTypeRegistry& record_types() {
  static const formats::RecordTypeRegistry registry = [] {
    formats::RecordTypeRegistry r;
    for_each_record_type([&r]<class R>() { r.add<R>(); });
#define EXPLICA_ADD_OLDER_VERSION(R) r.add<R>();
    EXPLICA_OLDER_RECORD_VERSIONS(EXPLICA_ADD_OLDER_VERSION)
#undef EXPLICA_ADD_OLDER_VERSION
    return r;
  }();
  return registry;
}

}  // namespace explica::stages
