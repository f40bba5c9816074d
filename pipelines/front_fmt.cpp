// The planning front's copy of fmt's entry points (pipelines/CMakeLists.txt: the `explica`
// binary is linked statically, and Debian's libfmt-dev ships libfmt.so only).  fmt's own headers
// in header-only mode define them; taking their addresses here emits them, so the references of
// the static libraries (compiled against the same headers) bind to these and not to libfmt.so.
// A front link that fails with "undefined reference to fmt::v9::..." names an entry point the
// code has started to use: add it below.
#define FMT_HEADER_ONLY
#include <fmt/format.h>

#include <cstdio>
#include <string>

namespace {
using Vprint = void (*)(fmt::string_view, fmt::format_args);
using VprintFile = void (*)(std::FILE*, fmt::string_view, fmt::format_args);
using Vformat = std::string (*)(fmt::string_view, fmt::format_args);
[[gnu::used]] const Vprint keep_vprint = &fmt::vprint;
[[gnu::used]] const VprintFile keep_vprint_file = &fmt::vprint;
[[gnu::used]] const Vformat keep_vformat = &fmt::vformat;
}  // namespace
