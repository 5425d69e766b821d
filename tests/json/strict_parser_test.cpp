#include "vrf/json/strict_parser.h"

#include <gtest/gtest.h>

#include "support/error_capture.h"

#include "vrf/core/error.h"

namespace vrf::json {
namespace {

std::string errorOf(const std::string& text) {
  const std::string error = test::inputErrorOf([&] { parseStrict(text, "f.json"); });
  return error == test::kNoInputError ? std::string() : error;
}

std::string nested(int depth) { return std::string(static_cast<std::size_t>(depth), '[') + std::string(static_cast<std::size_t>(depth), ']'); }

TEST(StrictParser, ParsesOrdinaryDocuments) {
  const Json j = parseStrict(R"({"a": [1, 2.5, -3], "b": {"c": "x\u0041"}, "d": null, "e": true})", "f.json");
  EXPECT_EQ(j["a"][1].get<double>(), 2.5);
  EXPECT_EQ(j["a"][2].get<int>(), -3);
  EXPECT_EQ(j["b"]["c"].get<std::string>(), "xA");
  EXPECT_TRUE(j["d"].is_null());
  EXPECT_EQ(parseStrict("[[1], {\"a\": [{}]}]", "f.json")[1]["a"][0], Json::object());
}

TEST(StrictParser, NestingIsCappedWhileParsing) {
  EXPECT_NO_THROW(parseStrict(nested(kMaxNestingDepth), "f.json"));
  EXPECT_EQ(errorOf(nested(kMaxNestingDepth + 1)), "f.json: line 1, column 65: nested deeper than 64 levels");
  // 100,000 levels used to overflow the stack in later recursive walks; now refused at level 65.
  EXPECT_EQ(errorOf(nested(100000)), "f.json: line 1, column 65: nested deeper than 64 levels");
  std::string objects;
  for (int i = 0; i < 100000; ++i) objects += "{\"k\":";
  EXPECT_NE(errorOf(objects).find("nested deeper than 64 levels"), std::string::npos);
}

TEST(StrictParser, DuplicateKeysNameTheKeyAndBothPlaces) {
  EXPECT_EQ(errorOf("{\"a\": 1,\n \"a\": 2}"), "f.json: a: duplicate key (at line 1, column 2 and at line 2, column 2)");
  EXPECT_EQ(errorOf(R"({"camera": {"position": [0, 0, 1], "view_up": [0, 1, 0], "position": [1, 0, 0]}})"),
            "f.json: camera.position: duplicate key (at line 1, column 13 and at line 1, column 58)");
  EXPECT_EQ(errorOf(R"({"list": [{"k": 1}, {"k": 1, "k\"": 2, "k": 3}]})"),
            "f.json: list[1].k: duplicate key (at line 1, column 22 and at line 1, column 40)");
  // The same key in different objects is fine.
  EXPECT_NO_THROW(parseStrict(R"({"a": {"x": 1}, "b": {"x": 2}, "x": 3})", "f.json"));
}

TEST(StrictParser, NumbersBeyondADoubleAreInputErrors) {
  EXPECT_EQ(errorOf(R"({"x": 1e400})"), "f.json: x: number out of range: 1e400");
  EXPECT_EQ(errorOf(R"({"a": {"b": [1, -2e308]}})"), "f.json: a.b[1]: number out of range: -2e308");
  EXPECT_EQ(errorOf("1e999"), "f.json: value: number out of range: 1e999");
  // Integers too large for 64 bits are read as doubles, as JSON allows.
  EXPECT_DOUBLE_EQ(parseStrict("123456789012345678901234567890", "f.json").get<double>(), 1.2345678901234568e29);
  EXPECT_EQ(parseStrict("1e-400", "f.json").get<double>(), 0.0);  // underflow is a harmless zero
}

TEST(StrictParser, SyntaxErrorsGiveTheByte) {
  EXPECT_EQ(errorOf(R"({"input": "m.vtu",)"), "f.json: byte 19: invalid JSON");
  EXPECT_EQ(errorOf(""), "f.json: byte 1: invalid JSON");
  EXPECT_EQ(errorOf("{} x"), "f.json: byte 4: invalid JSON");
}

TEST(StrictParser, IfJsonLetsNonJsonThroughButNotHostileJson) {
  EXPECT_FALSE(parseStrictIfJson("eigen", "--set model").has_value());
  EXPECT_FALSE(parseStrictIfJson("[1, 2", "--set a").has_value());
  EXPECT_EQ(parseStrictIfJson("[1, 2]", "--set a")->size(), 2u);
  EXPECT_THROW(parseStrictIfJson("1e400", "--set a"), InputError);
  EXPECT_THROW(parseStrictIfJson(nested(1000), "--set a"), InputError);
  EXPECT_THROW(parseStrictIfJson(R"({"k": 1, "k": 2})", "--set a"), InputError);
}

TEST(StrictParser, PrintableEscapesControlCharacters) {
  EXPECT_EQ(printable(std::string("a\0b\n", 4)), "a\\u0000b\\u000a");
  EXPECT_EQ(printable("plain é"), "plain é");
  EXPECT_EQ(lineColumn("ab\ncd", 4), "line 2, column 2");
}

// Expected offsets from Unicode's table of well-formed UTF-8 byte sequences (Table 3-7).
TEST(StrictParser, FirstInvalidUtf8FollowsUnicodesTable) {
  const auto npos = std::string_view::npos;
  EXPECT_EQ(firstInvalidUtf8("plain"), npos);
  EXPECT_EQ(firstInvalidUtf8("\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80 \xf4\x8f\xbf\xbf"), npos);  // é € 😀 U+10FFFF
  EXPECT_EQ(firstInvalidUtf8("ab\xa1"), 2u);              // stray continuation byte
  EXPECT_EQ(firstInvalidUtf8("\xc0\xaf"), 0u);           // overlong '/'
  EXPECT_EQ(firstInvalidUtf8("x\xe0\x80\xaf"), 1u);     // overlong three-byte form
  EXPECT_EQ(firstInvalidUtf8("\xed\xa0\x80"), 0u);      // surrogate U+D800
  EXPECT_EQ(firstInvalidUtf8("\xf4\x90\x80\x80"), 0u); // U+110000
  EXPECT_EQ(firstInvalidUtf8("\xf5\x80\x80\x80"), 0u);
  EXPECT_EQ(firstInvalidUtf8("ok\xe2\x82"), 2u);         // truncated at the end
}

}  // namespace
}  // namespace vrf::json
