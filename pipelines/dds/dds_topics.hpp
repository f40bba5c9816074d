#pragma once
// The DDS entities of a record stream: participant, the two topics and their QoS.  Writer and
// reader (and tests that publish raw samples) build them here so that their QoS cannot drift
// apart and fail to match.
#include <dds/dds.h>

#include <string>
#include <utility>
#include <vector>

#include "formats/record_file_format.hpp"
#include "pipelines/dds/dds_stream_options.hpp"
#include "record_stream_topics.h"

namespace explica::dds {

// Points CYCLONEDDS_URI at explica's loopback config (formats/dds/cyclonedds-loopback.xml)
// unless the environment already sets it, so that every process of a pipeline shares one
// config.  Called before the first participant is created.
void ensure_cyclone_config();
const char* default_cyclone_config_path();

// Participant QoS properties (name, value): DDS Security's dds.sec.* settings
// (pipelines/security/) or any other Cyclone participant property.
using ParticipantProperties = std::vector<std::pair<std::string, std::string>>;

// Properties every participant this process creates gets, before its own `extra` ones; set by
// `--secure DIR` (pipelines/security/secure_participant.hpp) before the first participant.
void set_process_participant_properties(ParticipantProperties properties);
const ParticipantProperties& process_participant_properties();

// Creates a participant on `domain_id` (checked) with explica's Cyclone config: `base`'s QoS (or
// none), then the process's properties, then `extra`.  Every participant explica makes, record
// streams' and distributed runs' alike, is created here.
dds_entity_t create_participant_entity(std::uint32_t domain_id, const dds_qos_t* base, const ParticipantProperties& extra);

// Owns a participant; deleting it deletes every entity created under it.
class Participant {
 public:
  explicit Participant(std::uint32_t domain_id, const ParticipantProperties& extra = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  dds_entity_t handle() const { return handle_; }

 private:
  dds_entity_t handle_ = 0;
};

struct StreamTopics {
  dds_entity_t data = 0;
  dds_entity_t control = 0;
};
StreamTopics create_stream_topics(dds_entity_t participant, const std::string& topic);

// Bulk data (RecordBatch samples): reliable, volatile, KEEP_ALL.  Volatile keeps the writer's
// memory flat (acked samples leave its history cache; the cache's watermarks block dds_write =
// flow control); KEEP_ALL on both ends means no sample is ever replaced.
dds_entity_t create_data_writer(dds_entity_t participant, dds_entity_t topic);
dds_entity_t create_data_reader(dds_entity_t participant, dds_entity_t topic);
// "host H, pid P": what a data reader announces in its QoS user data, so that a writer that
// loses it can say which process it lost.
std::string process_description();
// Control: reliable, transient-local, so a reader that joins late still gets the header and
// end marker; it holds two small samples per stream.
dds_entity_t create_control_writer(dds_entity_t participant, dds_entity_t topic);
dds_entity_t create_control_reader(dds_entity_t participant, dds_entity_t topic);

// Control samples <-> the record file header and end marker they describe.  The strings of a
// control sample point into `header` / `end`, which must outlive it.
explica_dds_StreamControl header_sample(const std::string& stream, const formats::FileHeader& header);
explica_dds_StreamControl end_sample(const std::string& stream, const formats::FileFooter& end);
formats::FileHeader header_from_sample(const explica_dds_StreamControl& sample);
formats::FileFooter end_from_sample(const explica_dds_StreamControl& sample);

// Publishes a control sample; waits (polling for signals) until every matched reader acked it.
void publish_control(dds_entity_t writer, const explica_dds_StreamControl& sample, std::chrono::milliseconds ack_timeout,
                     const std::string& what);
// Waits (polling for signals) until every matched reader acknowledged what `writer` wrote.
void wait_for_acks(dds_entity_t writer, std::chrono::milliseconds timeout, const std::string& what);

}  // namespace explica::dds
