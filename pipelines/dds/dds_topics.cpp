#include "pipelines/dds/dds_topics.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include <unistd.h>

#include "pipelines/dds/dds_error.hpp"
#include "pipelines/dds/dds_qos.hpp"
#include "pipelines/dds/termination_signals.hpp"

namespace explica::dds {

dds_entity_t checked(dds_entity_t result, const std::string& what) {
  // Cyclone's own words ("Not Allowed By Security") say nothing of which rule refused.
  if (result == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
    throw DdsTransportError(fmt::format(
        "DDS Security: {} was refused: this identity's permissions document grants no such access", what));
  if (result < 0) throw DdsTransportError(fmt::format("DDS: {} failed: {}", what, dds_strretcode(result)));
  return result;
}

std::string control_topic_name(const std::string& topic) { return topic + "__control"; }

const char* default_cyclone_config_path() { return EXPLICA_DDS_DEFAULT_CONFIG; }

void ensure_cyclone_config() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* uri = std::getenv("CYCLONEDDS_URI");
    if (uri && *uri) return;
    if (!std::filesystem::exists(default_cyclone_config_path()))
      throw DdsTransportError(fmt::format("CYCLONEDDS_URI is not set and explica's default config {} is missing",
                                          default_cyclone_config_path()));
    ::setenv("CYCLONEDDS_URI", (std::string("file://") + default_cyclone_config_path()).c_str(), 0);
  });
}

namespace {
ParticipantProperties& process_properties() {
  static ParticipantProperties properties;
  return properties;
}
}  // namespace

void set_process_participant_properties(ParticipantProperties properties) {
  process_properties() = std::move(properties);
}
const ParticipantProperties& process_participant_properties() { return process_properties(); }

dds_entity_t create_participant_entity(std::uint32_t domain_id, const dds_qos_t* base, const ParticipantProperties& extra) {
  if (domain_id > kMaxDomainId)
    throw DdsTransportError(fmt::format("DDS domain id {} is out of range 0..{}", domain_id, kMaxDomainId));
  ensure_cyclone_config();
  Qos qos;
  if (base) dds_copy_qos(qos.get(), base);
  bool secure = false;
  for (const ParticipantProperties* list : {&process_participant_properties(), &extra})
    for (const auto& [name, value] : *list) {
      dds_qset_prop(qos.get(), name.c_str(), value.c_str());
      secure = secure || name.rfind("dds.sec.", 0) == 0;
    }
  const dds_entity_t handle = dds_create_participant(domain_id, qos.get(), nullptr);
  // The security plugins log their reason (expired, revoked, no grant, ...) through Cyclone's
  // tracing, on stderr with explica's config; the files were checked before (--secure).
  return checked(handle, fmt::format("creating a {}participant on domain {} (config {}){}", secure ? "secure " : "",
                                     domain_id,
                                     std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI") : "default",
                                     secure ? "; the DDS Security plugins refused it (their reason is logged above)"
                                            : ""));
}

Participant::Participant(std::uint32_t domain_id, const ParticipantProperties& extra)
    : handle_(create_participant_entity(domain_id, nullptr, extra)) {}

Participant::~Participant() {
  if (handle_ > 0) dds_delete(handle_);
}

StreamTopics create_stream_topics(dds_entity_t participant, const std::string& topic) {
  if (topic.empty()) throw DdsTransportError("DDS: empty topic name");
  StreamTopics topics;
  topics.data = checked(dds_create_topic(participant, &explica_dds_RecordBatch_desc, topic.c_str(), nullptr, nullptr),
                        "creating data topic '" + topic + "'");
  const std::string control = control_topic_name(topic);
  topics.control =
      checked(dds_create_topic(participant, &explica_dds_StreamControl_desc, control.c_str(), nullptr, nullptr),
              "creating control topic '" + control + "'");
  return topics;
}

namespace {

void set_data_qos(const Qos& qos) { set_reliable(qos, Durability::Volatile, 0, kStreamMaxBlocking); }
void set_control_qos(const Qos& qos) { set_reliable(qos, Durability::TransientLocal, 0, kStreamMaxBlocking); }

std::string topic_name(dds_entity_t topic) {
  char name[256] = "";
  dds_get_name(topic, name, sizeof name);
  return name;
}

}  // namespace

