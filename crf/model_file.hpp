#pragma once
// CRF models on disk: one CrfModel record in the project's record-file format (versioned by
// schema, framed with CRC32C, content-hashed; formats/record_file_format.hpp).  A corrupt or
// inconsistent file throws (formats::RecordFileError / ModelFileError); it never loads as a
// different model.  `explica records verify|cat` read it (stages/record_types.hpp lists both versions).
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "crf/model.hpp"
#include "formats/records.hpp"

namespace explica::crf {

// Version 2 packs the attribute names into one string (crf/dictionary.hpp's layout), so that
// loading a model allocates once for them instead of once per name; version 1 files (one string
// per attribute) still load.
struct CrfModel {
  static constexpr std::string_view type_name = "CrfModel";
  static constexpr std::uint32_t schema_version = 2;
  std::vector<std::string> labels;
  std::string attribute_names;                        // every attribute name's bytes, in id order
  std::vector<std::uint32_t> attribute_name_ends;     // where each name ends in attribute_names
  std::vector<std::uint32_t> attribute_feature_begin;  // size attributes + 1 (crf/feature_index.hpp)
  std::vector<std::uint32_t> feature_label;            // one per state feature
  std::vector<double> weights;                         // state, transition, START, END weights
  std::vector<formats::KeyValue> training;             // how it was trained (options, iterations, objective)
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("labels", self.labels);
    v("attribute_names", self.attribute_names);
    v("attribute_name_ends", self.attribute_name_ends);
    v("attribute_feature_begin", self.attribute_feature_begin);
    v("feature_label", self.feature_label);
    v("weights", self.weights);
    v("training", self.training);
  }
};

// The version 1 layout (one string per attribute name): load_model still reads it.
struct CrfModelVersion1 {
  static constexpr std::string_view type_name = "CrfModel";
  static constexpr std::uint32_t schema_version = 1;
  std::vector<std::string> labels;
  std::vector<std::string> attributes;
  std::vector<std::uint32_t> attribute_feature_begin;
  std::vector<std::uint32_t> feature_label;
  std::vector<double> weights;
  std::vector<formats::KeyValue> training;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("labels", self.labels);
    v("attributes", self.attributes);
    v("attribute_feature_begin", self.attribute_feature_begin);
    v("feature_label", self.feature_label);
    v("weights", self.weights);
    v("training", self.training);
  }
};

class ModelFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

CrfModel to_record(const Model& model, std::vector<formats::KeyValue> training = {});
// Checks every invariant of the feature layout; throws ModelFileError.
Model from_record(CrfModel record);

void save_model(const std::filesystem::path& path, const Model& model, std::vector<formats::KeyValue> training = {});
Model load_model(const std::filesystem::path& path, std::vector<formats::KeyValue>* training = nullptr);

}  // namespace explica::crf
