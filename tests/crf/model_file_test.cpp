// Model files: round trip, corrupt files rejected, inconsistent records rejected.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "crf/model_file.hpp"
#include "crf_test_support.hpp"
#include "formats/record_file_stream.hpp"

namespace explica::crf {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("explica_crf_" + std::to_string(::getpid()) + "_" + name);
}

TEST(ModelFile, RoundTripKeepsEveryWeightAndName) {
  const Dataset data = testing::random_dataset(41, 10, 5, 12, 4, true);
  const Model model = testing::random_model(data, 42);
  const fs::path path = temp_path("roundtrip.model");
  save_model(path, model, {{"c2", "1"}});
  std::vector<formats::KeyValue> training;
  const Model loaded = load_model(path, &training);
  EXPECT_EQ(loaded.weights(), model.weights());
  EXPECT_EQ(loaded.attributes().names(), model.attributes().names());
  EXPECT_EQ(loaded.labels().names(), model.labels().names());
  EXPECT_EQ(loaded.index().attribute_begin, model.index().attribute_begin);
  EXPECT_EQ(loaded.index().feature_label, model.index().feature_label);
  ASSERT_EQ(training.size(), 1u);
  EXPECT_EQ(training[0].value, "1");
  for (std::size_t s = 0; s < data.sequence_count(); ++s)
    EXPECT_EQ(loaded.tag(loaded.encode(data, s)), model.tag(model.encode(data, s)));
  // Same model, same bytes.
  const fs::path again = temp_path("roundtrip2.model");
  save_model(again, model, {{"c2", "1"}});
  std::ifstream a(path, std::ios::binary), b(again, std::ios::binary);
  const std::string bytes_a((std::istreambuf_iterator<char>(a)), {}), bytes_b((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(bytes_a, bytes_b);
  fs::remove(path);
  fs::remove(again);
}

TEST(ModelFile, EveryFlippedByteIsRejected) {
  const Dataset data = testing::random_dataset(43, 3, 3, 4, 2, false);
  const Model model = testing::random_model(data, 44);
  const fs::path path = temp_path("corrupt.model");
  save_model(path, model);
  std::ifstream in(path, std::ios::binary);
  const std::string original((std::istreambuf_iterator<char>(in)), {});
  in.close();
  const fs::path bad = temp_path("corrupt_copy.model");
  const std::size_t stride = std::max<std::size_t>(1, original.size() / 64);
  for (std::size_t at = 0; at < original.size(); at += stride) {
    std::string bytes = original;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x20);
    std::ofstream(bad, std::ios::binary) << bytes;
    EXPECT_ANY_THROW(load_model(bad)) << "flipped byte " << at << " of " << original.size();
  }
  std::ofstream(bad, std::ios::binary) << original.substr(0, original.size() / 2);
  EXPECT_ANY_THROW(load_model(bad)) << "truncated file";
  fs::remove(path);
  fs::remove(bad);
}

TEST(ModelFile, CutModelSaysWhereTheFileEnds) {
  const Dataset data = testing::random_dataset(45, 3, 3, 4, 2, false);
  const fs::path path = temp_path("cut.model");
  save_model(path, testing::random_model(data, 46));
  std::ifstream in(path, std::ios::binary);
  const std::string original((std::istreambuf_iterator<char>(in)), {});
  in.close();
  const fs::path bad = temp_path("cut_copy.model");
  // Somewhere inside the model's one compressed frame (after the header, before the end marker).
  const std::size_t length = original.size() - 120;
  std::ofstream(bad, std::ios::binary) << original.substr(0, length);
  try {
    load_model(bad);
    FAIL() << "a cut model loaded";
  } catch (const formats::RecordFileError& e) {
    EXPECT_NE(std::string(e.what()).find("file ends at byte " + std::to_string(length) + " inside frame 0"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("records >= 0 lost"), std::string::npos) << e.what();
  }
  fs::remove(path);
  fs::remove(bad);
}

TEST(ModelFile, InconsistentRecordsAreRejected) {
  const Dataset data = testing::random_dataset(45, 3, 3, 4, 3, false);
  const CrfModel good = to_record(testing::random_model(data, 46));
  EXPECT_NO_THROW(from_record(good));
  auto broken = [&](auto mutate) {
    CrfModel r = good;
    mutate(r);
    return r;
  };
  EXPECT_THROW(from_record(broken([](CrfModel& r) { r.weights.pop_back(); })), ModelFileError);
  EXPECT_THROW(from_record(broken([](CrfModel& r) { r.feature_label[0] = 99; })), ModelFileError);
  EXPECT_THROW(from_record(broken([](CrfModel& r) { r.attribute_feature_begin.back() += 1; })), ModelFileError);
  EXPECT_THROW(from_record(broken([](CrfModel& r) { r.labels[1] = r.labels[0]; })), ModelFileError);
  EXPECT_THROW(from_record(broken([](CrfModel& r) { r.weights[0] = std::nan(""); })), ModelFileError);
}

TEST(ModelFile, WrongRecordTypeIsRejected) {
  const fs::path path = temp_path("not_a_model.rec");
  {
    formats::RecordFileSink<formats::Score> sink(path, "{}");
    sink.put(formats::Score{});
    sink.close();
  }
  EXPECT_ANY_THROW(load_model(path));
  EXPECT_ANY_THROW(load_model(temp_path("does_not_exist.model")));
  fs::remove(path);
}

TEST(ModelFile, VersionOneModelsStillLoadAndTagTheSame) {
  const Dataset data = testing::random_dataset(45, 8, 4, 10, 3, true);
  const Model model = testing::random_model(data, 46);
  CrfModelVersion1 old;
  old.labels = model.labels().names();
  old.attributes = model.attributes().names();
  old.attribute_feature_begin = model.index().attribute_begin;
  old.feature_label = model.index().feature_label;
  old.weights = model.weights();
  old.training = {{"c2", "0.5"}};
  const fs::path path = temp_path("version1.model");
  {
    formats::RecordFileSink<CrfModelVersion1> sink(path, "{}");
    sink.put(old);
    sink.close();
  }
  std::vector<formats::KeyValue> training;
  const Model loaded = load_model(path, &training);
  EXPECT_EQ(loaded.attributes().names(), model.attributes().names());
  EXPECT_EQ(loaded.weights(), model.weights());
  ASSERT_EQ(training.size(), 1u);
  EXPECT_EQ(training[0].value, "0.5");
  for (std::size_t s = 0; s < data.sequence_count(); ++s)
    EXPECT_EQ(loaded.tag(loaded.encode(data, s)), model.tag(model.encode(data, s)));
  fs::remove(path);
}

TEST(ModelFile, PackedNamesThatDoNotSpanTheirBytesAreRejected) {
  const Dataset data = testing::random_dataset(47, 3, 3, 4, 2, false);
  const Model model = testing::random_model(data, 48);
  CrfModel r = to_record(model);
  r.attribute_name_ends.back() += 1;
  EXPECT_THROW(from_record(r), ModelFileError);
  r = to_record(model);
  std::swap(r.attribute_name_ends.front(), r.attribute_name_ends.back());
  EXPECT_THROW(from_record(r), ModelFileError);
}

}  // namespace
}  // namespace explica::crf
