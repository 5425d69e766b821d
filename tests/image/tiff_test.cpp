// TIFF input (readTiff / decodeTiff) and the test writer: exact round trips of 8- and 16-bit codes
// and float samples, greyscale, alpha conventions, both byte orders, and one-line InputErrors for
// corrupt or unsupported files.
#include "vrf/image/tiff.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/image/image_compare.h"
#include "vrf/image/image_file.h"

namespace vrf::image {
namespace {

namespace fs = std::filesystem;

class Tiff : public ::testing::Test {
 protected:
  fs::path path(const std::string& name) const { return dir_ / name; }

  /// w x h with every sample an exact code of a `bits`-bit file: code(x, y, c) / max.
  static Image codes(int w, int h, int bits, bool alpha) {
    const double max = bits == 16 ? 65535.0 : 255.0;
    Image image(w, h, alpha ? kRgbaChannels : std::vector<std::string>{"R", "G", "B"});
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < image.channelCount(); ++c) {
          const int code = (x * 37 + y * 101 + c * 53) % (bits == 16 ? 65536 : 256);
          image.at(x, y, c) = static_cast<float>(code / max);
        }
    return image;
  }

  test::TemporaryDirectory scratch_{"tiff"};
  const fs::path dir_ = scratch_.path();
};

TEST_F(Tiff, EightBitRgbRoundTripsExactly) {
  const Image image = codes(13, 7, 8, false);
  writeTiff(image, path("a.tif"));
  const Image back = readTiff(path("a.tif"));
  EXPECT_TRUE(identical(back, image)) << firstDifference(back, image);
  const TiffLayout layout = decodeTiffLayout(readWholeFile(path("a.tif")), "a.tif");
  EXPECT_EQ(layout.width, 13);
  EXPECT_EQ(layout.height, 7);
  EXPECT_EQ(layout.samplesPerPixel, 3);
  EXPECT_EQ(layout.bitsPerSample, 8);
  EXPECT_FALSE(layout.floatSamples);
  EXPECT_FALSE(layout.alpha);
  EXPECT_EQ(readWholeFile(path("a.tif")).substr(0, 4), std::string("II*\0", 4));
}

TEST_F(Tiff, SixteenBitRgbaRoundTripsInBothByteOrdersAndCompressed) {
  const Image image = codes(9, 11, 16, true);
  for (const bool bigEndian : {false, true})
    for (const bool compress : {false, true}) {
      TiffWriteOptions options;
      options.bitsPerSample = 16;
      options.writeAlpha = true;
      options.bigEndian = bigEndian;
      options.compress = compress;
      writeTiff(image, path("b.tif"), options);
      const std::string bytes = readWholeFile(path("b.tif"));
      EXPECT_EQ(bytes.substr(0, 4), bigEndian ? std::string("MM\0*", 4) : std::string("II*\0", 4));
      const Image back = readTiff(path("b.tif"));
      EXPECT_TRUE(identical(back, image)) << firstDifference(back, image) << " big-endian " << bigEndian;
      const TiffLayout layout = decodeTiffLayout(bytes, "b.tif");
      EXPECT_TRUE(layout.alpha);
      EXPECT_FALSE(layout.associatedAlpha);  // 8/16 bit: straight, as PNG
    }
}

TEST_F(Tiff, GreyscaleIsReplicatedToRgb) {
  Image image = codes(5, 4, 8, true);
  TiffWriteOptions options;
  options.greyscale = true;
  options.writeAlpha = true;
  writeTiff(image, path("g.tif"), options);
  const TiffLayout layout = decodeTiffLayout(readWholeFile(path("g.tif")), "g.tif");
  EXPECT_TRUE(layout.greyscale);
  EXPECT_EQ(layout.samplesPerPixel, 2);
  const Image back = readTiff(path("g.tif"));
  ASSERT_EQ(back.channelNames(), kRgbaChannels);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(back.at(x, y, c), image.at(x, y, 0)) << x << "," << y;
      EXPECT_EQ(back.at(x, y, 3), image.at(x, y, 3));
    }
  options.writeAlpha = false;
  writeTiff(image, path("g1.tif"), options);
  const Image opaque = readTiff(path("g1.tif"));
  EXPECT_FALSE(opaque.hasChannel("A"));
  EXPECT_EQ(opaque.at(3, 2, 2), image.at(3, 2, 0));
}

TEST_F(Tiff, FloatSamplesAreLinearAndPremultiplied) {
  Image image(6, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 6; ++x) {
      const float a = static_cast<float>(x) / 8.0f;
      image.at(x, y, 3) = a;
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = a * static_cast<float>(y + c) / 4.0f + (c == 0 ? 1e-7f : 0.0f);
    }
  image.at(0, 0, 1) = 2.5f;  // beyond 1: float keeps it
  TiffWriteOptions options;
  options.bitsPerSample = 32;
  options.writeAlpha = true;
  writeTiff(image, path("f.tif"), options);
  const TiffLayout layout = decodeTiffLayout(readWholeFile(path("f.tif")), "f.tif");
  EXPECT_TRUE(layout.floatSamples);
  EXPECT_TRUE(layout.associatedAlpha);
  const Image back = readTiff(path("f.tif"));
  EXPECT_TRUE(identical(back, image)) << firstDifference(back, image);
  // vrf compare treats a float TIFF like EXR, an 8-bit one like PNG.
  EXPECT_EQ(fileSampleEncoding(path("f.tif")), SampleEncoding::LinearPremultiplied);
  writeTiff(image, path("e.tif"));
  EXPECT_EQ(fileSampleEncoding(path("e.tif")), SampleEncoding::DisplayStraight);
}

