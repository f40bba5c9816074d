#include "formats/dataset_manifest.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <iterator>
#include <system_error>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "formats/bounded_text.hpp"
#include "formats/output_files.hpp"

namespace explica::formats {

DatasetManifest DatasetManifest::load(const std::filesystem::path& path) {
  DatasetManifest manifest;
  std::ifstream in(path);
  if (!in) return manifest;
  // A manifest lists one entry a step: a few hundred bytes each.  Bound what a damaged or
  // hostile one can make the parser hold.
  constexpr std::size_t kMaxManifestBytes = 64u << 20;
  std::error_code size_error;
  const auto size = std::filesystem::file_size(path, size_error);
  if (!size_error && size > kMaxManifestBytes)
    throw std::runtime_error(path.string() + ": not a dataset manifest: larger than 64 MiB");
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  const std::size_t deep = json_nesting_exceeds(text, 64);
  if (deep != std::string_view::npos)
    throw std::runtime_error(path.string() + ": not a dataset manifest: JSON nested deeper than 64 levels (at byte " +
                             std::to_string(deep) + ")");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
    if (!j.is_object()) throw std::runtime_error(path.string() + ": not a dataset manifest: not a JSON object");
    manifest.pipeline = j.value("pipeline", "");
    for (const auto& [id, e] : j.at("steps").items()) {
      ManifestEntry entry;
      entry.stage = e.at("stage").get<std::string>();
      entry.stage_version = e.at("stage_version").get<int>();
      entry.run_id = e.at("run_id").get<std::string>();
      entry.output = e.at("output").get<std::string>();
      entry.content_hash = e.at("content_hash").get<std::string>();
      entry.record_count = e.value("record_count", std::uint64_t{0});
      entry.seconds = e.value("seconds", 0.0);
      entry.file_hash = e.value("file_hash", "");
      if (e.contains("identity")) entry.identity = e.at("identity").dump();
      manifest.steps.emplace(id, std::move(entry));
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": not a dataset manifest: " + e.what());
  }
  return manifest;
}

void DatasetManifest::save(const std::filesystem::path& path) const {
  nlohmann::json j;
  j["pipeline"] = pipeline;
  j["steps"] = nlohmann::json::object();
  for (const auto& [id, e] : steps) {
    auto& s = j["steps"][id];
    s = {{"stage", e.stage},   {"stage_version", e.stage_version}, {"run_id", e.run_id},
         {"output", e.output}, {"content_hash", e.content_hash},   {"record_count", e.record_count},
         {"seconds", e.seconds}};
    if (!e.file_hash.empty()) s["file_hash"] = e.file_hash;
    if (!e.identity.empty()) s["identity"] = nlohmann::json::parse(e.identity, nullptr, false);
  }
  write_file_atomically(path, j.dump(2) + "\n");
}

namespace {

[[noreturn]] void throw_errno(int error, const std::string& what, const std::filesystem::path& path) {
  throw std::system_error(error, std::generic_category(), what + " " + path.string());
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  check_output_folder(path);
  remove_stale_temporaries(path);
  const auto temporary = temporary_path_for(path);
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw_errno(errno, "cannot create", temporary);
  auto fail = [&](const std::string& what) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw_errno(error, what, temporary);
  };
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      const int error = errno;
      ::close(fd);
      errno = error;
      fail("cannot write");
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    errno = error;
    fail("cannot fsync");
  }
  if (::close(fd) != 0) fail("cannot close");
  if (::rename(temporary.c_str(), path.c_str()) != 0) fail("cannot rename into " + path.string() + " from");
  const auto dir = path.parent_path();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace explica::formats
