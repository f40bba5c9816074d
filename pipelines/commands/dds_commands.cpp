// explica dds send|receive: carry a record file's records between processes (or machines) as a
// DDS stream, verified end to end by record count and content hash.
#include <fmt/core.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "formats/record_file_reader.hpp"
#include "formats/record_file_writer.hpp"
#include "stages/record_types.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/endpoints/output_paths.hpp"
#include "pipelines/catalog/parameter_spec.hpp"
#include "pipelines/dds/dds_error.hpp"
#include "pipelines/dds/dds_stream_options.hpp"
#include "pipelines/dds/dds_stream_reader.hpp"
#include "pipelines/dds/dds_stream_writer.hpp"
#include "pipelines/dds/termination_signals.hpp"
#include "pipelines/security/key_material.hpp"
#include "pipelines/security/secure_participant.hpp"

namespace explica::cli {
namespace {

// Command-line values; unset ones fall back to the environment (options_from_environment).
struct DdsArguments {
  std::string topic;
  std::string stream;
  std::uint32_t domain = 0;
  double timeout_seconds = 30;
  std::uint32_t readers = 1;
  std::uint32_t batch_bytes = 0;      // send: 0 = the default (or $EXPLICA_DDS_BATCH_BYTES)
  double batch_latency_ms = -1;       // send: negative = the default (or $EXPLICA_DDS_BATCH_LATENCY_MS)
  std::string secure;                 // identity folder of `explica dds keys`; empty = no DDS Security
  CLI::Option* domain_option = nullptr;
  CLI::Option* timeout_option = nullptr;
  CLI::Option* readers_option = nullptr;
};

dds::DdsStreamOptions options_from(const DdsArguments& arguments) {
  dds::DdsStreamOptions options = dds::options_from_environment(arguments.topic);
  options.stream = arguments.stream;
  if (arguments.domain_option && arguments.domain_option->count() > 0) options.domain_id = arguments.domain;
  if (arguments.readers_option && arguments.readers_option->count() > 0) options.readers = arguments.readers;
  if (arguments.batch_bytes > 0) options.batch_bytes = arguments.batch_bytes;
  if (arguments.batch_latency_ms >= 0)
    options.batch_latency = std::chrono::microseconds(static_cast<std::int64_t>(arguments.batch_latency_ms * 1000));
  if (arguments.timeout_option && arguments.timeout_option->count() > 0) {
    options.discovery_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(arguments.timeout_seconds * 1000));
    options.ack_timeout = std::max(options.ack_timeout, options.discovery_timeout);
  }
  return options;
}

// Refuses a stream (or file) whose type or schema this build cannot decode.
void check_known_schema(const formats::FileHeader& header, const std::string& where) {
  const auto* info = stages::record_types().find(header.record_type);
  if (!info) throw InputError(where + ": unknown record type '" + header.record_type + "'");
  if (info->schema_version != header.schema_version || info->schema_hash != header.schema_hash)
    throw InputError(fmt::format("{}: {} schema version {} hash {:016x} is not this build's (version {} hash {:016x})",
                                 where, header.record_type, header.schema_version, header.schema_hash,
                                 info->schema_version, info->schema_hash));
}

int send(const std::string& path, const DdsArguments& arguments, double max_rate) {
  dds::TerminationSignalScope signals;
  if (!arguments.secure.empty()) security::use_secure_identity(arguments.secure, "explica dds send");
  formats::RecordFileReader file(path);
  check_known_schema(file.header(), path);
  const auto options = options_from(arguments);
  fmt::print(stderr, "explica dds send: waiting for {} reader(s) on topic '{}', domain {}\n", options.readers, options.topic,
             options.domain_id);
  dds::DdsStreamWriter writer(options, file.header());
  fmt::print(stderr, "explica dds send: {} reader(s) matched, publishing {} records\n", writer.matched_readers(),
             file.header().record_type);
  const auto start = std::chrono::steady_clock::now();
  std::string_view payload;
  while (file.next(payload)) {
    writer.write(payload);
    if (max_rate > 0) {
      const auto due = start + std::chrono::duration<double>(static_cast<double>(writer.records_written()) / max_rate);
      std::this_thread::sleep_until(due);
    }
  }
  // The file's own end marker was verified by file.next(); both hash the same bytes the same way.
  const formats::FileFooter end = writer.finish();
  if (end.content_hash != file.footer().content_hash)
    throw dds::DdsTransportError("sent content hash " + end.content_hash + " differs from the file's " +
                                 file.footer().content_hash);
  fmt::print("sent {} {} records on topic '{}' (domain {}), content {}\n", end.record_count,
             file.header().record_type, options.topic, options.domain_id, end.content_hash);
  return kExitOk;
}

int receive(const std::string& output, const DdsArguments& arguments) {
  dds::TerminationSignalScope signals;
  if (!arguments.secure.empty()) security::use_secure_identity(arguments.secure, "explica dds receive");
  const auto options = options_from(arguments);
  // Printed once the signal handler is in place: from here on SIGINT/SIGTERM end the wait cleanly.
  fmt::print(stderr, "explica dds receive: waiting for a stream on topic '{}', domain {}\n", options.topic,
             options.domain_id);
  dds::DdsStreamReader reader(options);
  formats::FileHeader header = reader.header();
  check_known_schema(header, "DDS topic '" + arguments.topic + "'");
  // The schema text is this build's (equal hash = equal text); the rest is the sender's.
  header.schema_text = stages::record_types().find(header.record_type)->schema_text;
  // The writer commits by rename only after the end marker verified; any failure before
  // leaves no output file.
  formats::RecordFileWriter file(output, header);
  std::string_view payload;
  while (reader.next(payload)) file.append(payload);
  const formats::FileFooter footer = file.commit();
  fmt::print("received {} {} records on topic '{}' (domain {}) into {}, content {}{}\n", footer.record_count,
             header.record_type, options.topic, options.domain_id, output, footer.content_hash,
             reader.duplicates_dropped() ? fmt::format(" ({} duplicates dropped)", reader.duplicates_dropped()) : "");
  return kExitOk;
}

void add_common_options(CLI::App* command, DdsArguments& arguments) {
  command->add_option("--topic", arguments.topic, "DDS topic of the stream (its control topic is TOPIC__control)")
      ->required();
  command->add_option("--stream", arguments.stream, "stream (shard) key within the topic; default: the topic name");
  arguments.domain_option =
      command
          ->add_option("--domain", arguments.domain,
                       "DDS domain id, 0..230 (default: $EXPLICA_DDS_DOMAIN, else 0); sender and receiver must agree")
          ->check(pipelines::flag_check(
              pipelines::integer_parameter("domain", 0, dds::kMaxDomainId, "0", "DDS domain"), "--domain"));
  arguments.timeout_option =
      command
          ->add_option("--timeout", arguments.timeout_seconds,
                       "seconds to wait for the other side to appear (default: $EXPLICA_DDS_TIMEOUT, else 30)")
          ->check(pipelines::flag_check(pipelines::real_parameter("timeout", 0.001, 1e7, "30", "seconds"), "--timeout"));
  command->add_option("--secure", arguments.secure,
                      "DDS Security with this identity folder (made by `explica dds keys init`, e.g. keys/NAME): "
                      "authenticated, access-controlled, encrypted; only peers of the same key folder meet");
}

// Wraps an action so that transport failures exit 2 with the message, like bad input.
int run_reporting(const std::function<int()>& action) {
  try {
    return action();
  } catch (const dds::DdsTransportError& e) {
    fmt::print(stderr, "explica: {}\n", e.what());
    return kExitBadInput;
  } catch (const security::SecurityError& e) {
    fmt::print(stderr, "explica: --secure: {}\n", e.what());
    return kExitBadInput;
  }
}

const CommandRegistration registration(60, [](CLI::App& app, int& exit_code) {
  auto* dds_cmd = app.add_subcommand(
      "dds",
      "Carry record streams between processes over DDS (Cyclone, config from $CYCLONEDDS_URI, "
      "default: explica's loopback config)");
  dds_cmd->require_subcommand(1);

  auto send_arguments = std::make_shared<DdsArguments>();
  auto path = std::make_shared<std::string>();
  auto max_rate = std::make_shared<double>(0);
  auto* send_cmd = dds_cmd->add_subcommand(
      "send",
      "Publish a record file's records as a stream: waits for the readers, sends header, records and end marker "
      "(count + content hash), returns once every reader acknowledged all. A reader lost mid-stream costs only its "
      "own stream: it is named (host, pid) and the others go on. Exit 0 ok, 2 bad input or transport failure (no "
      "reader in time, every reader vanished, signal)");
  send_cmd->add_option("FILE", *path, "record file to publish")->required()->check(CLI::ExistingFile);
  add_common_options(send_cmd, *send_arguments);
  send_arguments->readers_option = send_cmd->add_option(
      "--readers", send_arguments->readers,
      "matched readers to wait for before publishing (default: $EXPLICA_DDS_READERS, else 1)");
  send_arguments->readers_option->check(
      pipelines::flag_check(pipelines::integer_parameter("readers", 1, 1000, "1", "readers"), "--readers"));
  send_cmd->add_option("--batch-bytes", send_arguments->batch_bytes,
                       "bytes of records per DDS sample (default: $EXPLICA_DDS_BATCH_BYTES, else 65536)")
      ->check(pipelines::flag_check(
          pipelines::integer_parameter("batch_bytes", 1, dds::kMaxBatchBytes, "65536", "bytes"), "--batch-bytes"));
  send_cmd->add_option("--batch-latency-ms", send_arguments->batch_latency_ms,
                       "longest a record waits in an unsent batch, ms; 0 sends each record alone "
                       "(default: $EXPLICA_DDS_BATCH_LATENCY_MS, else 5)")
      ->check(pipelines::flag_check(pipelines::real_parameter("batch_latency_ms", 0, 10'000, "5", "ms"),
                                    "--batch-latency-ms"));
  send_cmd->add_option("--max-rate", *max_rate, "publish at most this many records per second (default: no limit)")
      ->check(pipelines::flag_check(pipelines::real_parameter("max_rate", 0, 1e9, "0", "records/s"), "--max-rate"));
  on_run(send_cmd, exit_code,
         [=] { return run_reporting([&] { return send(*path, *send_arguments, *max_rate); }); });

  auto receive_arguments = std::make_shared<DdsArguments>();
  auto output = std::make_shared<std::string>();
  auto* receive_cmd = dds_cmd->add_subcommand(
      "receive",
      "Receive one stream into a record file, in record order, duplicates dropped; the file is written only if the "
      "end marker's count and content hash match (then it has the sender's content hash). Exit 0 ok, 2 bad input "
      "or transport failure (no sender in time, sender vanished before its end marker, mismatch, signal)");
  add_common_options(receive_cmd, *receive_arguments);
  receive_cmd->add_option("-o,--output", *output, "record file to write")
      ->required()
      ->check(pipelines::output_folder_exists("-o"));
  on_run(receive_cmd, exit_code, [=] { return run_reporting([&] { return receive(*output, *receive_arguments); }); });
});

}  // namespace
}  // namespace explica::cli
