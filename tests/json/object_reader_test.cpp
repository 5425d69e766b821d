#include "vrf/json/object_reader.h"

#include <gtest/gtest.h>

#include "support/error_capture.h"

namespace vrf::json {
namespace {

template <typename Read>
std::string errorOf(const std::string& text, Read read) {
  const Json j = parseStrict(text, "f.json");
  const std::string error = test::inputErrorOf([&] {
    ObjectReader r(j, "top", "f.json", "(see the docs)");
    read(r);
    r.finish();
  });
  return error == test::kNoInputError ? std::string() : error;
}

TEST(ObjectReader, ReadsTypedFieldsAndLeavesAbsentOnesAlone) {
  const Json j = parseStrict(R"({"n": 2.5, "i": 7, "b": true, "f": 1, "s": "x", "v": [1, 2, 3], "a": [4, 5]})", "f.json");
  ObjectReader r(j, "", "f.json");
  double n = 0, absent = 9;
  int i = 0;
  bool b = false, f = false;
  std::string s;
  Vec3d v;
  std::array<double, 2> a{};
  EXPECT_TRUE(r.number("n", n, 0.0, 3.0));
  EXPECT_FALSE(r.number("missing", absent));
  EXPECT_TRUE(r.integer("i", i, 0, 10));
  EXPECT_TRUE(r.boolean("b", b));
  EXPECT_TRUE(r.flag("f", f));
  EXPECT_TRUE(r.nameOrPath("s", s));
  EXPECT_TRUE(r.vec3("v", v));
  EXPECT_TRUE(r.numbers("a", a));
  EXPECT_NO_THROW(r.finish());
  EXPECT_EQ(n, 2.5);
  EXPECT_EQ(absent, 9.0);
  EXPECT_EQ(i, 7);
  EXPECT_TRUE(b && f);
  EXPECT_EQ(s, "x");
  EXPECT_EQ(v, Vec3d(1, 2, 3));
  EXPECT_EQ(a[1], 5.0);
}

TEST(ObjectReader, ErrorsNameTheKeyPath) {
  EXPECT_EQ(errorOf(R"({"n": "3"})", [](ObjectReader& r) { double x; r.number("n", x); }), "f.json: top.n: must be a number");
  EXPECT_EQ(errorOf(R"({"n": 4})", [](ObjectReader& r) { double x; r.number("n", x, 0, 3); }),
            "f.json: top.n: must be in [0, 3], got 4");
  EXPECT_EQ(errorOf(R"({"i": 18446744073709551615})", [](ObjectReader& r) { int x; r.integer("i", x, 0, 10); }),
            "f.json: top.i: must be in [0, 10], got 18446744073709551615");
  EXPECT_EQ(errorOf(R"({"f": 2})", [](ObjectReader& r) { bool x; r.flag("f", x); }),
            "f.json: top.f: must be true, false, 0 or 1");
  EXPECT_EQ(errorOf(R"({"v": [1, 2]})", [](ObjectReader& r) { Vec3d x; r.vec3("v", x); }),
            "f.json: top.v: must be an array of 3 numbers");
  EXPECT_EQ(errorOf(R"({"c": {"deep": 1}})", [](ObjectReader& r) { r.child("c").finish(); }),
            "f.json: top.c.deep: unknown key (see the docs)");
  EXPECT_EQ(errorOf(R"({"k\u0000x": 1})", [](ObjectReader&) {}), "f.json: top.k\\u0000x: unknown key (see the docs)");
  EXPECT_EQ(errorOf(R"({"e": "c"})", [](ObjectReader& r) { int x = 0; r.choice("e", x, {{"a", 1}, {"b", 2}}); }),
            "f.json: top.e: must be one of a, b, got \"c\"");
}

TEST(ObjectReader, FilePathsRefuseNul) {
  EXPECT_EQ(errorOf(R"({"p": "mesh\u0000.vtu"})", [](ObjectReader& r) { std::string p; r.nameOrPath("p", p); }),
            "f.json: top.p: must not contain a NUL character (a name or path ends there), got \"mesh\\u0000.vtu\"");
  std::string text;
  EXPECT_EQ(errorOf(R"({"p": "mesh\u0000.vtu"})", [&](ObjectReader& r) { r.string("p", text); }), "");
  EXPECT_EQ(text.size(), 9u);  // plain strings may hold anything
}

}  // namespace
}  // namespace vrf::json
