// The consumer-list test (issue 34): every record type of the one list (stages/record_types.hpp)
// and every stage kind of the one catalog (stage_adapters/adapter_list.cpp) reaches every place
// that consumes it, so that adding one is the one file plus one line docs/extending.md says.
//   record types: the run-time registry, `explica records verify|cat|schema` (the binary), the
//                 dds:// endpoints, the Python module (when it was built), the stage kinds'
//                 declared input and output types
//   stage kinds:  the catalog, `explica stages`, the sharding declaration (StageKind::sharding,
//                 read by sharding/shard_plan.cpp), the distributed handshake's fingerprint
//   the guide:    every file docs/extending.md names exists and holds the names it points at
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "formats/record_file_stream.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/endpoints/endpoint.hpp"
#include "pipelines/sharding/shard_plan.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/record_types.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> listed_record_types() {
  std::vector<std::string> names;
  stages::for_each_record_type([&]<class R>() { names.emplace_back(R::type_name); });
  return names;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ExtensionPoints, EveryListedRecordTypeIsInTheRegistryOnce) {
  const auto names = listed_record_types();
  ASSERT_GE(names.size(), 8u);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size()) << "a type listed twice";
  const auto& registry = stages::record_types();
  std::set<std::string> registered;
  for (const auto* info : registry.all()) registered.insert(info->name);
  EXPECT_EQ(registered, std::set<std::string>(names.begin(), names.end()))
      << "the registry holds exactly the listed types (older versions are versions of listed types)";
  for (const auto& name : names) {
    const auto* info = registry.find(name);
    ASSERT_NE(info, nullptr) << name;
    EXPECT_FALSE(info->schema_text.empty()) << name;
  }
  ASSERT_NE(registry.find("CrfModel", 1), nullptr) << "models written before schema 2 still read";
  ASSERT_EQ(registry.newest_in_order().size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(registry.newest_in_order()[i]->name, names[i]);
}

// One record file of each listed type, as the stages write them.
std::vector<fs::path> one_file_per_type(const fs::path& folder) {
  std::vector<fs::path> files;
  stages::for_each_record_type([&]<class R>() {
    const fs::path path = folder / (std::string(R::type_name) + ".rec");
    formats::RecordFileSink<R> sink(path, R"({"test":"extension_points"})");
    sink.put(R{});
    sink.close();
    files.push_back(path);
  });
  return files;
}

TEST(ExtensionPoints, TheBinaryVerifiesCatsAndDescribesEveryRecordType) {
  test::ScratchDirectory dir("extension_points_records");
  for (const auto& file : one_file_per_type(dir.path())) {
    const std::string type = file.stem().string();
    const auto verify = test::run_explica("records verify " + file.string());
    EXPECT_EQ(verify.exit_code, 0) << type << ": " << verify.output;
    const auto cat = test::run_shell(std::string(EXPLICA_BINARY) + " records cat " + file.string());
    EXPECT_EQ(cat.exit_code, 0) << type;
    EXPECT_EQ(std::count(cat.output.begin(), cat.output.end(), '\n'), 1) << type << ": " << cat.output;
    const auto schema = test::run_explica("records schema " + type);
    EXPECT_EQ(schema.exit_code, 0) << type << ": " << schema.output;
    EXPECT_NE(schema.output.find("struct " + type), std::string::npos) << type << ": " << schema.output;
  }
}

TEST(ExtensionPoints, EveryRecordTypeHasDdsEndpoints) {
  // Linking this test needs open_dds_source/open_dds_sink of every listed type; each reads its
  // dds:// query before it touches DDS, so a bad option is refused without a participant.
  stages::for_each_record_type([]<class R>() {
    EXPECT_THROW(pipelines::open_dds_source<R>("topic?no_such_option=1"), cli::InputError) << R::type_name;
    EXPECT_THROW(pipelines::open_dds_sink<R>("topic?no_such_option=1", "{}"), cli::InputError) << R::type_name;
  });
}

TEST(ExtensionPoints, ThePythonModuleReadsEveryRecordType) {
  const fs::path python_dir = fs::path(EXPLICA_BINARY).parent_path() / "python";
  bool built = false;
  if (fs::is_directory(python_dir / "explica"))
    for (const auto& entry : fs::directory_iterator(python_dir / "explica"))
      built = built || entry.path().filename().string().rfind("_explica", 0) == 0;
  if (!built) GTEST_SKIP() << "the Python module was not built in " << python_dir;
  test::ScratchDirectory dir("extension_points_python");
  std::string files;
  for (const auto& file : one_file_per_type(dir.path())) files += " " + file.string();
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const auto result = test::run_shell(
      "PYTHONPATH=" + python_dir.string() + " PYTHONDONTWRITEBYTECODE=1 " + python +
      " -c 'import sys, explica\nfor f in sys.argv[1:]:\n  r = explica.read(f)\n  print(r.record_type, len(list(r)))' " +
      files + " 2>&1");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const auto& name : listed_record_types()) EXPECT_NE(result.output.find(name + " 1\n"), std::string::npos) << result.output;
}

