// The typed JSON accessors every reader uses (formats/json_fields.hpp): exact integers (no
// truncation of reals, no wrap), strings only strings, UTF-8 checked before parsing with the
// field that holds the bad byte named.
#include <gtest/gtest.h>

#include <functional>

#include "formats/json_fields.hpp"

namespace explica::formats {
namespace {

using J = nlohmann::json;

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const JsonFieldError& e) {
    return e.what();
  }
  return "";
}

TEST(JsonFields, IntegersAreExactAndInRange) {
  const J j = J::parse(R"({"a":3,"b":1.5,"c":2.0,"d":-1,"e":18446744073709551615,"f":"4","g":4294967296})");
  const JsonFields<J> f(j, "f.json: ");
  EXPECT_EQ(f.integer("a"), 3);
  EXPECT_EQ(f.unsigned_integer("e"), 18446744073709551615u);
  EXPECT_EQ(refusal([&] { f.integer("b"); }), "f.json: field 'b' must be an integer (written without a fraction), found the real 1.5");
  EXPECT_NE(refusal([&] { f.integer("c"); }).find("found the real 2.0"), std::string::npos);
  EXPECT_NE(refusal([&] { f.unsigned_integer("d"); }).find("field 'd' must be a whole number"), std::string::npos);
  EXPECT_NE(refusal([&] { f.integer("e"); }).find("must be an integer from"), std::string::npos) << "no wrap to -1";
  EXPECT_NE(refusal([&] { f.int_field("g"); }).find("must be an integer from -2147483648 to 2147483647"),
            std::string::npos);
  EXPECT_EQ(refusal([&] { f.integer("f"); }), "f.json: field 'f' must be an integer (written without a fraction), found a string");
  EXPECT_EQ(refusal([&] { f.integer("z"); }), "f.json: missing field 'z'");
}

TEST(JsonFields, StringsAreOnlyStringsAndNestedFieldsAreNamedByTheirPath) {
  const J j = J::parse(R"({"s":"x","n":7,"o":{"list":["a",null]}})");
  const JsonFields<J> f(j, "");
  EXPECT_EQ(f.string("s"), "x");
  EXPECT_EQ(refusal([&] { f.string("n"); }), "field 'n' must be a string, found the integer 7");
  EXPECT_EQ(refusal([&] { f.object("o").strings("list"); }), "field 'o.list[1]' must be a string, found null");
  EXPECT_EQ(refusal([&] { f.object("s"); }), "field 's' must be an object, found a string");
}

TEST(JsonFields, IllFormedUtf8IsFoundBeforeParsingAndNamedByItsField) {
  EXPECT_EQ(first_invalid_utf8("plain \xc3\xa9 \xf0\x9f\x98\x80"), std::string_view::npos);
  EXPECT_EQ(first_invalid_utf8("ab\xc0\xaf"), 2u);    // overlong
  EXPECT_EQ(first_invalid_utf8("\xf4\x90\x80\x80"), 0u);  // above U+10FFFF
  EXPECT_EQ(first_invalid_utf8("a\xe2\x82"), 1u);     // cut short
  EXPECT_EQ(refusal([] { parse_json_text("{\"k\":{\"v\":[\"ok\",\"b\xff\"]}}", "body: "); }),
            "body: field 'k.v[1]': not valid UTF-8 (byte 18 is 0xFF)");
  EXPECT_EQ(refusal([] { parse_json_text("{\"k\xff\":1}", "body: "); }), "body: a key is not valid UTF-8 (byte 3 is 0xFF)");
  EXPECT_EQ(refusal([] { parse_json_text("\xff", "body: "); }), "body: not valid UTF-8 (byte 0 is 0xFF)");
  // The message can always be dumped as JSON (what the labeling server replies with).
  const std::string m = refusal([] { parse_json_text("{\"a\":1,", "body: "); });
  EXPECT_EQ(m.rfind("body: not JSON: ", 0), 0u) << m;
  EXPECT_NO_THROW(J({{"error", m}}).dump());
}

}  // namespace
}  // namespace explica::formats
