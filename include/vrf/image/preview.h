#pragma once
/// \file Display encoding shared by the PNG and PPM previews: premultiplied linear colour ->
/// optional un-premultiply -> exposure (stops) -> clamp to [0, 1] -> sRGB transfer -> integer code.
/// Nothing is composited: the renderer has applied any background already.

#include <cstdint>
#include <vector>

#include "vrf/image/image.h"

namespace vrf::image {

/// How a preview is encoded.
struct PreviewOptions {
  float exposure = 0.0f;       ///< Stops: colour is multiplied by 2^exposure before encoding.
  bool unpremultiply = false;  ///< Divide colour by alpha (where alpha > 0) before exposure.
  bool writeAlpha = false;     ///< RGBA instead of RGB (PNG only; alpha is stored linear, not sRGB).
  int bitDepth = 8;            ///< 8 or 16 bits per sample.
};

/// The exact piecewise IEC 61966-2-1 sRGB encoding of a linear value (clamped to [0, 1] first):
/// 12.92 v for v <= 0.0031308, else 1.055 v^(1/2.4) - 0.055.
double linearToSrgb(double linear);

/// The integer code of an encoded value in [0, 1] (clamped; NaN -> 0): floor(v * max + 0.5) with
/// max = 2^bitDepth - 1.
std::uint16_t quantize(double encoded, int bitDepth);

/// Preview samples, interleaved RGB or RGBA, row-major, top row first.
struct EncodedPreview {
  int width = 0;
  int height = 0;
  int channels = 3;  ///< 3 (RGB) or 4 (RGBA).
  int bitDepth = 8;
  std::vector<std::uint16_t> codes;  ///< width * height * channels codes.
};

/// Encodes channels R, G, B (and A: 1 where absent) of `image`; InternalError if R, G or B is
/// missing or bitDepth is not 8 or 16.
EncodedPreview encodePreview(const Image& image, const PreviewOptions& options);

}  // namespace vrf::image
