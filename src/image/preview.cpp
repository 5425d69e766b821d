#include "vrf/image/preview.h"

#include <algorithm>
#include <cmath>

#include "vrf/core/error.h"

namespace vrf::image {
namespace {

double clampUnit(double v) { return std::isnan(v) ? 0.0 : std::clamp(v, 0.0, 1.0); }

}  // namespace

double linearToSrgb(double linear) {
  const double v = clampUnit(linear);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

std::uint16_t quantize(double encoded, int bitDepth) {
  const double maxCode = bitDepth == 16 ? 65535.0 : 255.0;
  return static_cast<std::uint16_t>(std::floor(clampUnit(encoded) * maxCode + 0.5));
}

EncodedPreview encodePreview(const Image& image, const PreviewOptions& options) {
  if (options.bitDepth != 8 && options.bitDepth != 16)
    throw InternalError("encodePreview: bit depth must be 8 or 16");
  const int colour[3] = {image.channel("R"), image.channel("G"), image.channel("B")};
  const int alpha = image.findChannel("A");
  const double gain = std::exp2(static_cast<double>(options.exposure));

  EncodedPreview out;
  out.width = image.width();
  out.height = image.height();
  out.channels = options.writeAlpha ? 4 : 3;
  out.bitDepth = options.bitDepth;
  out.codes.resize(image.pixelCount() * static_cast<std::size_t>(out.channels));
  for (std::size_t p = 0; p < image.pixelCount(); ++p) {
    const double a = alpha >= 0 ? static_cast<double>(image.plane(alpha)[p]) : 1.0;
    // Un-premultiplying where alpha is 0 has no colour to recover; keep what is there.
    const double scale = gain / (options.unpremultiply && a > 0.0 ? a : 1.0);
    std::uint16_t* codes = out.codes.data() + p * static_cast<std::size_t>(out.channels);
    for (int k = 0; k < 3; ++k)
      codes[k] = quantize(linearToSrgb(static_cast<double>(image.plane(colour[k])[p]) * scale), options.bitDepth);
    if (options.writeAlpha) codes[3] = quantize(a, options.bitDepth);
  }
  return out;
}

}  // namespace vrf::image
