#include "vrf/image/exr.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"

namespace vrf::image {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class ExrFile : public ::testing::Test {
 protected:

  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

  test::TemporaryDirectory scratch_{"exr"};
  const fs::path dir_ = scratch_.path();
};

// 5 x 3 pixels, RGBA plus "depth" and "samples", holding awkward floats.
Image awkwardImage() {
  Image image(5, 3);
  image.addChannel("samples");
  image.addChannel("depth");
  const float values[] = {0.0f, -0.0f, 1.0f, -3.5f, 1e-40f /* denormal */, 3.0e38f, -3.0e38f, 1.17549435e-38f,
                          0.1f, 1.0f / 3.0f, 65504.0f, 7e5f, std::numeric_limits<float>::infinity(), 2.5e-9f, -1e-30f};
  std::size_t k = 0;
  for (int c = 0; c < image.channelCount(); ++c)
    for (float& v : image.plane(c)) v = values[k++ % std::size(values)] * static_cast<float>(c + 1);
  return image;
}

TEST_F(ExrFile, FloatRoundTripIsBitExactForEveryCompression) {
  const Image image = awkwardImage();
  for (ExrCompression compression : {ExrCompression::None, ExrCompression::Zip, ExrCompression::Piz}) {
    ExrOptions options;
    options.compression = compression;
    const fs::path path = dir_ / "frame.exr";
    writeExr(image, path, options);
    const Image back = readExr(path);
    EXPECT_TRUE(identical(image, back)) << firstDifference(image, back);
    // R, G, B, A first, then the extras in file (alphabetical) order.
    EXPECT_EQ(back.channelNames(), (std::vector<std::string>{"R", "G", "B", "A", "depth", "samples"}));
  }
}

TEST_F(ExrFile, NanSurvivesFloatRoundTrip) {
  Image image(1, 1, {"R"});
  image.at(0, 0, 0) = std::numeric_limits<float>::quiet_NaN();
  writeExr(image, dir_ / "nan.exr");
  EXPECT_TRUE(std::isnan(readExr(dir_ / "nan.exr").at(0, 0, 0)));
}

TEST_F(ExrFile, HalfRoundsRgbaOnlyAndKeepsExtrasFloat) {
  Image image(4, 2);
  image.addChannel("depth");
  for (int c = 0; c < image.channelCount(); ++c)
    for (std::size_t i = 0; i < image.pixelCount(); ++i)
      image.plane(c)[i] = (1.0f / 3.0f) * static_cast<float>(i + 1) * std::pow(10.0f, static_cast<float>(c) - 2.0f);
  ExrOptions options;
  options.rgbaType = ExrPixelType::Half;
  writeExr(image, dir_ / "half.exr", options);
  const Image back = readExr(dir_ / "half.exr");
  ASSERT_EQ(back.channelNames(), image.channelNames());
  bool anyRounded = false;
  for (int c = 0; c < 4; ++c) {
    for (std::size_t i = 0; i < image.pixelCount(); ++i) {
      const float in = image.plane(c)[i];
      const float out = back.plane(c)[i];
      EXPECT_LE(std::abs(out - in), 1e-3f * std::abs(in)) << "channel " << c << " sample " << i;
      anyRounded = anyRounded || out != in;
    }
  }
  EXPECT_TRUE(anyRounded);  // it really was stored as half
  EXPECT_EQ(back.plane(4)[7], image.plane(4)[7]);
  const auto depthIn = image.plane(4);
  const auto depthOut = back.plane(4);
  EXPECT_TRUE(std::equal(depthIn.begin(), depthIn.end(), depthOut.begin()));
}

TEST_F(ExrFile, StringAttributesRoundTrip) {
  ExrOptions options;
  options.attributes = {{"vrf/version", "0.1.0"},
                        {"vrf/scene", "{\"mesh\": \"pipe.vtu\",\n \"flakes\": [1, 2.5]}"},
                        {"vrf/camera", "eye 0 0 5 target 0 0 0 up 0 1 0 fov 40"},
                        {"owner", "vrf tests"},
                        {"comments", ""}};
  writeExr(Image(2, 2), dir_ / "meta.exr", options);
  ExrAttributes read;
  const Image back = readExr(dir_ / "meta.exr", &read);
  for (const auto& [name, value] : options.attributes) {
    ASSERT_TRUE(read.count(name)) << name;
    EXPECT_EQ(read.at(name), value) << name;
  }
  EXPECT_EQ(read.count("chromaticities"), 0u);  // standard, but not a string attribute
  EXPECT_EQ(back.width(), 2);
}

TEST_F(ExrFile, BadAttributeNamesAreInputErrors) {
  ExrOptions options;
  options.attributes = {{"", "x"}};
  EXPECT_NE(test::inputErrorOf([&] { writeExr(Image(1, 1), dir_ / "bad.exr", options); }).find("bad.exr: cannot encode EXR: "),
            std::string::npos);
  options.attributes = {{"compression", "fast"}};  // a required attribute of another type
  EXPECT_THROW(writeExr(Image(1, 1), dir_ / "bad.exr", options), InputError);
  EXPECT_TRUE(listing().empty());
}

TEST_F(ExrFile, AtomicWriteLeavesOnlyTheTargetAndReplacesIt) {
  const fs::path path = dir_ / "frame.exr";
  {
    std::ofstream old(path);
    old << "previous frame";
  }
  writeExr(awkwardImage(), path);
  EXPECT_EQ(listing(), (std::vector<std::string>{"frame.exr"}));
  EXPECT_TRUE(identical(readExr(path), awkwardImage()));
}

TEST_F(ExrFile, WriteIntoMissingDirectoryThrowsNamingThePathAndLeavesNothing) {
  const fs::path path = dir_ / "no" / "such" / "frame.exr";
  const std::string message = test::inputErrorOf([&] { writeExr(Image(2, 2), path); });
  EXPECT_EQ(message.rfind(path.string() + ": cannot create output file: ", 0), 0u) << message;
  EXPECT_TRUE(listing().empty());
}

TEST_F(ExrFile, EmptyImageIsACallerBug) { EXPECT_THROW(writeExr(Image(), dir_ / "empty.exr"), InternalError); }

TEST_F(ExrFile, TruncatedMissingAndGarbageFilesAreOneLineInputErrors) {
  const std::string bytes = encodeExr(awkwardImage(), "frame.exr");
  ASSERT_GT(bytes.size(), 100u);
  for (std::size_t size : {std::size_t{0}, std::size_t{3}, std::size_t{40}, bytes.size() / 2, bytes.size() - 1}) {
    const fs::path path = dir_ / ("cut" + std::to_string(size) + ".exr");
    std::ofstream(path, std::ios::binary) << bytes.substr(0, size);
    const std::string message = test::inputErrorOf([&] { readExr(path); });
    EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  const fs::path garbage = dir_ / "garbage.exr";
  std::ofstream(garbage, std::ios::binary) << std::string(200, 'x');
  EXPECT_EQ(test::inputErrorOf([&] { readExr(garbage); }).rfind(garbage.string() + ": cannot read EXR: ", 0), 0u);
  EXPECT_EQ(test::inputErrorOf([&] { readExr(dir_ / "missing.exr"); }).rfind((dir_ / "missing.exr").string() + ": cannot open", 0), 0u);
}

TEST_F(ExrFile, CorruptedPixelDataIsAnInputErrorNotACrash) {
  std::string bytes = encodeExr(awkwardImage(), "frame.exr");
  for (std::size_t i = bytes.size() / 2; i < bytes.size(); i += 7) bytes[i] = static_cast<char>(bytes[i] ^ 0x5a);
  EXPECT_THROW(decodeExr(bytes, "frame.exr"), InputError);
}

}  // namespace
}  // namespace vrf::image
