#include "vrf/image/image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vrf/core/error.h"

namespace vrf::image {
namespace {

TEST(Image, DefaultsToRgbaZerosInRowMajorTopFirstPlanes) {
  Image image(3, 2);
  ASSERT_EQ(image.width(), 3);
  ASSERT_EQ(image.height(), 2);
  EXPECT_EQ(image.pixelCount(), 6u);
  EXPECT_EQ(image.channelNames(), (std::vector<std::string>{"R", "G", "B", "A"}));
  for (int c = 0; c < 4; ++c)
    for (float v : image.plane(c)) EXPECT_EQ(v, 0.0f);
  image.at(2, 1, image.channel("G")) = 7.0f;  // last pixel of the bottom row
  image.at(1, 0, image.channel("A")) = 3.0f;
  EXPECT_EQ(image.plane(1)[5], 7.0f);
  EXPECT_EQ(image.plane(3)[1], 3.0f);
}

TEST(Image, FindsAddsAndFillsChannels) {
  Image image(2, 2, {"R", "G", "B"});
  EXPECT_EQ(image.findChannel("B"), 2);
  EXPECT_EQ(image.findChannel("A"), -1);
  EXPECT_FALSE(image.hasChannel("depth"));
  EXPECT_THROW(image.channel("depth"), InternalError);
  EXPECT_EQ(image.addChannel("depth", 2.5f), 3);
  EXPECT_EQ(image.addChannel("depth", 9.0f), 3);  // existing: index returned, samples untouched
  EXPECT_EQ(image.at(1, 1, 3), 2.5f);
  image.fill(0, -1.0f);
  EXPECT_EQ(image.at(0, 1, 0), -1.0f);
  EXPECT_EQ(image.at(0, 1, 1), 0.0f);
  image.fill(4.0f);
  for (int c = 0; c < image.channelCount(); ++c) EXPECT_EQ(image.at(1, 0, c), 4.0f);
}

TEST(Image, RejectsDuplicateOrEmptyChannelNamesAndNegativeSizes) {
  EXPECT_THROW(Image(1, 1, {"R", "R"}), InternalError);
  EXPECT_THROW(Image(1, 1, {""}), InternalError);
  EXPECT_THROW(Image(-1, 1), InternalError);
  Image image(1, 1);
  EXPECT_THROW(image.addChannel(""), InternalError);
}

TEST(Image, IdenticalComparesBitsByChannelName) {
  Image a(2, 1, {"R", "depth"});
  Image b(2, 1, {"depth", "R"});
  a.at(1, 0, a.channel("depth")) = 5.0f;
  b.at(1, 0, b.channel("depth")) = 5.0f;
  EXPECT_TRUE(identical(a, b));
  EXPECT_EQ(maxAbsDifference(a, b), 0.0);

  b.at(0, 0, b.channel("R")) = -0.0f;  // equal as floats, different bits
  EXPECT_FALSE(identical(a, b));
  EXPECT_EQ(maxAbsDifference(a, b), 0.0);
  EXPECT_EQ(firstDifference(a, b), "channel R at (0, 0): 0 vs -0");
}

TEST(Image, MaxAbsDifferenceHandlesNanInfinityAndShape) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  Image a(2, 1, {"R"});
  Image b(2, 1, {"R"});
  a.at(0, 0, 0) = 1.0f;
  b.at(0, 0, 0) = 1.25f;
  a.at(1, 0, 0) = inf;
  b.at(1, 0, 0) = inf;
  EXPECT_EQ(maxAbsDifference(a, b), 0.25);
  a.at(1, 0, 0) = nan;
  b.at(1, 0, 0) = nan;
  EXPECT_EQ(maxAbsDifference(a, b), 0.25);
  EXPECT_TRUE(std::isinf(maxAbsDifference(a, Image(2, 1, {"R"}))));
  EXPECT_TRUE(std::isinf(maxAbsDifference(a, Image(1, 2, {"R"}))));
  EXPECT_TRUE(std::isinf(maxAbsDifference(a, Image(2, 1, {"G"}))));
  EXPECT_EQ(firstDifference(a, Image(1, 2, {"R"})), "size 2x1 vs 1x2");
  EXPECT_EQ(firstDifference(a, Image(2, 1, {"G"})), "different channel sets");
}

TEST(Image, SaneSizeLimitsRejectHostileHeaders) {
  EXPECT_NO_THROW(requireSaneImageSize("a.exr", 4096, 4096, 6));
  EXPECT_THROW(requireSaneImageSize("a.exr", 0, 10, 4), InputError);
  EXPECT_THROW(requireSaneImageSize("a.exr", kMaxImageDimension + 1, 1, 4), InputError);
  EXPECT_THROW(requireSaneImageSize("a.exr", 65536, 65536, 4), InputError);  // 2^34 samples
  try {
    requireSaneImageSize("big.png", -5, 3, 3);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "big.png: header: empty or negative image size -5 x 3");
  }
}

}  // namespace
}  // namespace vrf::image
