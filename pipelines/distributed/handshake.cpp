// The version/schema handshake (see handshake.hpp).
#include "pipelines/distributed/handshake.hpp"

#include <fmt/core.h>

#include <cstdlib>

#include "formats/content_hash.hpp"
#include "formats/record_file_stream.hpp"
#include "stages/record_types.hpp"
#include "pipelines/catalog/stage_catalog.hpp"

namespace explica::distributed {

BuildIdentity this_build() {
  BuildIdentity b;
  b.explica_version = formats::writer_version();
  if (const char* fake = std::getenv("EXPLICA_DISTRIBUTED_FAKE_SCHEMA"); fake && *fake) {
    b.schema = fake;
    return b;
  }
  std::string text;
  for (const auto* type : stages::record_types().all())
    text += fmt::format("record {} {} {:016x}\n", type->name, type->schema_version, type->schema_hash);
  for (const auto* kind : pipelines::stage_kinds()) text += fmt::format("stage {} {}\n", kind->name, kind->version);
  b.schema = formats::content_hash_hex(text).substr(0, 16);
  return b;
}

std::string incompatibility(const BuildIdentity& here, const BuildIdentity& there) {
  if (here == there) return {};
  return fmt::format("{} with schema {} here, {} with schema {} there", here.explica_version, here.schema,
                     there.explica_version, there.schema);
}

}  // namespace explica::distributed
