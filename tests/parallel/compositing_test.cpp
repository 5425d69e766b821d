#include "vrf/parallel/compositing.h"

#include <gtest/gtest.h>

#include <random>

#include "vrf/core/error.h"

namespace vrf::parallel {
namespace {

RgbaImage pixel(float r, float g, float b, float a) {
  RgbaImage image = RgbaImage::transparent(1, 1);
  image.rgba = {r, g, b, a};
  return image;
}

TEST(Over, BlendsTheBackBehindTheFrontsTransmittance) {
  const RgbaImage front = pixel(0.2f, 0.1f, 0.0f, 0.25f);
  const RgbaImage back = pixel(0.4f, 0.8f, 0.6f, 1.0f);
  const RgbaImage result = over(front, back);
  EXPECT_FLOAT_EQ(result.rgba[0], 0.2f + 0.75f * 0.4f);
  EXPECT_FLOAT_EQ(result.rgba[1], 0.1f + 0.75f * 0.8f);
  EXPECT_FLOAT_EQ(result.rgba[2], 0.75f * 0.6f);
  EXPECT_FLOAT_EQ(result.rgba[3], 1.0f);
  // Transparent is the identity on both sides; opaque hides the back.
  EXPECT_EQ(over(RgbaImage::transparent(1, 1), back).rgba, back.rgba);
  EXPECT_EQ(over(back, RgbaImage::transparent(1, 1)).rgba, back.rgba);
  EXPECT_EQ(over(back, front).rgba, back.rgba);
}

TEST(Over, IsAssociativeToRoundOffButNotCommutative) {
  std::mt19937 random(3);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto layer = [&] {
    RgbaImage image = RgbaImage::transparent(8, 8);
    for (std::size_t p = 0; p < image.pixelCount(); ++p) {
      const float alpha = unit(random);
      for (std::size_t c = 0; c < 3; ++c) image.rgba[p * 4 + c] = alpha * unit(random);
      image.rgba[p * 4 + 3] = alpha;
    }
    return image;
  };
  const RgbaImage a = layer(), b = layer(), c = layer();
  const RgbaImage left = over(over(a, b), c);
  const RgbaImage right = over(a, over(b, c));
  const RgbaImage swapped = over(b, a);
  const RgbaImage ab = over(a, b);
  double associativity = 0.0, commutativity = 0.0;
  for (std::size_t i = 0; i < left.rgba.size(); ++i) {
    associativity = std::max(associativity, static_cast<double>(std::abs(left.rgba[i] - right.rgba[i])));
    commutativity = std::max(commutativity, static_cast<double>(std::abs(ab.rgba[i] - swapped.rgba[i])));
  }
  EXPECT_LE(associativity, 1e-6);
  EXPECT_GT(commutativity, 0.1);
}

TEST(Over, WorksInPlaceOnEitherOperand) {
  const RgbaImage front = pixel(0.2f, 0.1f, 0.0f, 0.25f);
  const RgbaImage back = pixel(0.4f, 0.8f, 0.6f, 1.0f);
  const RgbaImage expected = over(front, back);
  RgbaImage f = front;
  over(f.rgba, back.rgba, f.rgba);
  EXPECT_EQ(f.rgba, expected.rgba);
  RgbaImage b = back;
  over(front.rgba, b.rgba, b.rgba);
  EXPECT_EQ(b.rgba, expected.rgba);
  std::vector<float> odd(3);
  EXPECT_THROW(over(odd, odd, odd), InternalError);
  EXPECT_THROW(over(RgbaImage::transparent(1, 2), RgbaImage::transparent(2, 1)), InternalError);
}

TEST(CompositeFrontToBack, FoldsLayersFrontFirst) {
  const std::vector<RgbaImage> layers{pixel(0.1f, 0.0f, 0.0f, 0.5f), pixel(0.0f, 0.2f, 0.0f, 0.5f),
                                      pixel(0.0f, 0.0f, 0.4f, 1.0f)};
  const RgbaImage result = compositeFrontToBack(layers);
  EXPECT_FLOAT_EQ(result.rgba[0], 0.1f);
  EXPECT_FLOAT_EQ(result.rgba[1], 0.5f * 0.2f);
  EXPECT_FLOAT_EQ(result.rgba[2], 0.25f * 0.4f);
  EXPECT_FLOAT_EQ(result.rgba[3], 1.0f);
  EXPECT_THROW(compositeFrontToBack({}), InternalError);
}

TEST(RgbaImage, ConvertsToAndFromPlanarImages) {
  image::Image planar(3, 2, {"A", "B", "G", "R", "depth"});  // channel order differs on purpose
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 5; ++c) planar.at(x, y, c) = static_cast<float>(100 * c + 10 * y + x);
  const RgbaImage rgba = toRgba(planar);
  ASSERT_EQ(rgba.width, 3);
  ASSERT_EQ(rgba.height, 2);
  // Pixel (x=2, y=1) is index 5: R is planar channel 3, A channel 0.
  EXPECT_EQ(rgba.rgba[5 * 4 + 0], 312.0f);
  EXPECT_EQ(rgba.rgba[5 * 4 + 3], 12.0f);
  const image::Image back = toImage(rgba);
  EXPECT_EQ(back.channelNames(), image::kRgbaChannels);
  EXPECT_EQ(back.at(2, 1, back.channel("G")), 212.0f);
  EXPECT_EQ(back.at(0, 1, back.channel("B")), 110.0f);
  EXPECT_THROW(toRgba(image::Image(2, 2, {"R", "G", "B"})), InternalError);
}

}  // namespace
}  // namespace vrf::parallel
