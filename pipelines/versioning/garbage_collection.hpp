#pragma once
// `explica gc`: removes from a cache every object (and run-cache entry naming it) that no kept
// version needs.  Kept: the current outputs (manifest.json) and every history version of each
// output folder that uses the cache (the cache lists them in CACHE/roots/), except that for the
// pipeline gc is asked about only its newest `keep` versions count.  A shared cache thus never
// loses another folder's or another pipeline's data to one user's gc.  Versions older than the
// kept ones stay listed by `explica log`; `checkout` of one says its outputs were collected.
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>

namespace explica::pipelines::versioning {

struct GcReport {
  std::size_t objects_removed = 0;
  std::uintmax_t bytes_freed = 0;
  std::size_t entries_removed = 0;
  std::size_t objects_kept = 0;
  std::uintmax_t bytes_kept = 0;
};

// keep < 0: every version of the pipeline.
GcReport collect_garbage(const std::filesystem::path& cache, const std::filesystem::path& output_dir,
                         const std::string& pipeline, int keep, bool dry_run);

}  // namespace explica::pipelines::versioning
