#include <gtest/gtest.h>

#include "formats/binary_codec.hpp"
#include "formats/json_view.hpp"
#include "formats/record_registry.hpp"
#include "tests/formats/test_records.hpp"

namespace explica::formats {
namespace {

// Equality through the codec itself would be circular; compare the JSON views instead, which
// come from a separate visitor.
template <class R>
void expect_round_trip(const R& record) {
  const std::string bytes = encode_record(record);
  const R decoded = decode_record<R>(bytes);
  EXPECT_EQ(to_json(decoded).dump(), to_json(record).dump());
  EXPECT_EQ(encode_record(decoded), bytes);
  const R from_text = from_json<R>(to_json(record));
  EXPECT_EQ(encode_record(from_text), bytes);
}

TEST(Codec, EveryRecordTypeRoundTrips) {
  for (int i = 0; i < 5; ++i) {
    expect_round_trip(test::sample_problem(i));
    expect_round_trip(test::sample_plan(i));
    expect_round_trip(test::sample_labeled_plan(i));
    expect_round_trip(test::sample_feature_sequence(i));
    expect_round_trip(test::sample_score(i));
  }
}

TEST(Codec, EmptyRecordsRoundTrip) {
  expect_round_trip(Problem{});
  expect_round_trip(Plan{});
  expect_round_trip(LabeledPlan{});
  expect_round_trip(FeatureSequence{});
  // Undefined scores (NaN) stay undefined: JSON null in, NaN out.
  const Score undefined{};
  const Score back = from_json<Score>(to_json(undefined));
  EXPECT_TRUE(std::isnan(back.theta_true));
}

// Records from JSON (the Python RecordWriter, label import) take exact types: a real, a
// negative number or a string in an integer field is refused naming the field, never truncated
// or wrapped into a count.
TEST(Codec, JsonOfTheWrongTypeIsRefusedNamingTheField) {
  const Json good = to_json(test::sample_plan(1));
  auto refused = [&](const std::string& pointer, const Json& value, const std::string& found) {
    Json bad = good;
    bad[Json::json_pointer(pointer)] = value;
    try {
      (void)from_json<Plan>(bad);
      ADD_FAILURE() << pointer << " = " << value.dump() << " was accepted";
    } catch (const DecodeError& e) {
      const std::string name = pointer.substr(pointer.rfind('/') + 1);
      EXPECT_NE(std::string(e.what()).find("'" + name + "'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(found), std::string::npos) << e.what();
    }
  };
  refused("/statistics/expansions", 2.5, "the real 2.5");
  refused("/statistics/expansions", 3.0, "the real 3.0");
  refused("/statistics/expansions", -1, "the integer -1");
  refused("/statistics/generated", "7", "a string");
  refused("/plan_id", 5, "the integer 5");
  refused("/cost", "1", "a string");
  refused("/actions", Json::array({1}), "the integer 1");
  Json fine = good;
  fine["cost"] = 4;  // an integer where a real is meant is a number
  EXPECT_EQ(from_json<Plan>(fine).cost, 4.0);
}

TEST(Codec, TruncatedPayloadIsAnErrorNamingTheField) {
  const std::string bytes = encode_record(test::sample_plan(3));
  for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
    EXPECT_THROW(decode_record<Plan>(std::string_view(bytes).substr(0, cut)), DecodeError) << "cut at " << cut;
  }
  try {
    decode_record<Plan>(std::string_view(bytes).substr(0, 2));
    FAIL();
  } catch (const DecodeError& e) {
    EXPECT_NE(std::string(e.what()).find("plan_id"), std::string::npos) << e.what();
  }
}

TEST(Codec, TrailingBytesAreAnError) {
  std::string bytes = encode_record(test::sample_score(1));
  bytes.push_back('x');
  EXPECT_THROW(decode_record<Score>(bytes), DecodeError);
}

TEST(Codec, AbsurdLengthDoesNotAllocate) {
  std::string bytes = encode_record(Problem{});
  bytes[0] = '\xff';
  bytes[1] = '\xff';
  bytes[2] = '\xff';
  bytes[3] = '\x7f';
  EXPECT_THROW(decode_record<Problem>(bytes), DecodeError);
}

TEST(Schema, HashesAreStableAndDistinct) {
  // A changed hash means the schema changed: bump the record's schema_version with it.
  EXPECT_NE(schema_hash<Problem>(), schema_hash<Plan>());
  EXPECT_NE(schema_hash<Plan>(), schema_hash<LabeledPlan>());
  EXPECT_EQ(schema_hash<Problem>(), schema_hash_of(schema_text<Problem>()));
  const std::string text = schema_text<LabeledPlan>();
  // Nested types precede their users, each once.
  EXPECT_LT(text.find("struct Problem {"), text.find("struct Plan {"));
  EXPECT_EQ(text.find("struct Problem {"), text.rfind("struct Problem {"));
  EXPECT_NE(text.find("sequence<StepLabel> labels;"), std::string::npos);
}

TEST(Registry, DecodesTheTypesAddedToIt) {
  // Which types explica has is stages/record_types.hpp's list (tested in
  // tests/pipelines/extension_points_test.cpp); this layer's registry knows what it is given.
  RecordTypeRegistry registry;
  registry.add<Problem>();
  registry.add<Plan>();
  for (const char* name : {"Problem", "Plan"}) {
    const auto* info = registry.find(name);
    ASSERT_NE(info, nullptr) << name;
    EXPECT_EQ(info->schema_version, 1u);
  }
  EXPECT_EQ(registry.find("Score"), nullptr);
  const auto* plan = registry.find("Plan");
  const Json j = plan->payload_to_json(encode_record(test::sample_plan(2)));
  EXPECT_EQ(j["plan_id"], "plan-2");
  EXPECT_EQ(j["problem"]["problem_id"], "rover-2");
  EXPECT_EQ(plan->payload_to_json(plan->json_to_payload(j)), j);
  EXPECT_TRUE(plan->made_by_users);
  EXPECT_EQ(plan->action_names, "/actions");
  EXPECT_EQ(plan->action_labels, "");
}

struct VersionedV1 {
  static constexpr std::string_view type_name = "RegistryTestVersioned";
  static constexpr std::uint32_t schema_version = 1;
  std::string text;
  template <class Self, class V>
  static void fields(Self& self, V& v) { v("text", self.text); }
};
struct VersionedV2 {
  static constexpr std::string_view type_name = "RegistryTestVersioned";
  static constexpr std::uint32_t schema_version = 2;
  std::vector<std::string> texts;
  template <class Self, class V>
  static void fields(Self& self, V& v) { v("texts", self.texts); }
};

TEST(Registry, KeepsOlderSchemaVersionsBesideTheNewest) {
  RecordTypeRegistry registry;
  registry.add<VersionedV2>();
  registry.add<VersionedV1>();  // registration order does not decide which is newest
  ASSERT_NE(registry.find("RegistryTestVersioned"), nullptr);
  EXPECT_EQ(registry.find("RegistryTestVersioned")->schema_version, 2u);
  const auto* old = registry.find("RegistryTestVersioned", 1);
  ASSERT_NE(old, nullptr);
  EXPECT_EQ(old->payload_to_json(encode_record(VersionedV1{"kept"}))["text"], "kept");
  EXPECT_EQ(registry.find("RegistryTestVersioned", 3), nullptr);
  EXPECT_EQ(registry.find("NoSuchType", 1), nullptr);
  ASSERT_EQ(registry.newest_in_order().size(), 1u);
  EXPECT_EQ(registry.newest_in_order()[0]->schema_version, 2u);
}

}  // namespace
}  // namespace explica::formats
