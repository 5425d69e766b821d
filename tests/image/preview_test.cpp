#include "vrf/image/preview.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vrf/core/error.h"

namespace vrf::image {
namespace {

// One pixel per value, R = G = B = value, alpha 1.
Image grayRow(const std::vector<float>& values) {
  Image image(static_cast<int>(values.size()), 1);
  for (std::size_t x = 0; x < values.size(); ++x) {
    for (int c = 0; c < 3; ++c) image.at(static_cast<int>(x), 0, c) = values[x];
    image.at(static_cast<int>(x), 0, 3) = 1.0f;
  }
  return image;
}

std::vector<std::uint16_t> redCodes(const EncodedPreview& preview) {
  std::vector<std::uint16_t> codes;
  for (std::size_t i = 0; i < preview.codes.size(); i += static_cast<std::size_t>(preview.channels))
    codes.push_back(preview.codes[i]);
  return codes;
}

TEST(Preview, SrgbCurveIsTheExactPiecewiseIecFormula) {
  EXPECT_EQ(linearToSrgb(0.0), 0.0);
  EXPECT_DOUBLE_EQ(linearToSrgb(1.0), 1.0);
  EXPECT_NEAR(linearToSrgb(0.5), 0.7353569830524495, 1e-15);
  EXPECT_NEAR(linearToSrgb(0.18), 0.46135612950044164, 1e-15);
  EXPECT_DOUBLE_EQ(linearToSrgb(0.0031308), 12.92 * 0.0031308);  // the linear segment includes the boundary
  EXPECT_DOUBLE_EQ(linearToSrgb(0.001), 0.01292);
  // The two pieces meet to 3e-8 at the boundary (the standard's rounded constants).
  EXPECT_NEAR(linearToSrgb(std::nextafter(0.0031308, 1.0)), 0.040449936, 5e-8);
  EXPECT_EQ(linearToSrgb(-2.0), 0.0);
  EXPECT_EQ(linearToSrgb(7.0), linearToSrgb(1.0));
}

TEST(Preview, QuantizeRoundsHalfUpAndClamps) {
  EXPECT_EQ(quantize(0.0, 8), 0);
  EXPECT_EQ(quantize(1.0, 8), 255);
  EXPECT_EQ(quantize(1.0, 16), 65535);
  EXPECT_EQ(quantize(0.5, 8), 128);  // 127.5 rounds up
  EXPECT_EQ(quantize(-0.1, 8), 0);
  EXPECT_EQ(quantize(1.5, 16), 65535);
  EXPECT_EQ(quantize(std::numeric_limits<double>::quiet_NaN(), 8), 0);
}

TEST(Preview, KnownLinearValuesMapToKnownEightBitCodes) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto codes = redCodes(encodePreview(grayRow({0.0f, 1.0f, 0.5f, 0.0031308f, 0.00314f, 0.18f, -1.0f, 3.0f, nan}), {}));
  // 0.5 -> 0.73536 * 255 = 187.52; boundary -> 0.040450 * 255 = 10.31; 0.18 -> 117.65.
  EXPECT_EQ(codes, (std::vector<std::uint16_t>{0, 255, 188, 10, 10, 118, 0, 255, 0}));
}

TEST(Preview, SixteenBitCodes) {
  PreviewOptions options;
  options.bitDepth = 16;
  const auto codes = redCodes(encodePreview(grayRow({0.0f, 1.0f, 0.5f, 0.0031308f, 0.00314f}), options));
  EXPECT_EQ(codes, (std::vector<std::uint16_t>{0, 65535, 48192, 2651, 2659}));
}

TEST(Preview, ExposurePlusOneDoublesBeforeEncoding) {
  PreviewOptions options;
  options.exposure = 1.0f;
  EXPECT_EQ(redCodes(encodePreview(grayRow({0.25f, 0.6f, 0.0f}), options)),
            (std::vector<std::uint16_t>{188, 255, 0}));
  options.exposure = -2.0f;
  EXPECT_EQ(redCodes(encodePreview(grayRow({2.0f}), options)), (std::vector<std::uint16_t>{188}));
}

TEST(Preview, AlphaIsLinearAndUnpremultiplyDividesColour) {
  Image image(1, 1);
  image.fill(0.25f);
  image.at(0, 0, 3) = 0.5f;
  PreviewOptions options;
  options.writeAlpha = true;
  EncodedPreview preview = encodePreview(image, options);
  ASSERT_EQ(preview.channels, 4);
  // Colour as stored (premultiplied): 0.25 -> 0.53709 * 255 = 136.96; alpha 0.5 -> 127.5 -> 128.
  EXPECT_EQ(preview.codes, (std::vector<std::uint16_t>{137, 137, 137, 128}));
  options.unpremultiply = true;
  preview = encodePreview(image, options);
  EXPECT_EQ(preview.codes, (std::vector<std::uint16_t>{188, 188, 188, 128}));
  image.at(0, 0, 3) = 0.0f;  // nothing to un-premultiply: colour kept
  EXPECT_EQ(encodePreview(image, options).codes, (std::vector<std::uint16_t>{137, 137, 137, 0}));
}

TEST(Preview, ImageWithoutAlphaIsOpaqueAndMissingColourIsABug) {
  Image rgb(1, 1, {"R", "G", "B"});
  rgb.fill(1.0f);
  PreviewOptions options;
  options.writeAlpha = true;
  EXPECT_EQ(encodePreview(rgb, options).codes, (std::vector<std::uint16_t>{255, 255, 255, 255}));
  EXPECT_THROW(encodePreview(Image(1, 1, {"R", "G"}), {}), InternalError);
  options.bitDepth = 12;
  EXPECT_THROW(encodePreview(rgb, options), InternalError);
}

}  // namespace
}  // namespace vrf::image
