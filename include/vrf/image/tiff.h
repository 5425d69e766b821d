#pragma once
/// \file TIFF input for `vrf compare` (ParaView and VisIt save screenshots as TIFF) and a small
/// TIFF writer for tests. This module is the only code that includes libtiff; its errors become
/// InputErrors here.
///
/// What is read: strips (not tiles), contiguous planar configuration, greyscale (MinIsBlack) or
/// RGB, with or without one alpha sample, 8- or 16-bit unsigned or 32-bit IEEE float samples,
/// top-left orientation, any compression libtiff decodes. Anything else is an InputError naming
/// the file and what is unsupported.
///
/// How samples are interpreted, as `vrf compare` needs to know:
///  - 8/16-bit samples are display-encoded codes, like PNG: code / 255 or code / 65535, alpha
///    straight (associated alpha is un-premultiplied on reading so the Image holds straight alpha);
///  - 32-bit float samples are linear light, like EXR: colour premultiplied by alpha (alpha not
///    marked associated is premultiplied on reading).
/// An alpha sample whose ExtraSamples type is missing or "unspecified" counts as unassociated.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "vrf/image/image.h"

namespace vrf::image {

/// The layout of a TIFF file's first image, as its header states it.
struct TiffLayout {
  int width = 0;
  int height = 0;
  int samplesPerPixel = 0;
  int bitsPerSample = 0;
  bool floatSamples = false;     ///< IEEE float samples (linear light) rather than unsigned codes.
  bool greyscale = false;        ///< One colour sample (MinIsBlack), replicated to R, G, B on reading.
  bool alpha = false;            ///< The last sample is alpha.
  bool associatedAlpha = false;  ///< Alpha is premultiplied in the file (ExtraSamples = 1).
};

/// The layout of the TIFF held in `bytes` (InputError naming `source` if it is not a TIFF, or not
/// one readTiff supports).
TiffLayout decodeTiffLayout(std::string_view bytes, std::string_view source);

/// Reads the first image of a TIFF file into channels R, G, B (grey replicated) and A when the file
/// has alpha, with the sample interpretation of the file comment. A missing, truncated, malformed
/// or unsupported file throws a one-line InputError naming `path`.
Image readTiff(const std::filesystem::path& path);

/// As readTiff, from the bytes of a file; `source` names it in error messages.
Image decodeTiff(std::string_view bytes, std::string_view source);

/// How writeTiff stores an image.
struct TiffWriteOptions {
  int bitsPerSample = 8;   ///< 8 or 16 (unsigned codes) or 32 (float).
  bool greyscale = false;  ///< Write channel R only as a MinIsBlack image (plus A when writeAlpha).
  bool writeAlpha = false;  ///< Append channel A (1 where absent): unassociated for 8/16 bit, associated for float.
  bool compress = false;   ///< Deflate (zlib) compression instead of none.
  bool bigEndian = false;  ///< "MM" byte order instead of "II".
};

/// Writes `image` to `path` atomically, samples as stored: 8/16-bit codes are
/// floor(clamp(v, 0, 1) * max + 0.5), no sRGB or alpha conversion is applied (write display codes
/// and straight alpha for 8/16 bit, linear premultiplied values for float). InternalError if R
/// (or G, B when not greyscale) is missing or bitsPerSample is not 8, 16 or 32; InputError naming
/// `path` on a write failure.
void writeTiff(const Image& image, const std::filesystem::path& path, const TiffWriteOptions& options = {});

/// The bytes of a TIFF file holding `image` as writeTiff stores it; `name` is used in error messages.
std::string encodeTiff(const Image& image, std::string_view name, const TiffWriteOptions& options = {});

/// True when `bytes` start with a TIFF signature ("II*\0" little-endian or "MM\0*" big-endian).
bool hasTiffSignature(std::string_view bytes);

}  // namespace vrf::image
