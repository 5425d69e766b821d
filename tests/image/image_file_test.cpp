#include "vrf/image/image_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/temp_directory.h"
#include "vrf/core/error.h"
#include "vrf/image/png.h"
#include "vrf/image/ppm.h"

namespace vrf::image {
namespace {

namespace fs = std::filesystem;

TEST(ImageFile, RecognisesFormatsByContentNotExtension) {
  const test::TemporaryDirectory scratch("image-file");
  const fs::path& dir = scratch.path();
  Image image(2, 1);
  image.fill(0.5f);
  image.addChannel("depth", 3.0f);
  ExrOptions exr;
  exr.attributes["vrf/version"] = "0.1.0";
  writeExr(image, dir / "frame.bin", exr);
  writePngPreview(image, dir / "frame.exr");
  writePpm(image, dir / "frame.png");
  std::ofstream(dir / "frame.txt") << "hello";

  ExrAttributes attributes{{"stale", "x"}};
  EXPECT_TRUE(identical(readImageFile(dir / "frame.bin", &attributes), image));
  EXPECT_EQ(attributes.at("vrf/version"), "0.1.0");
  const Image png = readImageFile(dir / "frame.exr", &attributes);
  EXPECT_TRUE(attributes.empty());
  EXPECT_EQ(png.at(1, 0, png.channel("R")), 188.0f / 255.0f);
  EXPECT_FALSE(png.hasChannel("A"));  // an RGB preview
  EXPECT_EQ(readImageFile(dir / "frame.png").at(0, 0, 1), 188.0f / 255.0f);
  try {
    readImageFile(dir / "frame.txt");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "frame.txt").string() + ": unknown image format (expected EXR, PNG, TIFF or binary PPM)");
  }
}

}  // namespace
}  // namespace vrf::image
