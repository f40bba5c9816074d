// explica records cat|verify|stat|schema: look inside record files.
#include <fmt/core.h>

#include <iostream>
#include <string>

#include "formats/record_file_reader.hpp"
#include "stages/record_types.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/runner/lineage.hpp"

namespace explica::cli {
namespace {

using formats::RecordFileError;
using formats::RecordFileReader;

int cat(const std::string& path) {
  RecordFileReader reader(path);
  std::ios::sync_with_stdio(false);
  formats::for_each_json_record(stages::record_types(), reader, [](const formats::Json& json) { std::cout << json.dump() << '\n'; });
  std::cout.flush();
  return kExitOk;
}

int verify(const std::string& path) {
  try {
    RecordFileReader reader(path);
    formats::for_each_json_record(stages::record_types(), reader, [](const formats::Json&) {});
    fmt::print("{}: ok, {} {} records, content {}\n", path, reader.footer().record_count,
               reader.header().record_type, reader.footer().content_hash);
    return kExitOk;
  } catch (const RecordFileError& e) {
    fmt::print(stderr, "explica: {}\n", e.what());
    return kExitBadInput;
  }
}

int stat(const std::string& path, bool as_json) {
  if (as_json) {
    std::cout << pipelines::versioning::describe_record_file(path).dump() << '\n';
  } else {
    auto [header, footer] = RecordFileReader::read_header_and_footer(path);
    const auto made = pipelines::versioning::made_by(header.parameters);
    fmt::print("path            {}\nrecord type     {} (schema version {}, hash {:016x})\nwriter          {}\n"
               "records         {}\npayload bytes   {}\ncontent hash    {}\nparameters      {}\n",
               path, header.record_type, header.schema_version, header.schema_hash, header.writer_version,
               footer.record_count, footer.payload_bytes, footer.content_hash, header.parameters);
    if (made) {
      fmt::print("pipeline        {}\nstep            {}\nrun id          {}\nstage           {} v{}\n", made->pipeline,
                 made->step, made->run_id, made->stage, made->stage_version);
      for (const auto& [role, hash] : made->inputs) fmt::print("input           {} {}\n", role, hash);
      if (made->inputs.empty()) fmt::print("input           (none: made from its parameters alone)\n");
    }
  }
  return kExitOk;
}

int schema(const std::string& type) {
  if (type.empty()) {
    for (const auto* info : stages::record_types().all())
      fmt::print("{:<18} version {}  hash {:016x}\n", info->name, info->schema_version, info->schema_hash);
    return kExitOk;
  }
  const auto* info = stages::record_types().find(type);
  if (!info) throw InputError("unknown record type '" + type + "' (explica records schema lists them)");
  fmt::print("{}", info->schema_text);
  return kExitOk;
}

const CommandRegistration registration(10, [](CLI::App& app, int& exit_code) {
  auto* records = app.add_subcommand("records", "Inspect typed record files (cat, verify, stat, schema)");
  records->require_subcommand(1);

  auto path = std::make_shared<std::string>();
  auto* cat_cmd = records->add_subcommand("cat", "Print every record as one JSON line (exit 2 on any defect)");
  cat_cmd->add_option("FILE", *path, "record file")->required();
  on_run(cat_cmd, exit_code, [path] { return cat(*path); });

  auto* verify_cmd = records->add_subcommand(
      "verify", "Check framing, checksums, schema, record count and content hash; exit 0 if sound, 2 if not");
  verify_cmd->add_option("FILE", *path, "record file")->required();
  on_run(verify_cmd, exit_code, [path] { return verify(*path); });

  auto json = std::make_shared<bool>(false);
  auto* stat_cmd = records->add_subcommand(
      "stat", "Print type, schema, writer, record count and content hash from the header and end marker, and for "
      "a pipeline's output the run that made it: pipeline, step, run id, stage and its inputs' content hashes");
  stat_cmd->add_option("FILE", *path, "record file")->required();
  stat_cmd->add_flag("--json", *json, "one JSON object instead of text");
  on_run(stat_cmd, exit_code, [path, json] { return stat(*path, *json); });

  auto type = std::make_shared<std::string>();
  auto* schema_cmd = records->add_subcommand("schema", "List the record types, or print one type's schema (IDL)");
  schema_cmd->add_option("TYPE", *type, "record type name");
  on_run(schema_cmd, exit_code, [type] { return schema(*type); });
});

}  // namespace
}  // namespace explica::cli
