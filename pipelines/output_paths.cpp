// Output folders: checked, never created behind the user's back; stale temporaries removed by
// the runner only (output_paths.hpp).
#include "pipelines/output_paths.hpp"

#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>

#include "pipelines/command_registry.hpp"

namespace explica::pipelines {
namespace fs = std::filesystem;

void require_output_folder(const fs::path& file, const std::string& option) {
  const fs::path folder = file.parent_path();
  if (folder.empty()) return;  // the working directory
  std::error_code ec;
  if (fs::is_directory(folder, ec)) return;
  const std::string head = (option.empty() ? "" : option + " ") + file.string() + ": folder " + folder.string();
  if (fs::exists(folder, ec)) throw cli::InputError(head + " is not a folder");
  throw cli::InputError(head + " does not exist (create it first)");
}

CLI::Validator output_folder_exists(const std::string& option) {
  return CLI::Validator(
      [option](std::string& text) -> std::string {
        if (text != "-") require_output_folder(text, option);
        return {};
      },
      "");
}

bool is_interrupted_write_name(const std::string& name) {
  const auto mark = name.rfind(".tmp-");
  if (mark == std::string::npos || mark == 0) return false;
  const std::string tail = name.substr(mark + 5);
  // PID or PID-N
  std::size_t k = 0, digits = 0;
  while (k < tail.size() && std::isdigit(static_cast<unsigned char>(tail[k]))) ++k, ++digits;
  if (digits == 0) return false;
  if (k == tail.size()) return true;
  if (tail[k] != '-') return false;
  ++k;
  std::size_t more = 0;
  while (k < tail.size() && std::isdigit(static_cast<unsigned char>(tail[k]))) ++k, ++more;
  return more > 0 && k == tail.size();
}

namespace {

bool writer_alive(const std::string& name) {
  const std::string tail = name.substr(name.rfind(".tmp-") + 5);
  const std::string pid_text = tail.substr(0, tail.find('-'));
  if (pid_text.size() > 9) return false;
  const long pid = std::stol(pid_text);
  if (pid <= 0) return false;
  if (pid == static_cast<long>(::getpid())) return false;  // ours: an earlier run in this process failed
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

}  // namespace

std::vector<fs::path> remove_stale_temporaries(const fs::path& folder) {
  std::vector<fs::path> removed;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file(ec) || entry.is_symlink(ec) || !is_interrupted_write_name(name)) continue;
    if (writer_alive(name)) continue;
    if (fs::remove(entry.path(), ec)) removed.push_back(entry.path());
  }
  return removed;
}

}  // namespace explica::pipelines
