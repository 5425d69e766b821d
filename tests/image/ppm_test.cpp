#include "vrf/image/ppm.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "vrf/core/error.h"

namespace vrf::image {
namespace {

namespace fs = std::filesystem;

TEST(Ppm, EncodesPreviewCodesAsP6) {
  Image image(2, 1);
  image.at(0, 0, 0) = 0.5f;  // R of pixel 0
  image.at(1, 0, 1) = 1.0f;  // G of pixel 1
  image.fill(3, 0.25f);      // alpha is dropped
  PreviewOptions options;
  options.writeAlpha = true;
  EXPECT_EQ(encodePpm(encodePreview(image, options)), std::string("P6\n2 1\n255\n\xbc\x00\x00\x00\xff\x00", 17));
  options.bitDepth = 16;
  EXPECT_EQ(encodePpm(encodePreview(image, options)),
            std::string("P6\n2 1\n65535\n\xbc\x40\0\0\0\0\0\0\xff\xff\0\0", 25));  // 48192 = 0xbc40
}

TEST(Ppm, WriteReadRoundTripGivesCodesOverMaxval) {
  const test::TemporaryDirectory dir("ppm");
  const fs::path path = dir / "round-trip.ppm";
  Image image(3, 2);
  image.fill(0, 0.5f);
  image.at(2, 1, 2) = 1.0f;
  writePpm(image, path);
  const Image back = readPpm(path);
  ASSERT_EQ(back.channelNames(), (std::vector<std::string>{"R", "G", "B"}));
  ASSERT_EQ(back.width(), 3);
  ASSERT_EQ(back.height(), 2);
  EXPECT_EQ(back.at(1, 0, 0), 188.0f / 255.0f);
  EXPECT_EQ(back.at(1, 0, 1), 0.0f);
  EXPECT_EQ(back.at(2, 1, 2), 1.0f);
  EXPECT_EQ(back.at(1, 1, 2), 0.0f);
}

TEST(Ppm, ParsesCommentsAnyMaxvalAndSixteenBits) {
  const Image eight = decodePpm(std::string("P6 # made by hand\n1 1\n# max\n100\n\x32\x00\x64", 35), "a.ppm");
  EXPECT_EQ(eight.at(0, 0, 0), 0.5f);
  EXPECT_EQ(eight.at(0, 0, 2), 1.0f);
  const Image wide = decodePpm(std::string("P6\n1 1\n1000\n\x01\xf4\x00\x00\x03\xe8", 18), "b.ppm");
  EXPECT_EQ(wide.at(0, 0, 0), 0.5f);  // 500 / 1000
  EXPECT_EQ(wide.at(0, 0, 2), 1.0f);
}

TEST(Ppm, MalformedOrTruncatedFilesAreOneLineInputErrors) {
  EXPECT_EQ(test::inputErrorOf([] { decodePpm("P3\n1 1\n255\n0 0 0", "a.ppm"); }), "a.ppm: not a binary PPM file (expected P6)");
  EXPECT_EQ(test::inputErrorOf([] { decodePpm("P6\n2 1\n255\nabc", "a.ppm"); }),
            "a.ppm: pixels: file is truncated: expected 6 raster bytes, found 3");
  EXPECT_EQ(test::inputErrorOf([] { decodePpm("P6\n2", "a.ppm"); }), "a.ppm: header: expected height");
  EXPECT_EQ(test::inputErrorOf([] { decodePpm("P6\n1 1\n70000\n", "a.ppm"); }), "a.ppm: header: maxval must be 1..65535");
  EXPECT_EQ(test::inputErrorOf([] { decodePpm("P6\n1 1\n255", "a.ppm"); }), "a.ppm: header: expected one whitespace byte after maxval");
  EXPECT_EQ(test::inputErrorOf([] { decodePpm(std::string("P6\n1 1\n10\n\x0b\x00\x00", 13), "a.ppm"); }), "a.ppm: pixels: sample 11 exceeds maxval");
  EXPECT_EQ(test::inputErrorOf([] { decodePpm("P6\n99999999 99999999\n255\n", "a.ppm"); }).rfind("a.ppm: header: image size", 0), 0u);
  EXPECT_EQ(test::inputErrorOf([] { decodePpm("P6\n1234567890 1\n255\n", "a.ppm"); }), "a.ppm: header: width is too large");
}

}  // namespace
}  // namespace vrf::image
