// explica dds keys init|add|revoke: the key folder of DDS Security (pipelines/security/
// key_folder.hpp): two CAs, one identity per host or role, signed governance and permissions,
// a CRL.  `--secure DIR/NAME` on the DDS commands (dds send|receive, stage, worker, run
// --distributed) then uses one identity.
#include <fmt/core.h>

#include <cstdio>
#include <ctime>
#include <sstream>

#include "pipelines/catalog/parameter_spec.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/security/key_folder.hpp"
#include "pipelines/security/key_material.hpp"

namespace explica::cli {
namespace {

namespace fs = std::filesystem;
using namespace explica::security;

struct KeysArguments {
  std::string dir;
  std::string hosts;    // init: a,b,c
  std::string host;     // add, revoke
  std::string role;     // add: overrides the role the name implies
  int days = 365;
  std::string expires;  // YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ (UTC)
};

// Decision: --expires may lie in the past (an administrator checking that an expired identity
// is refused, as the tests do); it is said loudly.
IdentityTerms terms_from(const KeysArguments& a) {
  IdentityTerms terms;
  terms.days = a.days;
  if (a.expires.empty()) return terms;
  std::tm parts{};
  int consumed = 0;
  const char* text = a.expires.c_str();
  if (std::sscanf(text, "%4d-%2d-%2d%n", &parts.tm_year, &parts.tm_mon, &parts.tm_mday, &consumed) != 3 ||
      (text[consumed] != '\0' &&
       std::sscanf(text + consumed, "T%2d:%2d:%2dZ%n", &parts.tm_hour, &parts.tm_min, &parts.tm_sec, &consumed) != 3))
    throw InputError(fmt::format("--expires '{}': want YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ (UTC)", a.expires));
  parts.tm_year -= 1900;
  parts.tm_mon -= 1;
  terms.expires = timegm(&parts);
  if (*terms.expires <= std::time(nullptr))
    fmt::print(stderr, "explica dds keys: warning: --expires {} is in the past; this identity is refused from the "
                       "start\n",
               a.expires);
  return terms;
}

void print_made(const fs::path& folder, const IdentitySpec& spec) {
  fmt::print("{}  {}  (--secure {})\n", spec.name, role_name(spec.role), folder.string());
}

int init(const KeysArguments& a) {
  std::vector<IdentitySpec> specs;
  std::stringstream list(a.hosts);
  std::string item;
  while (std::getline(list, item, ',')) specs.push_back(parse_identity_spec(item));
  const auto folders = init_key_folder(a.dir, specs, terms_from(a));
  fmt::print("made key folder {}: identity CA, permissions CA, governance, permissions, CRL and {} identities\n", a.dir,
             folders.size());
  for (std::size_t i = 0; i < specs.size(); ++i) print_made(folders[i], specs[i]);
  fmt::print("copy each identity's folder to its host; {}/ca holds the CA keys and stays here\n", a.dir);
  return kExitOk;
}

int add(const KeysArguments& a) {
  IdentitySpec spec = parse_identity_spec(a.host);
  if (!a.role.empty()) spec.role = role_from_name(a.role);
  const fs::path folder = add_identity(a.dir, spec, terms_from(a));
  print_made(folder, spec);
  fmt::print("the permissions document changed: copy {}/*/permissions.p7s to the other hosts\n", a.dir);
  return kExitOk;
}

int revoke(const KeysArguments& a) {
  revoke_identity(a.dir, a.host);
  fmt::print("revoked {}: on the CRL and out of the permissions document; copy {}/*/crl.pem and permissions.p7s to "
             "the other hosts\n",
             a.host, a.dir);
  return kExitOk;
}

// Key-folder problems are bad input (exit 2) with their message.
int reporting(const std::function<int()>& action) {
  try {
    return action();
  } catch (const SecurityError& e) {
    throw InputError(e.what());
  }
}

void add_validity_options(CLI::App* command, KeysArguments& a) {
  command->add_option("--days", a.days, "identity certificates are valid this many days from now (default 365)")
      ->check(pipelines::flag_check(pipelines::integer_parameter("days", 1, 3649, "365", "days"), "--days"));
  command->add_option("--expires", a.expires,
                      "instead of --days: the certificates expire at this UTC time, YYYY-MM-DD[THH:MM:SSZ]");
}

const CommandRegistration registration(61, [](CLI::App& app, int& exit_code) {
  CLI::App* dds_cmd = app.get_subcommand("dds");
  auto* keys = dds_cmd->add_subcommand(
      "keys",
      "DDS Security key folders: identity and permissions CAs, one identity per host or role, signed governance and "
      "permissions documents, a revocation list (then `--secure DIR/NAME` on dds send|receive, stage, worker and run "
      "--distributed)");
  keys->require_subcommand(1);

  auto a = std::make_shared<KeysArguments>();
  auto* init_cmd = keys->add_subcommand(
      "init",
      "Make a key folder DIR (must not exist or be empty) with one identity per --hosts entry. NAME[:ROLE], ROLE "
      "peer (dds send|receive, stage: every topic but a distributed run's explica_work*/explica_result*), "
      "coordinator (every topic) or worker (every topic but publishing explica_work*); without ROLE, 'coordinator' "
      "and 'worker*' names take that role, others are peers");
  init_cmd->add_option("DIR", a->dir, "key folder to make")->required();
  init_cmd->add_option("--hosts", a->hosts, "identities to make, comma-separated: NAME[:ROLE],...")->required();
  add_validity_options(init_cmd, *a);
  on_run(init_cmd, exit_code, [a] { return reporting([&] { return init(*a); }); });

  auto b = std::make_shared<KeysArguments>();
  auto* add_cmd = keys->add_subcommand(
      "add", "Add one identity NAME[:ROLE] to key folder DIR and re-sign the permissions document into every "
             "identity's folder");
  add_cmd->add_option("DIR", b->dir, "key folder made by `dds keys init`")->required();
  add_cmd->add_option("HOST", b->host, "identity to add: NAME[:ROLE]")->required();
  add_cmd->add_option("--role", b->role, "peer, coordinator or worker (instead of :ROLE)")
      ->check(CLI::IsMember({"peer", "coordinator", "worker"}));
  add_validity_options(add_cmd, *b);
  on_run(add_cmd, exit_code, [b] { return reporting([&] { return add(*b); }); });

  auto c = std::make_shared<KeysArguments>();
  auto* revoke_cmd = keys->add_subcommand(
      "revoke", "Revoke identity NAME of key folder DIR: its certificate goes on the CRL and its grant leaves the "
                "permissions document; every other host refuses it once it has the new crl.pem");
  revoke_cmd->add_option("DIR", c->dir, "key folder made by `dds keys init`")->required();
  revoke_cmd->add_option("HOST", c->host, "identity name to revoke")->required();
  on_run(revoke_cmd, exit_code, [c] { return reporting([&] { return revoke(*c); }); });
});

}  // namespace
}  // namespace explica::cli