dds_entity_t create_data_writer(dds_entity_t participant, dds_entity_t topic) {
  Qos qos;
  set_data_qos(qos);
  return checked(dds_create_writer(participant, topic, qos.get(), nullptr),
                 "creating the data writer of topic '" + topic_name(topic) + "'");
}

std::string process_description() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown-host");
  return fmt::format("host {}, pid {}", host, static_cast<long>(::getpid()));
}

dds_entity_t create_data_reader(dds_entity_t participant, dds_entity_t topic) {
  Qos qos;
  set_data_qos(qos);
  // Who reads: a writer that loses this reader names the process (host, pid) in its message.
  const std::string who = process_description();
  dds_qset_userdata(qos.get(), who.data(), who.size());
  return checked(dds_create_reader(participant, topic, qos.get(), nullptr),
                 "creating the data reader of topic '" + topic_name(topic) + "'");
}

dds_entity_t create_control_writer(dds_entity_t participant, dds_entity_t topic) {
  Qos qos;
  set_control_qos(qos);
  return checked(dds_create_writer(participant, topic, qos.get(), nullptr),
                 "creating the control writer of topic '" + topic_name(topic) + "'");
}

dds_entity_t create_control_reader(dds_entity_t participant, dds_entity_t topic) {
  Qos qos;
  set_control_qos(qos);
  return checked(dds_create_reader(participant, topic, qos.get(), nullptr),
                 "creating the control reader of topic '" + topic_name(topic) + "'");
}

namespace {
char* text(const std::string& s) { return const_cast<char*>(s.c_str()); }
}  // namespace

explica_dds_StreamControl header_sample(const std::string& stream, const formats::FileHeader& header) {
  static const std::string empty;
  explica_dds_StreamControl sample{};
  sample.stream = text(stream);
  sample.kind = explica_dds_CONTROL_HEADER;
  sample.record_type = text(header.record_type);
  sample.schema_version = header.schema_version;
  sample.schema_hash = header.schema_hash;
  sample.schema_text = text(header.schema_text);
  sample.writer_version = text(header.writer_version);
  sample.parameters = text(header.parameters);
  sample.content_hash = text(empty);
  return sample;
}

explica_dds_StreamControl end_sample(const std::string& stream, const formats::FileFooter& end) {
  static const std::string empty;
  explica_dds_StreamControl sample{};
  sample.stream = text(stream);
  sample.kind = explica_dds_CONTROL_END;
  sample.record_type = text(empty);
  sample.schema_text = text(empty);
  sample.writer_version = text(empty);
  sample.parameters = text(empty);
  sample.record_count = end.record_count;
  sample.payload_bytes = end.payload_bytes;
  sample.content_hash = text(end.content_hash);
  return sample;
}

formats::FileHeader header_from_sample(const explica_dds_StreamControl& sample) {
  formats::FileHeader header;
  header.record_type = sample.record_type;
  header.schema_version = sample.schema_version;
  header.schema_hash = sample.schema_hash;
  header.schema_text = sample.schema_text;
  header.writer_version = sample.writer_version;
  header.parameters = sample.parameters;
  return header;
}

formats::FileFooter end_from_sample(const explica_dds_StreamControl& sample) {
  formats::FileFooter end;
  end.record_count = sample.record_count;
  end.payload_bytes = sample.payload_bytes;
  end.content_hash = sample.content_hash;
  return end;
}

void wait_for_acks(dds_entity_t writer, std::chrono::milliseconds timeout, const std::string& what) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const dds_return_t rc = dds_wait_for_acks(writer, DDS_MSECS(kPollInterval.count()));
    if (rc == DDS_RETCODE_OK) return;
    if (rc != DDS_RETCODE_TIMEOUT) checked(rc, "waiting for acknowledgements of " + what);
    throw_if_terminated();
    if (std::chrono::steady_clock::now() >= deadline)
      throw DdsTransportError(fmt::format("DDS: the readers did not acknowledge {} within {} ms", what, timeout.count()));
  }
}

void publish_control(dds_entity_t writer, const explica_dds_StreamControl& sample, std::chrono::milliseconds ack_timeout,
                     const std::string& what) {
  checked(dds_write(writer, &sample), "publishing " + what);
  wait_for_acks(writer, ack_timeout, what);
}

}  // namespace explica::dds
