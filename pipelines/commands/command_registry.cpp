#include "pipelines/commands/command_registry.hpp"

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

std::string unknown_command_message(const CLI::App& app) {
  // The deepest command the user chose.
  const CLI::App* group = &app;
  for (auto chosen = group->get_subcommands(); !chosen.empty(); chosen = group->get_subcommands()) group = chosen.front();
  const auto all = group->get_subcommands([](const CLI::App* sub) { return !sub->get_name().empty(); });
  if (all.empty()) return {};
  std::string word;
  for (const auto& text : app.remaining(true))
    if (!text.empty() && text[0] != '-') {
      word = text;
      break;
    }
  if (word.empty()) return {};
  std::string names;
  for (const auto* sub : all) names += (names.empty() ? "" : ", ") + sub->get_name();
  const std::string prefix = group == &app ? "" : group->get_name() + " ";
  return "unknown command '" + prefix + word + "' (" + prefix + "commands: " + names + "; explica " + prefix +
         "--help describes them)";
}

void install_all_commands(CLI::App& app, int& exit_code) {
  auto& list = installers();
  std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [order, install] : list) install(app, exit_code);
}

}  // namespace explica::cli
