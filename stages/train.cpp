#include "stages/train.hpp"

#include <stdexcept>

#include "crf/feature_sequence_data.hpp"

namespace explica::stages {
namespace {

// Remembers the templates of the sequences passing through, and refuses a mixture.
class TemplateWatcher final : public formats::RecordSource<formats::FeatureSequence> {
 public:
  TemplateWatcher(formats::RecordSource<formats::FeatureSequence>& inner, const std::string* required)
      : inner_(inner), required_(required) {}
  bool next(formats::FeatureSequence& s) override {
    if (!inner_.next(s)) return false;
    if (required_ && s.templates != *required_)
      throw std::invalid_argument("sequence " + s.sequence_id + " was made with templates '" + s.templates +
                                  "', but the selection chose '" + *required_ + "'");
    if (templates_.empty()) templates_ = s.templates;
    else if (s.templates != templates_)
      throw std::runtime_error("sequence " + s.sequence_id + " was made with templates '" + s.templates +
                               "', earlier ones with '" + templates_ + "'");
    for (const auto& item : s.items) pair_labels_ = pair_labels_ || item.label.find('>') != std::string::npos;
    return true;
  }
  std::string templates_;
  bool pair_labels_ = false;

 private:
  formats::RecordSource<formats::FeatureSequence>& inner_;
  const std::string* required_;
};

}  // namespace

TrainResult train(formats::RecordSource<formats::FeatureSequence>& sequences, const crf::TrainerOptions& options,
                  const std::string* required_templates) {
  TemplateWatcher watched(sequences, required_templates);
  const crf::Dataset data = crf::read_feature_sequences(watched);
  if (data.sequence_count() == 0) throw std::runtime_error("no training sequences");
  TrainResult result;
  result.model = crf::train(data, crf::all_sequences(data), options, nullptr, &result.report);
  result.provenance = {{"templates", watched.templates_}, {"label_scheme", watched.pair_labels_ ? "pair" : "current"}};
  return result;
}

std::string provenance_value(const std::vector<formats::KeyValue>& training, const std::string& key,
                             const std::string& fallback) {
  for (const auto& kv : training)
    if (kv.key == key) return kv.value;
  return fallback;
}

}  // namespace explica::stages