TEST(ExtensionPoints, EveryStageKindIsInTheCatalogAndDeclaresItsSharding) {
  std::set<std::string> made;
  for (auto factory : pipelines::adapter_factories()) {
    const pipelines::StageKind kind = factory();
    EXPECT_TRUE(made.insert(kind.name).second) << "two adapters make stage kind " << kind.name;
    const auto* in_catalog = pipelines::find_stage_kind(kind.name);
    ASSERT_NE(in_catalog, nullptr) << kind.name;
    EXPECT_EQ(pipelines::stage_kind_defect(kind), std::nullopt) << kind.name;
    for (const auto& in : kind.inputs)
      EXPECT_NE(stages::record_types().find(in.record_type), nullptr) << kind.name << " input " << in.role;
    EXPECT_NE(stages::record_types().find(kind.output_type), nullptr) << kind.name << " output";
    // The plan a step gets without file parameters is the one the kind declares.
    pipelines::StageRun run{{}, {}, pipelines::StageParameters(kind.name, nlohmann::json::object()), ""};
    const auto plan = sharding::plan_step(kind, run);
    switch (kind.sharding.kind) {
      case pipelines::StageSharding::Kind::Whole:
        EXPECT_EQ(plan.placement, sharding::StepPlacement::WholeInput) << kind.name;
        break;
      case pipelines::StageSharding::Kind::InputRecords:
      case pipelines::StageSharding::Kind::GeneratedCount:
        EXPECT_EQ(plan.placement, sharding::StepPlacement::RecordWise) << kind.name;
        EXPECT_EQ(plan.sharded_role, kind.sharding.role) << kind.name;
        break;
      case pipelines::StageSharding::Kind::Undeclared:
        ADD_FAILURE() << kind.name << " declares no sharding";
    }
    // A parameter naming the user's file keeps the step in the coordinator's process.
    for (const auto& spec : kind.parameters)
      if (spec.names_file) {
        pipelines::StageRun with_file{{}, {}, pipelines::StageParameters(kind.name, nlohmann::json::object({{spec.name, "x"}})), ""};
        EXPECT_EQ(sharding::plan_step(kind, with_file).placement, sharding::StepPlacement::Coordinator)
            << kind.name << "." << spec.name;
      }
  }
  EXPECT_EQ(made.size(), pipelines::stage_kinds().size()) << "the catalog holds exactly the adapters' kinds";
}

TEST(ExtensionPoints, ParametersNamingFilesAreDeclaredSo) {
  // The runner hashes, and sharding keeps local, the parameters whose spec says names_file; a
  // file parameter declared as plain text would silently lose both.
  for (const auto* kind : pipelines::stage_kinds())
    for (const auto& spec : kind->parameters)
      if (spec.name.size() > 5 && spec.name.ends_with("_file")) {
        EXPECT_TRUE(spec.names_file) << kind->name << "." << spec.name << " is not a file_parameter";
      }
}

TEST(ExtensionPoints, AStageKindWithoutShardingIsRefused) {
  pipelines::StageKind kind;
  kind.name = "extension_points_undeclared";
  kind.output_type = "Problem";
  EXPECT_THROW(pipelines::add_stage_kind(kind), std::logic_error);
  kind.sharding = pipelines::StageSharding::input_records("plans");  // a role it does not have
  EXPECT_THROW(pipelines::add_stage_kind(kind), std::logic_error);
  EXPECT_EQ(pipelines::find_stage_kind(kind.name), nullptr);
}

TEST(ExtensionPoints, ExplicaStagesListsEveryStageKind) {
  const auto listed = test::run_explica("stages");
  ASSERT_EQ(listed.exit_code, 0) << listed.output;
  for (const auto* kind : pipelines::stage_kinds())
    EXPECT_NE(listed.output.find(kind->name), std::string::npos) << kind->name;
}

TEST(ExtensionPoints, TheGuideNamesFilesAndNamesThatExist) {
  // docs/extending.md walks through the one place to touch for each extension: each `path` it
  // names in backticks exists (but templates such as stages/NAME.hpp), and each `path: NAME`
  // pair has NAME in that file.
  const fs::path top = EXPLICA_SOURCE_DIR;
  const std::string guide = slurp(top / "docs/extending.md");
  ASSERT_FALSE(guide.empty());
  for (const char* section : {"## Adding a stage", "## Adding a record type"})
    EXPECT_NE(guide.find(section), std::string::npos) << section;
  const std::regex path(R"(`((?:formats|planner|crf|stages|pipelines|tests|docs)/[A-Za-z0-9_./-]+\.(?:hpp|cpp|md|txt|py))(?::\s*([A-Za-z_][A-Za-z0-9_:]*))?`)");
  std::size_t named = 0;
  for (auto it = std::sregex_iterator(guide.begin(), guide.end(), path); it != std::sregex_iterator(); ++it) {
    if ((*it)[1].str().find("NAME") != std::string::npos) continue;  // a template: stages/NAME.hpp
    const fs::path file = top / (*it)[1].str();
    ++named;
    ASSERT_TRUE(fs::is_regular_file(file)) << file;
    if ((*it)[2].matched) {
      std::string name = (*it)[2].str();
      if (const auto colons = name.rfind("::"); colons != std::string::npos) name = name.substr(colons + 2);
      EXPECT_NE(slurp(file).find(name), std::string::npos) << file << " has no " << name;
    }
  }
  EXPECT_GE(named, 6u);
}

}  // namespace
}  // namespace explica
