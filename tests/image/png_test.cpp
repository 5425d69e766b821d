#include "vrf/image/png.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"

namespace vrf::image {
namespace {

namespace fs = std::filesystem;

// Hand-made PNGs (zlib-compressed IDAT, valid CRCs) for the layouts our writer never produces.
// 2x1 gray 8-bit: 0, 200.
const unsigned char kGray8[] = {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 
0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x01, 0x08, 0x00, 0x00, 0x00, 0x00, 
0xd1, 0x49, 0x20, 0x56, 0x00, 0x00, 0x00, 0x0b, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x60, 0x38, 
0x01, 0x00, 0x00, 0xcb, 0x00, 0xc9, 0x69, 0xc8, 0xc3, 0x6c, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 
0x44, 0xae, 0x42, 0x60, 0x82};
// 2x1 gray+alpha 8-bit: (10, 255), (20, 0).
const unsigned char kGrayAlpha8[] = {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 
0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x01, 0x08, 0x04, 0x00, 0x00, 
0x00, 0x5e, 0x2b, 0xb7, 0x01, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0xe0, 
0xfa, 0x2f, 0xc2, 0x00, 0x00, 0x03, 0x52, 0x01, 0x1e, 0xd3, 0x94, 0x3d, 0x88, 0x00, 0x00, 0x00, 0x00, 
0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
// 2x1 palette 8-bit, indices 1, 0; palette (1,2,3), (250,128,7); tRNS alphas 64, 255.
const unsigned char kPalette[] = {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 
0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x01, 0x08, 0x03, 0x00, 0x00, 
0x00, 0xc3, 0xfc, 0x8f, 0xb8, 0x00, 0x00, 0x00, 0x06, 0x50, 0x4c, 0x54, 0x45, 0x01, 0x02, 0x03, 0xfa, 
0x80, 0x07, 0x1b, 0xfa, 0x6d, 0x0a, 0x00, 0x00, 0x00, 0x02, 0x74, 0x52, 0x4e, 0x53, 0x40, 0xff, 0xab, 
0xe8, 0x6d, 0xb0, 0x00, 0x00, 0x00, 0x0b, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x60, 0x64, 0x00, 
0x00, 0x00, 0x05, 0x00, 0x02, 0xd1, 0x66, 0x33, 0x78, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 
0xae, 0x42, 0x60, 0x82};
// 1x1 gray 16-bit: 0x1234.
const unsigned char kGray16[] = {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 
0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x10, 0x00, 0x00, 0x00, 
0x00, 0x6a, 0xee, 0x47, 0x16, 0x00, 0x00, 0x00, 0x0b, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x10, 
0x32, 0x01, 0x00, 0x00, 0x5b, 0x00, 0x47, 0x96, 0xfb, 0x1b, 0x65, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 
0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
// 8x1 gray 1-bit: bits 10110000.
const unsigned char kGray1[] = {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 
0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00, 
0xcb, 0x7b, 0xd2, 0xee, 0x00, 0x00, 0x00, 0x0a, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0xd8, 0x00, 
0x00, 0x00, 0xb2, 0x00, 0xb1, 0x55, 0x0a, 0xe8, 0x2a, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 
0xae, 0x42, 0x60, 0x82};
// 2x2 RGB 8-bit, Adam7 interlaced: (1,2,3) (4,5,6) / (7,8,9) (10,11,12).
const unsigned char kInterlaced[] = {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 
0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x08, 0x02, 0x00, 0x00, 
0x01, 0x8a, 0xd3, 0xaa, 0xe5, 0x00, 0x00, 0x00, 0x17, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x60, 
0x64, 0x62, 0x66, 0x60, 0x61, 0x65, 0x63, 0x60, 0xe7, 0xe0, 0xe4, 0xe2, 0xe6, 0x01, 0x00, 0x01, 0x96, 
0x00, 0x4f, 0x90, 0xb4, 0xab, 0x70, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 
0x82};

std::string_view bytesOf(const unsigned char* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The decoded codes of channel c, row-major (value * maxCode, which must be an integer).
std::vector<int> codesOf(const Image& image, int c, float maxCode) {
  std::vector<int> codes;
  for (float v : image.plane(c)) {
    const float code = v * maxCode;
    EXPECT_EQ(code, std::round(code));
    codes.push_back(static_cast<int>(std::lround(code)));
  }
  return codes;
}

class PngFile : public ::testing::Test {
 protected:
  test::TemporaryDirectory scratch_{"png"};
  const fs::path dir_ = scratch_.path();
};

// Pixels (x, 0) hold linear value values[x] in R, G, B; the bottom row is all 1.
Image twoRows(const std::vector<float>& values) {
  Image image(static_cast<int>(values.size()), 2);
  image.fill(1.0f);
  for (std::size_t x = 0; x < values.size(); ++x)
    for (int c = 0; c < 3; ++c) image.at(static_cast<int>(x), 0, c) = values[x];
  return image;
}

TEST_F(PngFile, WriteThenReadGivesTheEncodedCodes) {
  const fs::path path = dir_ / "preview.png";
  writePngPreview(twoRows({0.0f, 1.0f, 0.5f, 0.0031308f, 0.18f, 2.0f}), path);
  const Image back = readPng(path);
  ASSERT_EQ(back.width(), 6);
  ASSERT_EQ(back.height(), 2);
  EXPECT_EQ(back.channelNames(), (std::vector<std::string>{"R", "G", "B"}));
  const std::vector<int> top{0, 255, 188, 10, 118, 255};
  std::vector<int> expected = top;
  expected.insert(expected.end(), 6, 255);  // the bottom row: row 0 stays the top row
  for (int c = 0; c < 3; ++c) EXPECT_EQ(codesOf(back, c, 255.0f), expected);
  EXPECT_EQ(back.at(2, 0, 0), 188.0f / 255.0f);
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir_)) files.push_back(entry.path().filename().string());
  EXPECT_EQ(files, (std::vector<std::string>{"preview.png"}));  // no temporary left behind
}

TEST_F(PngFile, ExposureAlphaAndSixteenBits) {
  Image image(2, 1);
  image.fill(0.25f);
  image.at(1, 0, 3) = 0.5f;
  PreviewOptions options;
  options.exposure = 1.0f;
  options.writeAlpha = true;
  writePngPreview(image, dir_ / "rgba.png", options);
  Image back = readPng(dir_ / "rgba.png");
  ASSERT_EQ(back.channelNames(), (std::vector<std::string>{"R", "G", "B", "A"}));
  EXPECT_EQ(codesOf(back, 0, 255.0f), (std::vector<int>{188, 188}));  // 0.25 * 2 -> 0.5 -> 188
  EXPECT_EQ(codesOf(back, 3, 255.0f), (std::vector<int>{64, 128}));

  options.bitDepth = 16;
  options.exposure = 0.0f;
  image.fill(0, 0.5f);
  writePngPreview(image, dir_ / "deep.png", options);
  back = readPng(dir_ / "deep.png");
  EXPECT_EQ(codesOf(back, 0, 65535.0f), (std::vector<int>{48192, 48192}));
  EXPECT_EQ(codesOf(back, 3, 65535.0f), (std::vector<int>{16384, 32768}));
}

TEST(PngDecode, ExpandsGrayAlphaPaletteAndLowBitDepths) {
  Image gray = decodePng(bytesOf(kGray8, sizeof kGray8), "gray.png");
  EXPECT_EQ(gray.channelNames(), (std::vector<std::string>{"R", "G", "B"}));
  for (int c = 0; c < 3; ++c) EXPECT_EQ(codesOf(gray, c, 255.0f), (std::vector<int>{0, 200}));

  Image grayAlpha = decodePng(bytesOf(kGrayAlpha8, sizeof kGrayAlpha8), "ga.png");
  EXPECT_EQ(grayAlpha.channelNames(), (std::vector<std::string>{"R", "G", "B", "A"}));
  EXPECT_EQ(codesOf(grayAlpha, 2, 255.0f), (std::vector<int>{10, 20}));
  EXPECT_EQ(codesOf(grayAlpha, 3, 255.0f), (std::vector<int>{255, 0}));  // straight alpha: colour kept

  Image palette = decodePng(bytesOf(kPalette, sizeof kPalette), "palette.png");
  ASSERT_EQ(palette.channelCount(), 4);
  EXPECT_EQ(codesOf(palette, 0, 255.0f), (std::vector<int>{250, 1}));
  EXPECT_EQ(codesOf(palette, 1, 255.0f), (std::vector<int>{128, 2}));
  EXPECT_EQ(codesOf(palette, 2, 255.0f), (std::vector<int>{7, 3}));
  EXPECT_EQ(codesOf(palette, 3, 255.0f), (std::vector<int>{255, 64}));

  Image deep = decodePng(bytesOf(kGray16, sizeof kGray16), "gray16.png");
  EXPECT_EQ(codesOf(deep, 1, 65535.0f), (std::vector<int>{0x1234}));

  Image bits = decodePng(bytesOf(kGray1, sizeof kGray1), "gray1.png");
  EXPECT_EQ(codesOf(bits, 0, 255.0f), (std::vector<int>{255, 0, 255, 255, 0, 0, 0, 0}));

  Image interlaced = decodePng(bytesOf(kInterlaced, sizeof kInterlaced), "adam7.png");
  EXPECT_EQ(codesOf(interlaced, 0, 255.0f), (std::vector<int>{1, 4, 7, 10}));
  EXPECT_EQ(codesOf(interlaced, 2, 255.0f), (std::vector<int>{3, 6, 9, 12}));
}

TEST(PngDecode, TruncatedOrCorruptBytesAreOneLineInputErrors) {
  const std::string whole(bytesOf(kInterlaced, sizeof kInterlaced));
  for (std::size_t size = 0; size < whole.size(); ++size) {
    const std::string message = test::inputErrorOf([&] { decodePng(whole.substr(0, size), "cut.png"); });
    EXPECT_EQ(message.rfind("cut.png: ", 0), 0u) << size << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
  std::string corrupt = whole;
  corrupt[corrupt.size() - 20] ^= 0x40;  // inside IDAT: the CRC no longer matches
  EXPECT_EQ(test::inputErrorOf([&] { decodePng(corrupt, "crc.png"); }).rfind("crc.png: pixels: cannot read PNG: ", 0), 0u);
  EXPECT_EQ(test::inputErrorOf([&] { decodePng("GIF89a....", "x.png"); }), "x.png: not a PNG file (bad signature)");
}

TEST_F(PngFile, TruncatedOrMissingFileNamesThePath) {
  const fs::path path = dir_ / "preview.png";
  writePngPreview(twoRows({0.5f, 0.25f, 1.0f}), path);
  const std::string bytes = readWholeFile(path);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() - 15);
  EXPECT_EQ(test::inputErrorOf([&] { readPng(path); }).rfind(path.string() + ": ", 0), 0u);
  EXPECT_EQ(test::inputErrorOf([&] { readPng(dir_ / "none.png"); }).rfind((dir_ / "none.png").string() + ": cannot open", 0), 0u);
}

TEST_F(PngFile, FailedWriteThrowsNamingThePathAndLeavesNothing) {
  const fs::path path = dir_ / "missing" / "preview.png";
  EXPECT_EQ(test::inputErrorOf([&] { writePngPreview(Image(2, 2), path); }).rfind(path.string() + ": cannot create output file", 0), 0u);
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace vrf::image
