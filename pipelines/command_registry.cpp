#include "pipelines/command_registry.hpp"

#include <algorithm>
#include <vector>

namespace explica::cli {
namespace {

std::vector<std::pair<int, CommandInstaller>>& installers() {
  static std::vector<std::pair<int, CommandInstaller>> list;
  return list;
}

}  // namespace

CommandRegistration::CommandRegistration(int order, CommandInstaller installer) {
  installers().emplace_back(order, std::move(installer));
}

void install_all_commands(CLI::App& app, int& exit_code) {
  auto& list = installers();
  std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [order, install] : list) install(app, exit_code);
}

}  // namespace explica::cli
