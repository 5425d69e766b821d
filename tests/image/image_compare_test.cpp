#include "vrf/image/image_compare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "vrf/core/error.h"

namespace vrf::image {
namespace {

constexpr double kC1 = 1e-4, kC2 = 9e-4;

Image rgb(int w, int h, float value) {
  Image image(w, h, {"R", "G", "B"});
  image.fill(value);
  return image;
}

Image randomRgb(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image image(w, h, {"R", "G", "B"});
  for (int c = 0; c < 3; ++c)
    for (float& v : image.plane(c)) v = u(rng);
  return image;
}

/// Straightforward SSIM over every valid 2-D window, for checking the sliding implementation.
double referenceSsim(const Image& a, const Image& b, int n) {
  std::vector<double> g(static_cast<std::size_t>(n));
  double total = 0.0;
  for (int i = 0; i < n; ++i) total += g[static_cast<std::size_t>(i)] = std::exp(-std::pow(i - 0.5 * (n - 1), 2) / 4.5);
  const auto lum = [](const Image& im, int x, int y) {
    return 0.2126 * static_cast<double>(im.at(x, y, 0)) + 0.7152 * static_cast<double>(im.at(x, y, 1)) +
           0.0722 * static_cast<double>(im.at(x, y, 2));
  };
  double sum = 0.0;
  int count = 0;
  for (int oy = 0; oy + n <= a.height(); ++oy)
    for (int ox = 0; ox + n <= a.width(); ++ox) {
      double ma = 0, mb = 0, aa = 0, bb = 0, ab = 0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const double w = g[static_cast<std::size_t>(i)] * g[static_cast<std::size_t>(j)] / (total * total);
          const double va = lum(a, ox + i, oy + j), vb = lum(b, ox + i, oy + j);
          ma += w * va, mb += w * vb, aa += w * va * va, bb += w * vb * vb, ab += w * va * vb;
        }
      sum += ((2 * ma * mb + kC1) * (2 * (ab - ma * mb) + kC2)) /
             ((ma * ma + mb * mb + kC1) * (aa - ma * ma + bb - mb * mb + kC2));
      ++count;
    }
  return sum / count;
}

TEST(ImageCompare, IdenticalImages) {
  const Image a = randomRgb(37, 23, 1);
  const CompareMetrics m = compareImages(a, a);
  EXPECT_EQ(m.rmse, 0.0);
  EXPECT_EQ(m.mse, 0.0);
  EXPECT_EQ(m.psnr, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.ssim, 1.0);
  EXPECT_EQ(m.maxAbsDifference, 0.0);
  EXPECT_EQ(m.pixelsOverThreshold, 0u);
  EXPECT_EQ(m.ssimWindow, 11);
  EXPECT_EQ(m.width, 37);
  EXPECT_EQ(m.height, 23);
}

TEST(ImageCompare, ConstantOffsetGivesExactRmseAndPsnr) {
  // Dyadic values and offset: every difference is exactly e in float and in double.
  Image a(16, 12, {"R", "G", "B"}), b(16, 12, {"R", "G", "B"});
  const float e = 1.0f / 64.0f;
  for (int c = 0; c < 3; ++c)
    for (std::size_t p = 0; p < a.pixelCount(); ++p) {
      a.plane(c)[p] = static_cast<float>((p * 7 + static_cast<std::size_t>(c)) % 192) / 256.0f;
      b.plane(c)[p] = a.plane(c)[p] + e;
    }
  const CompareMetrics m = compareImages(a, b);
  EXPECT_EQ(m.rmse, 1.0 / 64.0);
  EXPECT_NEAR(m.psnr, -20.0 * std::log10(1.0 / 64.0), 1e-12);
  EXPECT_EQ(m.maxAbsDifference, 1.0 / 64.0);
  EXPECT_EQ(m.pixelsOverThreshold, 16u * 12u);
  EXPECT_EQ(compareImages(a, b, 1.0 / 32.0).pixelsOverThreshold, 0u);
  EXPECT_EQ(compareImages(a, b, 1.0 / 64.0).pixelsOverThreshold, 0u);  // "exceeds" is strict
}

TEST(ImageCompare, SsimOfConstantImagesIsTheLuminanceTerm) {
  const double x = 0.5, y = 0.5 + 1.0 / 64.0;
  const CompareMetrics m = compareImages(rgb(20, 20, static_cast<float>(x)), rgb(20, 20, static_cast<float>(y)));
  EXPECT_NEAR(m.ssim, (2 * x * y + kC1) / (x * x + y * y + kC1), 1e-12);
}

TEST(ImageCompare, CheckerboardErrorClosedForm) {
  const double d = 0.125;
  Image a = rgb(16, 16, 0.25f), b = rgb(16, 16, 0.25f);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        if ((x + y) % 2 == 0) b.at(x, y, c) += static_cast<float>(d);
  const CompareMetrics m = compareImages(a, b);
  // Half the samples differ by d: MSE = d^2 / 2.
  EXPECT_DOUBLE_EQ(m.rmse, d / std::sqrt(2.0));
  EXPECT_NEAR(m.psnr, -10.0 * std::log10(d * d / 2.0), 1e-12);
  EXPECT_EQ(m.maxAbsDifference, d);
  EXPECT_EQ(m.pixelsOverThreshold, 128u);
  EXPECT_NEAR(m.ssim, referenceSsim(a, b, 11), 1e-12);
  EXPECT_LT(m.ssim, 0.9);
}

TEST(ImageCompare, SlidingSsimMatchesDirectWindowSums) {
  const Image a = randomRgb(40, 29, 2);
  Image b = a;
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  for (int c = 0; c < 3; ++c)
    for (float& v : b.plane(c)) v += noise(rng);
  EXPECT_NEAR(ssimLuminance(a, b), referenceSsim(a, b, 11), 1e-12);
  // Images smaller than the window use the largest odd window that fits.
  const Image small = randomRgb(30, 6, 4), smallB = randomRgb(30, 6, 5);
  int window = 0;
  EXPECT_NEAR(ssimLuminance(small, smallB, &window), referenceSsim(small, smallB, 5), 1e-12);
  EXPECT_EQ(window, 5);
}

TEST(ImageCompare, MismatchedImagesAreABug) {
  EXPECT_THROW(compareImages(rgb(2, 2, 0), rgb(3, 2, 0)), InternalError);
  EXPECT_THROW(compareImages(rgb(2, 2, 0), Image(2, 2)), InternalError);
}

TEST(ImageCompare, PrepareConvertsSpacesAndAlpha) {
  Image exr(1, 1);  // linear premultiplied: colour 0.25 at alpha 0.5 = straight 0.5
  exr.fill(0.25f);
  exr.fill(3, 0.5f);
  const auto enc = SampleEncoding::LinearPremultiplied;
  Image p = prepareForComparison(exr, enc, CompareSpace::Display, AlphaMode::Premultiplied, "a.exr");
  ASSERT_EQ(p.channelNames(), kRgbaChannels);
  EXPECT_FLOAT_EQ(p.at(0, 0, 0), static_cast<float>(linearToSrgb(0.25)));
  EXPECT_EQ(p.at(0, 0, 3), 0.5f);
  p = prepareForComparison(exr, enc, CompareSpace::Display, AlphaMode::Straight, "a.exr");
  EXPECT_FLOAT_EQ(p.at(0, 0, 1), static_cast<float>(linearToSrgb(0.5)));
  p = prepareForComparison(exr, enc, CompareSpace::Linear, AlphaMode::Ignore, "a.exr");
  EXPECT_EQ(p.channelCount(), 3);
  EXPECT_EQ(p.at(0, 0, 2), 0.25f);

  Image png(2, 1);  // display-encoded, straight alpha
  png.fill(0.6f);
  png.at(1, 0, 3) = 0.5f;
  png.at(0, 0, 3) = 1.0f;
  const auto disp = SampleEncoding::DisplayStraight;
  p = prepareForComparison(png, disp, CompareSpace::Display, AlphaMode::CompositeBlack, "b.png");
  EXPECT_EQ(p.at(0, 0, 0), 0.6f);  // opaque pixels pass through unchanged
  EXPECT_FLOAT_EQ(p.at(1, 0, 0), static_cast<float>(linearToSrgb(srgbToLinear(0.6f) * 0.5)));
  p = prepareForComparison(png, disp, CompareSpace::Linear, AlphaMode::Straight, "b.png");
  EXPECT_FLOAT_EQ(p.at(1, 0, 0), static_cast<float>(srgbToLinear(0.6f)));
  EXPECT_EQ(p.at(1, 0, 3), 0.5f);

  Image bad(1, 1, {"R", "G", "B"});
  bad.at(0, 0, 1) = std::numeric_limits<float>::quiet_NaN();
  std::size_t nonFinite = 0;
  p = prepareForComparison(bad, enc, CompareSpace::Linear, AlphaMode::Premultiplied, "c.exr", &nonFinite);
  EXPECT_EQ(nonFinite, 1u);
  EXPECT_EQ(p.at(0, 0, 1), 0.0f);
  EXPECT_EQ(p.at(0, 0, 3), 1.0f);  // missing alpha is 1
  EXPECT_THROW(prepareForComparison(Image(1, 1, {"Y"}), enc, CompareSpace::Linear, AlphaMode::Ignore, "d.exr"),
               InputError);
}

TEST(ImageCompare, SrgbCurveInverts) {
  for (double v : {0.0, 0.001, 0.0031308, 0.01, 0.2, 0.5, 0.9, 1.0})
    EXPECT_NEAR(srgbToLinear(linearToSrgb(v)), v, 1e-12) << v;
  EXPECT_EQ(srgbToLinear(std::nan("")), 0.0);
}

TEST(ImageCompare, CropAndResize) {
  Image a(2, 1, {"R"});
  a.at(1, 0, 0) = 1.0f;
  const Image wide = resizeBilinear(a, 4, 1);
  EXPECT_EQ(wide.at(0, 0, 0), 0.0f);
  EXPECT_EQ(wide.at(1, 0, 0), 0.25f);
  EXPECT_EQ(wide.at(2, 0, 0), 0.75f);
  EXPECT_EQ(wide.at(3, 0, 0), 1.0f);
  const Image right = cropImage(wide, {2, 0, 2, 1}, "a");
  EXPECT_EQ(right.width(), 2);
  EXPECT_EQ(right.at(0, 0, 0), 0.75f);
  EXPECT_THROW(cropImage(wide, {3, 0, 2, 1}, "a"), InputError);
  EXPECT_THROW(cropImage(wide, {0, 0, 0, 1}, "a"), InputError);
}

TEST(ImageCompare, HeatMapUsesTheRampScaledToTheMaximum) {
  EXPECT_NEAR(heatRamp(0.0)[0], 68.0 / 255.0, 1e-15);
  EXPECT_NEAR(heatRamp(1.0)[1], 231.0 / 255.0, 1e-15);
  EXPECT_NEAR(heatRamp(0.5)[2], 141.0 / 255.0, 1e-15);
  Image a = rgb(2, 1, 0.5f), b = rgb(2, 1, 0.5f);
  b.at(1, 0, 2) = 0.75f;
  const EncodedPreview map = differenceHeatMap(a, b);
  ASSERT_EQ(map.codes.size(), 6u);
  EXPECT_EQ((std::vector<std::uint16_t>(map.codes.begin(), map.codes.end())),
            (std::vector<std::uint16_t>{68, 1, 84, 253, 231, 37}));
  const EncodedPreview half = differenceHeatMap(a, b, 0.5);  // 0.25 / 0.5 -> middle of the ramp
  EXPECT_EQ(half.codes[3], 33);
  EXPECT_EQ(half.codes[4], 144);
}

}  // namespace
}  // namespace vrf::image
