#pragma once
// Every failure of the DDS transport: a stream that cannot be delivered complete and verified
// (writer or reader vanished, end marker mismatch, unknown schema, timeout, signal) or a
// Cyclone call that failed.  Never a silent partial stream.
#include <stdexcept>
#include <string>

#include <dds/dds.h>

namespace explica::dds {

class DdsTransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A Cyclone return code or entity handle; negative values throw, naming `what` failed.
dds_entity_t checked(dds_entity_t result, const std::string& what);

}  // namespace explica::dds