TEST_F(Tiff, ImageFileRecognisesTiffByContent) {
  const Image image = codes(4, 4, 8, false);
  writeTiff(image, path("shot.png"));  // misleading extension
  EXPECT_EQ(imageFileFormat(path("shot.png")), "tiff");
  EXPECT_TRUE(identical(readImageFile(path("shot.png")), image));
}

/// A hand-made 2 x 1 uncompressed little-endian TIFF with the given photometric interpretation,
/// bits and sample format (one sample per pixel), for layouts the writer does not produce.
std::string craftedTiff(std::uint16_t photometric, std::uint16_t bits, std::uint16_t format) {
  std::string out("II*\0", 4);
  const auto u16 = [&](std::uint32_t v) {
    out.push_back(static_cast<char>(v & 0xff));
    out.push_back(static_cast<char>((v >> 8) & 0xff));
  };
  const auto u32 = [&](std::uint32_t v) {
    u16(v & 0xffff);
    u16(v >> 16);
  };
  const std::uint32_t rowBytes = 2 * bits / 8;
  const std::uint16_t entries = 10;
  const std::uint32_t dataOffset = 8 + 2 + entries * 12 + 4;
  u32(8);
  u16(entries);
  const auto entry = [&](std::uint16_t tag, std::uint16_t type, std::uint32_t value) {
    u16(tag);
    u16(type);
    u32(1);
    if (type == 3) {
      u16(value);
      u16(0);
    } else {
      u32(value);
    }
  };
  entry(256, 3, 2);           // ImageWidth
  entry(257, 3, 1);           // ImageLength
  entry(258, 3, bits);        // BitsPerSample
  entry(259, 3, 1);           // Compression: none
  entry(262, 3, photometric); // PhotometricInterpretation
  entry(273, 4, dataOffset);  // StripOffsets
  entry(277, 3, 1);           // SamplesPerPixel
  entry(278, 3, 1);           // RowsPerStrip
  entry(279, 4, rowBytes);    // StripByteCounts
  entry(339, 3, format);      // SampleFormat
  u32(0);                     // no next IFD
  out.append(rowBytes, '\x40');
  return out;
}

TEST_F(Tiff, CraftedGreyscaleReadsAndUnsupportedLayoutsAreNamed) {
  const Image grey = decodeTiff(craftedTiff(1, 8, 1), "grey.tif");
  EXPECT_EQ(grey.width(), 2);
  EXPECT_EQ(grey.at(1, 0, 2), 64.0f / 255.0f);
  EXPECT_EQ(test::inputErrorOf([] { decodeTiff(craftedTiff(0, 8, 1), "white.tif"); }),
            "white.tif: header: unsupported TIFF: MinIsWhite greyscale (expected RGB or MinIsBlack greyscale)");
  EXPECT_EQ(test::inputErrorOf([] { decodeTiff(craftedTiff(1, 32, 1), "u32.tif"); }),
            "u32.tif: header: unsupported TIFF: 32-bit unsigned samples (expected 8- or 16-bit unsigned or 32-bit float)");
  EXPECT_EQ(test::inputErrorOf([] { decodeTiff(craftedTiff(1, 16, 2), "s16.tif"); }),
            "s16.tif: header: unsupported TIFF: 16-bit signed integer samples (expected 8- or 16-bit unsigned or 32-bit float)");
}

TEST_F(Tiff, CorruptFilesAreOneLineInputErrors) {
  writeTiff(codes(16, 16, 8, false), path("c.tif"));
  const std::string bytes = readWholeFile(path("c.tif"));
  const auto isOneLineAbout = [](const std::string& message, const std::string& source) {
    return message.rfind(source + ": ", 0) == 0 && message.find('\n') == std::string::npos;
  };
  // Cut anywhere: the directory or the strip is lost.
  for (const std::size_t keep : {std::size_t{4}, std::size_t{9}, bytes.size() / 2, bytes.size() - 3}) {
    const std::string message = test::inputErrorOf([&] { decodeTiff(std::string_view(bytes).substr(0, keep), "cut.tif"); });
    EXPECT_TRUE(isOneLineAbout(message, "cut.tif")) << keep << ": " << message;
  }
  // The first IFD offset points past the end.
  std::string badOffset = bytes;
  badOffset[4] = badOffset[5] = badOffset[6] = '\x7f';
  EXPECT_TRUE(isOneLineAbout(test::inputErrorOf([&] { decodeTiff(badOffset, "ifd.tif"); }), "ifd.tif"));
  EXPECT_EQ(test::inputErrorOf([] { decodeTiff("II+\0 not a tiff", "junk.tif"); }), "junk.tif: not a TIFF file (bad signature)");
  const std::string missing = (dir_ / "missing.tif").string();
  EXPECT_TRUE(isOneLineAbout(test::inputErrorOf([&] { readTiff(missing); }), missing));
  // Through the format dispatch of vrf compare as well.
  {
    std::ofstream(path("short.tif"), std::ios::binary) << bytes.substr(0, 40);
  }
  EXPECT_TRUE(isOneLineAbout(test::inputErrorOf([&] { readImageFile(path("short.tif")); }), path("short.tif").string()));
}

}  // namespace
}  // namespace vrf::image
